"""Per-atom state reaches dump custom, compute reduce and Python; global outputs agree."""

import numpy as np

import lammps_slm
from conftest import STEEL, block, run_lines
from lammps_slm.run import read_dump


def test_dump_reduce_extract_agree(lmp, tmp_path):
    dump = tmp_path / "state.dump"
    run_lines(lmp, block(6))
    run_lines(lmp, [
        "variable T0 atom 1600+200*sin(2*PI*x/lx)",
        f"fix hub all slm h 1.5e-4 temperature v_T0 {STEEL}",
        "pair_style slm/conduction", "pair_coeff * *",
        "compute Tmax all reduce max f_hub[2]",
        "compute Hsum all reduce sum f_hub[1]",
        "variable liq atom f_hub[4]>0.5",
        "compute nliq all reduce sum v_liq",
        "thermo_style custom step c_Tmax c_Hsum c_nliq f_hub f_hub[2] f_hub[3] f_hub[4]",
        f"dump d all custom 50 {dump} id f_hub[1] f_hub[2] f_hub[3] f_hub[4]",
        "dump_modify d sort id format float %.17g",
        "timestep 5e-5", "run 50"])
    st = lammps_slm.state(lmp)
    mass = 7200 * 1e-12
    # compute reduce over the fix's per-atom columns
    assert lmp.extract_compute("Tmax", 0, 0) == st["T"].max()
    assert np.isclose(lmp.extract_compute("Hsum", 0, 0), st["H"].sum(), rtol=1e-14)
    assert lmp.extract_compute("nliq", 0, 0) == np.count_nonzero(st["phase"] == 1)
    # global outputs of fix slm: total enthalpy, liquid mass, T range
    assert np.isclose(lmp.extract_fix("hub", 0, 0), mass * st["H"].sum(), rtol=1e-13)
    assert np.isclose(lmp.extract_fix("hub", 0, 1, 1), mass * np.count_nonzero(st["phase"]),
                      rtol=1e-13)
    assert lmp.extract_fix("hub", 0, 1, 2) == st["T"].min()
    assert lmp.extract_fix("hub", 0, 1, 3) == st["T"].max()
    # the dump holds the same values
    step, fr = read_dump(dump)[-1]
    assert step == 50
    assert np.array_equal(fr["id"].astype(int), st["id"])
    for col, key in ((1, "H"), (2, "T"), (3, "fl"), (4, "phase")):
        assert np.array_equal(fr[f"f_hub[{col}]"], st[key])
    # phase follows the liquid fraction and the default threshold 0.5
    assert np.array_equal(st["phase"] == 1, st["fl"] > 0.5)
    assert 0 < np.count_nonzero(st["phase"]) < len(st["phase"])


def test_phase_threshold_option(lmp):
    run_lines(lmp, block(4))
    run_lines(lmp, [
        "variable T0 atom 1679+48*x/lx",
        f"fix hub all slm h 1.5e-4 temperature v_T0 phase_threshold 0.9 {STEEL}",
        "pair_style slm/conduction", "pair_coeff * *", "run 0"])
    st = lammps_slm.state(lmp)
    assert np.array_equal(st["phase"] == 1, st["fl"] > 0.9)
    assert np.any((st["fl"] > 0.5) & (st["fl"] <= 0.9))


def test_fix_modify_temperature_resets(lmp):
    run_lines(lmp, block(4))
    run_lines(lmp, [f"fix hub all slm h 1.5e-4 temperature 1500 {STEEL}",
                    "pair_style slm/conduction", "pair_coeff * *", "run 0",
                    "fix_modify hub temperature 1800", "run 0"])
    st = lammps_slm.state(lmp)
    assert np.all(st["T"] == 1800.0)
    assert np.all(st["phase"] == 1)
