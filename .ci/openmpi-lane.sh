#!/usr/bin/env bash
# Open MPI lane (issue 7): the plugin built and tested against LAMMPS 4 Feb 2025 built from
# Debian 13's own source package with Debian's Open MPI, in a debootstrapped trixie root.
#
#   .ci/openmpi-lane.sh            (as root; called by .ci/run after the wheel lane)
#   .ci/openmpi-lane.sh CMD ARGS   stages 1-3, then CMD in the root's copy of the clone
#                                  with the lane's environment (instead of stages 4-5)
#   .ci/openmpi-lane.sh --prepare  stages 1-2 only (.ci/run, during the wheel lane)
#
# Stages, each cached under $SLM_TRIXIE_CACHE (default /var/tmp/user-slm-trixie, outside
# the clone) and redone only when missing or when its recipe below changes:
#   1. trixie root (debootstrap minbase + Debian's Open MPI, compilers, python3 packages)
#   2. LAMMPS from `apt-get source lammps` with SPH, PLUGIN, PYTHON, installed in /opt/lammps
# and, on every run, from a fresh copy of the working tree:
#   3. the plugin, configured with -DSLM_LAMMPS=package -DLAMMPS_DIR=/opt/lammps/lib/cmake/LAMMPS
#      (tested below), and with -DSLM_LAMMPS=source -DLAMMPS_SOURCE_DIR=... (built, loaded)
#   4. the fast test tier with Open MPI's mpirun, less the long single-lane verification
#      tests (marker 'verification': MPI-independent physics, asserted in the wheel lane;
#      the rank-invariance, restart and bad-input tests all run here)
#   5. slm verify CASE --np 2 --json for the fast-tier cases -> $SLM_LANE_OUT/CASE_openmpi.json
#
# The whole script runs in a private mount namespace (unshare -m), so the bind mounts
# (proc, sys, dev, dev/pts, dev/shm) never appear on the host and vanish even if the
# script is killed; a trap also unmounts them on exit. A lock serialises concurrent runs.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
CACHE=${SLM_TRIXIE_CACHE:-/var/tmp/user-slm-trixie}
ROOT=$CACHE/root
MIRROR=${SLM_DEBIAN_MIRROR:-http://deb.debian.org/debian}
OUT=${SLM_LANE_OUT:-$REPO/out/ci}
PREFIX=/opt/lammps                  # inside the root
WORK=/work/user-slm                 # the copy of the clone, inside the root
LAMMPS_SRC=/opt/src/lammps          # Debian's lammps source package, inside the root
LAMMPS_WANT="4 Feb 2025"

# Debian packages of the root (changing this list re-runs apt-get install only)
PACKAGES="openmpi-bin libopenmpi-dev g++ make cmake dpkg-dev xz-utils
  python3 python3-dev python3-numpy python3-matplotlib python3-pytest python3-scipy"

# LAMMPS configuration (changing it rebuilds LAMMPS): SPH + PLUGIN + PYTHON, nothing else
LAMMPS_CMAKE="-DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=$PREFIX
  -DBUILD_MPI=on -DBUILD_SHARED_LIBS=on -DBUILD_OMP=off -DLAMMPS_SIZES=smallbig
  -DPKG_SPH=on -DPKG_PLUGIN=on -DPKG_PYTHON=on
  -DBUILD_TOOLS=off -DWITH_JPEG=off -DWITH_PNG=off -DWITH_FFMPEG=off -DWITH_GZIP=off
  -DWITH_CURL=off"

log() { printf '[openmpi-lane %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
die() { log "ERROR: $*"; exit 1; }

[ "$(id -u)" = 0 ] || die "needs root (debootstrap, chroot, mounts)"

# --- a private mount namespace: re-exec under unshare ---------------------------------
if [ -z "${SLM_LANE_IN_NS:-}" ]; then
  command -v unshare >/dev/null || die "unshare (util-linux) is missing"
  export SLM_LANE_IN_NS=1
  exec unshare --mount --propagation private "$BASH" "${BASH_SOURCE[0]}" "$@"
fi

T_START=$SECONDS
mkdir -p "$CACHE" "$OUT"
exec 9>"$CACHE/lock"
flock -w 3600 9 || die "another openmpi-lane run holds $CACHE/lock"

# --- mounts -------------------------------------------------------------------------
mounts_under_root() {   # mount points at or below $ROOT, deepest first
  awk -v r="$ROOT" '$2 == r || index($2, r "/") == 1 {print $2}' /proc/self/mounts | sort -r
}
unmount_all() {
  local m
  for m in $(mounts_under_root); do
    umount "$m" 2>/dev/null || umount -l "$m" || true
  done
}
mount_all() {
  mountpoint -q "$ROOT/proc"    || mount -t proc proc "$ROOT/proc"
  mountpoint -q "$ROOT/sys"     || mount -t sysfs sysfs "$ROOT/sys"
  mountpoint -q "$ROOT/dev"     || mount --bind /dev "$ROOT/dev"
  mountpoint -q "$ROOT/dev/pts" || mount --bind /dev/pts "$ROOT/dev/pts"
  mountpoint -q "$ROOT/dev/shm" || mount -t tmpfs -o mode=1777 tmpfs "$ROOT/dev/shm"
  cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
}
trap 'rc=$?; unmount_all; exit $rc' EXIT
trap 'exit 130' INT TERM

# a command in the root with a clean environment
in_root() {
  chroot "$ROOT" /usr/bin/env -i \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    HOME=/root LANG=C.UTF-8 DEBIAN_FRONTEND=noninteractive TMPDIR=/tmp "$@"
}

# remove a broken root (never while anything is mounted in it)
remove_root() {
  unmount_all
  [ -z "$(mounts_under_root)" ] || die "cannot unmount everything under $ROOT"
  rm -rf --one-file-system "$ROOT"
}

# --- 1. the trixie root --------------------------------------------------------------
T0=$SECONDS
BASE_STAMP="$ROOT/.slm-base"
if [ ! -f "$BASE_STAMP" ]; then
  if ! command -v debootstrap >/dev/null; then
    log "installing debootstrap on the host"
    apt-get update -q && apt-get install -y -q debootstrap
  fi
  [ -e "$ROOT" ] && { log "removing incomplete root $ROOT"; remove_root; }
  log "debootstrap trixie -> $ROOT"
  debootstrap --variant=minbase trixie "$ROOT" "$MIRROR" >"$CACHE/debootstrap.log" 2>&1 ||
    { tail -20 "$CACHE/debootstrap.log" >&2; die "debootstrap failed (log: $CACHE/debootstrap.log)"; }
  cat >"$ROOT/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb deb-src
URIs: $MIRROR
Suites: trixie trixie-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  rm -f "$ROOT/etc/apt/sources.list"
  printf '127.0.0.1 localhost %s\n' "$(hostname)" >"$ROOT/etc/hosts"
  echo 'APT::Install-Recommends "false";' >"$ROOT/etc/apt/apt.conf.d/90slm-norecommends"
  touch "$BASE_STAMP"
fi
mount_all
if [ "$(cat "$BASE_STAMP")" != "$PACKAGES" ]; then
  log "apt-get install in the root: $(echo $PACKAGES)"
  in_root apt-get update -q >/dev/null
  # shellcheck disable=SC2086
  in_root apt-get install -y -q $PACKAGES >"$CACHE/apt.log" 2>&1 ||
    { tail -20 "$CACHE/apt.log" >&2; die "apt-get install failed (log: $CACHE/apt.log)"; }
  in_root apt-get clean
  echo "$PACKAGES" >"$BASE_STAMP"
fi
T_ROOT=$((SECONDS - T0))
log "root ready ($T_ROOT s): $(in_root sh -c '. /etc/os-release; echo $PRETTY_NAME'), $(in_root mpirun --version | head -1)"

# --- 2. LAMMPS from Debian's source package -------------------------------------------
T0=$SECONDS
LAMMPS_STAMP="$ROOT$PREFIX/.slm-installed"
if [ ! -f "$LAMMPS_STAMP" ] || [ "$(cat "$LAMMPS_STAMP")" != "$LAMMPS_CMAKE" ]; then
  log "building LAMMPS from Debian's source package (about 5 min on 2 cores)"
  # Debian's source package: apt-get source (dpkg-source -x: the orig tarball, debian/ and
  # its quilt patches). Some mirrors (proxies) serve the archives but not the .dsc; then the
  # tarballs named in the signed Sources index are fetched and checked against their SHA256
  # there, and unpacked as dpkg-source -x does.
  in_root bash -euo pipefail -s >"$CACHE/lammps-source.log" 2>&1 <<'EOS' ||
    mkdir -p /opt/src && cd /opt/src
    [ -f lammps/src/version.h ] && exit 0
    rm -rf lammps lammps-*/ unpack
    apt-get update -q
    if apt-get source -q lammps; then
      mv lammps-*/ lammps
      exit 0
    fi
    echo "apt-get source failed; fetching the tarballs of the source package by hand"
    # (--print-uris lists only the files missing in the current folder: ask from an empty one)
    rm -rf empty && mkdir empty
    (cd empty && apt-get source --print-uris -q lammps) | grep "^'" | grep -v "\.dsc' " >uris
    rmdir empty
    while read -r uri file size hash; do
      uri=${uri//\'/}
      if ! echo "${hash#SHA256:}  $file" | sha256sum -c --quiet 2>/dev/null; then
        rm -f "$file"
        /usr/lib/apt/apt-helper download-file "$uri" "$file" "$hash"
      fi
      echo "${hash#SHA256:}  $file" | sha256sum -c
    done <uris
    mkdir unpack
    tar -C unpack -xf "$(awk '$2 ~ /orig.tar/ {print $2}' uris)"
    mv unpack/* lammps && rmdir unpack
    tar -C lammps -xf "$(awk '$2 ~ /debian.tar/ {print $2}' uris)"
    cd lammps
    sed -e 's/#.*//' -e '/^[[:space:]]*$/d' debian/patches/series | while read -r p opt; do
      echo "applying debian/patches/$p"
      patch ${opt:--p1} --no-backup-if-mismatch -s <"debian/patches/$p"
    done
EOS
    { tail -20 "$CACHE/lammps-source.log" >&2; die "could not get Debian's lammps source (log: $CACHE/lammps-source.log)"; }
  SRC=$LAMMPS_SRC
  grep -q "LAMMPS_VERSION \"$LAMMPS_WANT\"" "$ROOT$SRC/src/version.h" ||
    die "Debian's lammps source is $(grep LAMMPS_VERSION "$ROOT$SRC/src/version.h"), not $LAMMPS_WANT"
  rm -rf "$ROOT$PREFIX" "$ROOT/opt/lammps-build"
  # shellcheck disable=SC2086
  in_root bash -euo pipefail -c "
    cmake -S $SRC/cmake -B /opt/lammps-build $(echo $LAMMPS_CMAKE)
    cmake --build /opt/lammps-build -j 2
    cmake --install /opt/lammps-build" >"$CACHE/lammps-build.log" 2>&1 ||
    { tail -30 "$CACHE/lammps-build.log" >&2; die "LAMMPS build failed (log: $CACHE/lammps-build.log)"; }
  echo "$LAMMPS_CMAKE" >"$LAMMPS_STAMP"
fi
# its Python module (LAMMPS's install-python target builds a wheel with pip, which Debian's
# python3 refuses outside a venv): the module folder of the same source tree, on PYTHONPATH
PYMOD=$PREFIX/lib/python3/dist-packages
if [ ! -f "$ROOT$PYMOD/lammps/core.py" ]; then
  mkdir -p "$ROOT$PYMOD"
  cp -r "$ROOT$LAMMPS_SRC/python/lammps" "$ROOT$PYMOD/"
fi
T_LAMMPS=$((SECONDS - T0))
log "LAMMPS ready ($T_LAMMPS s): $PREFIX in the root"
# .ci/run starts stages 1-2 alone in the background while the wheel lane runs
if [ "${1:-}" = --prepare ]; then
  log "prepared in $((SECONDS - T_START)) s (root $T_ROOT, LAMMPS $T_LAMMPS)"
  exit 0
fi

# --- 3. the plugin, from a fresh copy of the working tree ------------------------------
T0=$SECONDS
rm -rf --one-file-system "$ROOT$WORK"
mkdir -p "$ROOT$WORK"
tar -C "$REPO" --exclude=./.git --exclude=./.venv --exclude=./build --exclude=./out \
    --exclude=.pytest_cache --exclude=__pycache__ --exclude='*.egg-info' -cf - . |
  tar -C "$ROOT$WORK" -xf -
LANE_ENV=(
  PYTHONPATH=$WORK/python:$PYMOD
  LD_LIBRARY_PATH=$PREFIX/lib
  SLM_PLUGIN=$WORK/build/slmplugin.so
  SLM_LMP=$PREFIX/bin/lmp
  SLM_MPIRUN=mpirun
  SLM_MPIRUN_ARGS=--oversubscribe
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  OMPI_MCA_btl=self,sm
  OMP_NUM_THREADS=1
)
in_root "${LANE_ENV[@]}" PREFIX=$PREFIX WORK=$WORK LAMMPS_SRC=$LAMMPS_SRC \
    bash -euo pipefail -s >"$OUT/openmpi-plugin-build.log" 2>&1 <<'EOS' ||
  cd "$WORK"
  # the route of the tests: find_package(LAMMPS)
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSLM_LAMMPS=package \
        -DLAMMPS_DIR="$PREFIX/lib/cmake/LAMMPS"
  cmake --build build -j 2
  # the other route, a source tree and its library: configure, build, load in lmp
  cmake -S . -B build-source -DCMAKE_BUILD_TYPE=Release -DSLM_LAMMPS=source \
        -DLAMMPS_SOURCE_DIR="$LAMMPS_SRC" -DLAMMPS_LIBRARY="$PREFIX/lib/liblammps.so"
  cmake --build build-source -j 2 --target slmplugin
  printf 'plugin load build-source/slmplugin.so\nplugin list\n' >build-source/in.load
  n=$("$SLM_LMP" -in build-source/in.load -log none | grep -c ' style plugin ')
  echo "USER-SLM: source route: $n styles loaded from build-source/slmplugin.so"
  [ "$n" -gt 0 ]
EOS
  { tail -30 "$OUT/openmpi-plugin-build.log" >&2; die "plugin build failed (log: $OUT/openmpi-plugin-build.log)"; }
grep "USER-SLM:" "$OUT/openmpi-plugin-build.log" >&2 || true
T_PLUGIN=$((SECONDS - T0))

# a developer's command instead of stages 4-5: .ci/openmpi-lane.sh CMD ARGS...
if [ $# -gt 0 ]; then
  log "running in the root ($WORK): $*"
  in_root "${LANE_ENV[@]}" bash -c 'cd "$0" && exec "$@"' "$WORK" "$@"
  exit
fi

# --- 4. the fast test tier with Open MPI ---------------------------------------------
T0=$SECONDS
log "fast test tier in the root (Open MPI mpirun)"
if ! in_root "${LANE_ENV[@]}" bash -euo pipefail -c "
    cd $WORK
    python3 -m pytest -q -rs -p no:cacheprovider -m 'not slow and not verification' tests" 2>&1 | tee "$OUT/openmpi-pytest.log"
then
  die "fast test tier failed in the Open MPI lane (log: $OUT/openmpi-pytest.log)"
fi
T_TESTS=$((SECONDS - T0))

# --- 5. verification metrics for the comparison with the wheel lane -------------------
# the cases of the fast tier; exit status 1 of slm verify means "a criterion failed",
# which is compared between the lanes like any metric, so only > 1 is an error here
T0=$SECONDS
CASES=${SLM_LANE_CASES:-"stefan hydrostatic poiseuille thermal_expansion"}
if ! in_root "${LANE_ENV[@]}" bash -uo pipefail -c "
    cd $WORK && mkdir -p out
    for c in $CASES; do
      python3 -m lammps_slm.cli verify \$c --np 2 --quiet --out out/verify_\$c \
              --json out/\${c}_openmpi.json
      rc=\$?; [ \$rc -le 1 ] || exit \$rc
    done" 2>&1 | tee "$OUT/openmpi-verify.log"
then
  die "slm verify failed in the Open MPI lane (log: $OUT/openmpi-verify.log)"
fi
for c in $CASES; do cp "$ROOT$WORK/out/${c}_openmpi.json" "$OUT/${c}_openmpi.json"; done
T_STEFAN=$((SECONDS - T0))

log "done in $((SECONDS - T_START)) s (root $T_ROOT, LAMMPS $T_LAMMPS, plugin $T_PLUGIN," \
    "tests $T_TESTS, verify $T_STEFAN); metrics: $OUT/*_openmpi.json"
