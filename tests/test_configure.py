"""The CMake configure step refuses a LAMMPS without SPH or PLUGIN, and an MPI that
does not match the one LAMMPS is linked with, with a message naming the problem."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO


def fake_lammps(tmp_path, strings):
    """A LAMMPS 'source tree' (lammps.h, version.h) and a 'library' holding the given
    symbol/soname strings, as the finder reads them."""
    src = tmp_path / "lammps" / "src"
    src.mkdir(parents=True)
    (src / "lammps.h").write_text("// fake\n")
    (src / "version.h").write_text('#define LAMMPS_VERSION "22 Jul 2025"\n')
    lib = tmp_path / "liblammps.so"
    lib.write_bytes(b"\0".join(s.encode() for s in strings) + b"\0")
    return src.parent, lib


def mpi_hint():
    """The venv's mpicxx (the mpich wheel), else let CMake search the system."""
    mpicxx = Path(sys.executable).parent / "mpicxx"
    return [f"-DMPI_CXX_COMPILER={mpicxx}"] if mpicxx.exists() else []


def configure(tmp_path, src, lib):
    return subprocess.run(
        ["cmake", "-S", str(REPO), "-B", str(tmp_path / "build"), "-DSLM_LAMMPS=source",
         f"-DLAMMPS_SOURCE_DIR={src}", f"-DLAMMPS_LIBRARY={lib}"] + mpi_hint(),
        capture_output=True, text=True)


def mpi_available(tmp_path):
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(p CXX)\nfind_package(MPI REQUIRED CXX)\n")
    r = subprocess.run(["cmake", "-S", str(probe), "-B", str(probe / "b")] + mpi_hint(),
                       capture_output=True)
    return r.returncode == 0


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
@pytest.mark.parametrize("missing,package", [("PairSPHHeatConduction", "SPH"),
                                             ("plugin_auto_load", "PLUGIN")])
def test_configure_requires_sph_and_plugin(tmp_path, missing, package):
    if not mpi_available(tmp_path):
        pytest.skip("the source route needs an MPI that CMake finds on this machine")
    strings = [s for s in ("_ZN9LAMMPS_NS21PairSPHHeatConductionC2EPNS_6LAMMPSE",
                           "_ZN9LAMMPS_NS16plugin_auto_loadEPNS_6LAMMPSE") if missing not in s]
    src, lib = fake_lammps(tmp_path, strings)
    r = configure(tmp_path, src, lib)
    assert r.returncode != 0
    assert f"lacks the {package} package" in r.stdout + r.stderr


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
def test_configure_rejects_mismatched_mpi(tmp_path):
    """The library says it needs MPICH's libmpi.so.12 when the MPI CMake finds is Open
    MPI, or Open MPI's libmpi.so.40 when it is MPICH: either way a clear stop."""
    if not mpi_available(tmp_path):
        pytest.skip("needs an MPI that CMake finds on this machine")
    both = ["_ZN9LAMMPS_NS21PairSPHHeatConductionC2EPNS_6LAMMPSE",
            "_ZN9LAMMPS_NS16plugin_auto_loadEPNS_6LAMMPSE"]
    outs = []
    for soname in ("libmpi.so.12", "libmpi.so.40"):
        d = tmp_path / soname
        d.mkdir()
        src, lib = fake_lammps(d, both + [soname])
        outs.append(configure(d, src, lib))
    failed = [r for r in outs if r.returncode != 0]
    assert len(failed) == 1    # exactly the soname of the other MPI is refused
    assert "MPI mismatch" in failed[0].stdout + failed[0].stderr
