"""Stefan problem (SPEC 3.1) at CI resolution against the exact solution."""

import json
import subprocess
import sys

import numpy as np
import pytest

from lammps_slm.cases import stefan
from lammps_slm.run import read_dump


@pytest.fixture(scope="module")
def ci_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("stefan")
    js = out / "stefan.json"
    subprocess.run([sys.executable, "-m", "lammps_slm.cli", "verify", "stefan", "--np", "2",
                    "--quiet", "--out", str(out), "--json", str(js)], check=True)
    return json.loads(js.read_text())


@pytest.mark.mpi
def test_stefan_ci_max_error(ci_result):
    # issue 2: maximum relative error <= 0.5 % at t = 1 s and t = 4 s (dx = 0.05, h = 1.5 dx)
    m = ci_result["metrics"]
    assert m["dx"] == 0.05
    assert m["max_rel_error_t1"] <= 5e-3
    assert m["max_rel_error_t4"] <= 5e-3
    assert ci_result["passed"]


@pytest.mark.mpi
def test_stefan_ci_front_and_energy(ci_result):
    m = ci_result["metrics"]
    # the melting front is within one particle spacing of s(t) = 1 + t
    assert m["front_error_t1"] <= m["dx"]
    assert m["front_error_t4"] <= m["dx"]
    # enthalpy change of the bar equals the heat injected through the held ends
    assert m["energy_balance_rel_error"] <= 1e-9
    assert ci_result["files"]["plot"].endswith(".png")


def test_exact_solution_is_continuous_at_front():
    # both branches give T_m at x = s(t)
    for t in (0.0, 1.0, 4.0):
        s = 1 + t
        assert abs(stefan.exact(np.array([s]), t)[0] - 10.0) < 1e-14
        assert abs(stefan.exact(np.array([s + 1e-12]), t)[0] - 10.0) < 1e-10


@pytest.mark.mpi
def test_cross_section_width_does_not_change_result(tmp_path):
    """The periodic lateral lattice is the same for any ny, so 1 and 2 particles across
    give the same temperatures to round-off (why the cases may use ny = 1)."""
    res = {}
    for ny in (1, 2):
        r = stefan.run("ci", np_ranks=1, outdir=tmp_path / f"ny{ny}", ny=ny, tend=0.25,
                       plot=False)
        step, fr = read_dump(r["files"]["dump"] + ".final")[-1]
        assert step == round(0.25 * 7112)
        x, T = fr["x"], fr["f_hub[2]"]
        xs = np.unique(x)
        res[ny] = np.array([T[x == v].mean() for v in xs])
    assert np.max(np.abs(res[1] - res[2]) / res[2]) <= 1e-12
