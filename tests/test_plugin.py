"""The plugin builds, loads from Python and from the lmp wrapper, and registers its styles."""

import os
import subprocess
from pathlib import Path

import lammps
import pytest

import lammps_slm
from lammps_slm.run import is_wrapper, lmp_command, run_deck

EXPECTED = [f"{cat} style plugin {name}" for styles in (lammps_slm.STYLES, lammps_slm.INTERNAL)
            for cat, names in styles.items() for name in names]


def test_plugin_file_and_styles(lmp):
    assert lammps_slm.plugin_path().name == "slmplugin.so"
    for cat, names in lammps_slm.STYLES.items():
        for name in names:
            assert lmp.has_style(cat, name), f"{cat} {name} not registered"


def _listed(out):
    return [line.split(":", 1)[1].strip() for line in out.splitlines()
            if line.strip()[:1].isdigit() and "style plugin" in line]


def _real_lmp():
    """The LAMMPS binary itself: the wheel's binary behind the venv's lmp wrapper, else the
    lmp of lmp_command (SLM_LMP, e.g. a LAMMPS built from source)."""
    cmd = lmp_command(1)
    if is_wrapper(cmd):
        return str(Path(lammps.__file__).parent / "lmp")
    return cmd[-1]


@pytest.mark.skipif(not is_wrapper(lmp_command(1)),
                    reason="the 'lammps.plugins' entry point is a feature of the lammps wheel's "
                           "lmp wrapper; this lmp (SLM_LMP) is a plain binary")
def test_lmp_wrapper_autoloads_through_entry_point(tmp_path):
    """The venv's lmp adds the folders of the 'lammps.plugins' entry point to
    LAMMPS_PLUGIN_PATH, so a deck needs no 'plugin load'. The registered version
    string is the host's, so the loader prints no version warning."""
    deck = tmp_path / "in.t"
    deck.write_text("plugin list\n")
    env = {k: v for k, v in os.environ.items() if k != "LAMMPS_PLUGIN_PATH"}
    out = subprocess.run(lmp_command(1) + ["-in", str(deck), "-log", "none"], env=env,
                         capture_output=True, text=True, cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr


def test_lmp_autoloads_from_plugin_path(tmp_path):
    """The real binary loads the plugin from the folder in LAMMPS_PLUGIN_PATH (set by
    lammps_slm.lmp_env, as run_deck does), without a version warning."""
    deck = tmp_path / "in.t"
    deck.write_text("plugin list\n")
    out = subprocess.run([_real_lmp(), "-in", str(deck), "-log", "none"],
                         env=lammps_slm.lmp_env(), capture_output=True, text=True,
                         cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr


def test_plugin_load_explicit(tmp_path):
    """A user's deck can load the plugin by path with 'plugin load' in the real binary."""
    deck = tmp_path / "in.t"
    deck.write_text(f"plugin load {lammps_slm.plugin_path()}\nplugin list\n")
    env = {k: v for k, v in lammps_slm.lmp_env().items() if k != "LAMMPS_PLUGIN_PATH"}
    out = subprocess.run([_real_lmp(), "-in", str(deck), "-log", "none"], env=env,
                         capture_output=True, text=True, cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr


# the CMake settings of the plugin's own build that a second build must repeat
CACHE_KEYS = ("CMAKE_BUILD_TYPE", "CMAKE_CXX_COMPILER", "SLM_LAMMPS", "SLM_PYTHON",
              "LAMMPS_DIR", "LAMMPS_SOURCE_DIR", "LAMMPS_LIBRARY", "MPI_CXX_COMPILER")

CLONE_DECK = """
units si
atom_style sph
boundary p p f
atom_modify map array
lattice sc 1.25e-5 origin 0.5 0.5 0.5
region box block 0 10 0 10 0 6
create_box 1 box
create_atoms 1 box
mass 1 $(7200*1.25e-5^3)
set group all sph/rho 7200
neighbor 1.25e-6 bin
variable vx atom 0.5*sin(2*PI*y/ly)
velocity all set v_vx 0 0 units box
variable T0 atom 1900-400*(z<2.5e-5)
fix hub all slm h 1.875e-5 temperature v_T0 &
    material 1 density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 &
    cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1 &
    viscosity 6e-3 sound_speed 10 beta 1.06e-5 T_ref 300 &
    surface_tension 1.4 dsigma_dT -4.3e-4 T_sigma 1727
pair_style hybrid/overlay slm/flow delta 0.1 slm/conduction slm/surface gradient surface
pair_coeff * * slm/flow
pair_coeff * * slm/conduction
pair_coeff * * slm/surface
fix laser all slm/laser power 200 radius 3e-5 reflectance 0.73 absorption 1e5 &
    position 6.25e-5 6.25e-5
fix shift all slm/shift coefficient 4
timestep 1e-8
run 150
write_dump all custom final.dump id x y z vx vy vz f_hub[1] f_hub[2] &
    modify sort id format float %.17g
"""


def _cpu_has_avx2():
    try:
        return " avx2 " in " " + Path("/proc/cpuinfo").read_text().replace("\n", " ") + " "
    except OSError:
        return False


@pytest.mark.mpi
def test_avx2_clones_give_the_baseline_bits(tmp_path, monkeypatch):
    """The pair loops' clone that this CPU runs (x86-64-v4 with AVX-512, v3 with AVX2;
    CMake SLM_CLONES, GCC target_clones) gives the same bits as the baseline code:
    walls, conduction images, surface tension, laser
    and shifting, 150 steps, against a plugin built with -DSLM_CLONES=OFF from the
    same settings.  Fails if the clones contract into FMA or reassociate.  The extra
    build also checks the plugin's placement: build/slmplugin.so is a copy of the link
    in build/link/, placed again when it has gone missing."""
    so = lammps_slm.plugin_path()
    syms = subprocess.run(["nm", "-C", str(so)], capture_output=True, text=True).stdout
    if "clone .arch_x86_64_v3" not in syms:
        pytest.skip("plugin built without clones (SLM_CLONES off, not GCC or not x86-64)")
    if not _cpu_has_avx2():
        pytest.skip("this CPU runs the baseline clone: nothing to compare")
    cache = so.parent / "CMakeCache.txt"
    if not cache.is_file():
        pytest.skip(f"no CMakeCache.txt beside {so} to repeat its build")
    defs = []
    for line in cache.read_text().splitlines():
        key = line.split(":", 1)[0]
        if key in CACHE_KEYS and "=" in line:
            defs.append(f"-D{key}={line.split('=', 1)[1]}")
    src = Path(lammps_slm.__file__).resolve().parents[2]
    build = tmp_path / "build_noclones"
    for cmd in (["cmake", "-S", str(src), "-B", str(build), "-DSLM_CLONES=OFF"] + defs,
                ["cmake", "--build", str(build), "-j", "2", "--target", "slmplugin"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    base = build / "slmplugin.so"
    # the plugin is linked in link/ and renamed into place; a placed file that is
    # missing (deleted, moved aside) with the link up to date is placed again
    assert base.read_bytes() == (build / "link" / "slmplugin.so").read_bytes()
    base.unlink()
    r = subprocess.run(["cmake", "--build", str(build), "--target", "slmplugin_placed"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert base.read_bytes() == (build / "link" / "slmplugin.so").read_bytes()
    assert "clone .arch_x86_64_v3" not in subprocess.run(
        ["nm", "-C", str(base)], capture_output=True, text=True).stdout
    dumps = {}
    for tag, plugin in (("clones", so), ("baseline", base)):
        d = tmp_path / tag
        d.mkdir()
        (d / "in.clones").write_text(CLONE_DECK)
        monkeypatch.setenv("SLM_PLUGIN", str(plugin))
        run_deck(d / "in.clones", np=1, cwd=d)
        dumps[tag] = (d / "final.dump").read_bytes()
    assert dumps["clones"] == dumps["baseline"]
