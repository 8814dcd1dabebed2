"""Rank invariance, newton on/off and restart continuity of the thermal model."""

import numpy as np
import pytest

from conftest import STEEL, block, dump_by_id, write_deck
from lammps_slm.run import run_deck

SETUP = [
    "variable T0 atom 1650+150*sin(3*x/lx)*cos(2*PI*y/ly)",
    "variable Tb equal 1800+2e5*time",
]
STYLES = [
    f"fix hub all slm h 1.5e-4 temperature v_T0 {STEEL}",
    "region hot block INF 2 INF INF INF INF",
    "group hot region hot",
    "fix hold hot slm/temperature v_Tb",
    "pair_style slm/conduction",
    "pair_coeff * *",
    "timestep 5e-5",
    "thermo 100",
]


def deck(newton="on", steps=300):
    return ([f"newton {newton}"] + block(12, boundary="f p p") + SETUP + STYLES +
            [f"run {steps}", "variable E equal f_hold[2]", "print 'HEAT ${E}'",
             "write_dump all custom final.dump id f_hub[1] f_hub[2] modify sort id "
             "format float %.17g"])


def heat(log):
    return float([line for line in open(log) if line.startswith("HEAT ")][-1].split()[1])


def final_T(tmp_path, name, lines, np_):
    d = tmp_path / name
    d.mkdir()
    write_deck(d / "in.t", lines)
    run_deck(d / "in.t", np=np_, cwd=d)
    return dump_by_id(d / "final.dump", "f_hub[2]")


@pytest.mark.mpi
def test_ranks_and_newton(tmp_path):
    """1 and 2 MPI ranks, newton on and off: the same temperatures to 1e-10 relative."""
    ref = final_T(tmp_path, "np1_on", deck("on"), 1)
    ids = sorted(ref)
    Tref = np.array([ref[i] for i in ids])
    assert np.ptp(Tref) > 10.0    # a real transient, not a uniform field
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = final_T(tmp_path, f"np{np_}_{newton}", deck(newton), np_)
        T = np.array([got[i] for i in ids])
        assert np.max(np.abs(T - Tref) / Tref) <= 1e-10, (np_, newton)


@pytest.mark.mpi
@pytest.mark.parametrize("np_", [1, 2])
def test_restart_continues_exactly(tmp_path, np_):
    """write_restart after 150 steps, read_restart, 150 more: the same state as 300
    uninterrupted steps (enthalpy to round-off, 1e-14 relative), and the Dirichlet
    fix's accumulated heat carries over."""
    straight = final_T(tmp_path, "straight", deck("on", 300), np_)
    first = [line for line in deck("on", 150) if not line.startswith(("write_dump", "print"))]
    first += ["write_restart half.restart"]
    d = tmp_path / "two"
    d.mkdir()
    write_deck(d / "in.a", first)
    run_deck(d / "in.a", np=np_, cwd=d, log="log.a")
    second = (["read_restart half.restart", "neighbor 1e-05 bin"] + SETUP + STYLES[:1] +
              STYLES[3:] +
              ["run 150", "variable E equal f_hold[2]",
               "print 'HEAT ${E}'",
               "write_dump all custom final.dump id f_hub[1] f_hub[2] modify sort id "
               "format float %.17g"])
    write_deck(d / "in.b", second)
    run_deck(d / "in.b", np=np_, cwd=d, log="log.b")
    got = dump_by_id(d / "final.dump", "f_hub[2]")
    ids = sorted(straight)
    a = np.array([straight[i] for i in ids])
    b = np.array([got[i] for i in ids])
    assert np.max(np.abs(a - b) / a) <= 1e-14
    q_straight = heat(tmp_path / "straight" / "log.lammps")
    assert q_straight > 0
    assert abs(heat(d / "log.b") - q_straight) <= 1e-12 * q_straight


@pytest.mark.mpi
def test_state_migrates_with_atoms(tmp_path):
    """Atoms carried across the rank boundary by fix move keep their thermal state
    (pack/unpack_exchange): 1 and 2 ranks agree to 1e-10 while conducting."""
    lines = (block(12) + SETUP[:1] + STYLES[:1] + STYLES[4:] +
             ["fix mv all move linear 0.1 0 0", "run 300",
              "write_dump all custom final.dump id x f_hub[1] f_hub[2] modify sort id "
              "format float %.17g"])
    a = final_T(tmp_path, "np1", lines, 1)
    b = final_T(tmp_path, "np2", lines, 2)
    ids = sorted(a)
    Ta = np.array([a[i] for i in ids])
    Tb = np.array([b[i] for i in ids])
    assert np.ptp(Ta) > 10.0
    assert np.max(np.abs(Ta - Tb) / Ta) <= 1e-10
    # every atom moved 0.1 m/s * 300 * 5e-5 s = 1.5e-3 m, more than the periodic box
    # (1.2e-3 m): all of them crossed the boundary between the two subdomains


def sheet_deck(procs, newton):
    """A steel sheet three particles thick, free on all sides, T rising along x:
    the middle layer's grad C cancels, so its surface normal is undefined."""
    return [f"newton {newton}", f"processors {procs}", "units si", "atom_style sph",
            "boundary f f f", "atom_modify map array", "lattice sc 1e-4 origin 0.5 0.5 0.5",
            "region box block -4 10 -4 10 -4 2", "create_box 1 box",
            "region sheet block -3 9 -3 9 -3 0", "create_atoms 1 region sheet",
            "mass 1 7.2e-9", "neighbor 1e-5 bin", "variable T0 atom 1500+2e5*x",
            f"fix hub all slm h 1.5e-4 temperature v_T0 {STEEL}",
            "pair_style slm/conduction surface image", "pair_coeff * *",
            "timestep 5e-5", "run 20",
            "write_dump all custom final.dump id x y z f_hub[2] modify sort id "
            "format float %.17g"]


@pytest.mark.mpi
@pytest.mark.parametrize("procs", ["* 1 1", "1 * 1"])
def test_thin_sheet_ranks_and_newton(tmp_path, procs):
    """The image conduction of a sheet three particles thick: the same temperatures
    on 1 and 2 ranks (the cut through the sheet or beside it), newton on and off, to
    1e-12. The middle layer has no surface plane; before it was given none, its
    round-off gradient set a normal that depended on the ranks (0.1 K in one step)."""
    def temps(name, np_, newton):
        d = tmp_path / name
        d.mkdir()
        write_deck(d / "in.t", sheet_deck(procs, newton))
        run_deck(d / "in.t", np=np_, cwd=d)
        from lammps_slm.run import read_dump
        _, fr = read_dump(d / "final.dump")[-1]
        order = np.lexsort((fr["x"], fr["y"], fr["z"]))
        return fr["f_hub[2]"][order]
    ref = temps("np1_on", 1, "on")
    assert np.ptp(ref) > 100.0
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        T = temps(f"np{np_}_{newton}", np_, newton)
        assert np.max(np.abs(T - ref) / ref) <= 1e-12, (np_, newton)


def melt_deck(steps, every_step_dump=True):
    """A liquid stripe (x < 0.3 mm, 1750 K) beside cold solid steel (1300 K): the stripe
    freezes, so its peak f_L (1) stays above the present one."""
    lines = (block(8, boundary="f p p") +
             ["variable T0 atom 1300+450*(x<3e-4)", STYLES[0]] + STYLES[4:] +
             (["dump fl all custom 1 fl.dump id f_hub[3]",
               "dump_modify fl sort id format float %.17g"] if every_step_dump else []) +
             [f"run {steps}"])
    return lines


def peak_column(d):
    return dump_by_id(d / "final.dump", "f_hub[13]")


FINAL_PEAK = ("write_dump all custom final.dump id f_hub[3] f_hub[13] modify sort id "
              "format float %.17g")


@pytest.mark.mpi
@pytest.mark.parametrize("np_", [1, 2])
def test_peak_liquid_fraction_is_the_largest_of_every_step(tmp_path, np_):
    """fix slm's column 13 is the largest f_L of every step (a dump every step, to the
    bit), and it carries over write_restart/read_restart: 100 + 100 steps give the
    uninterrupted run's peak to the bit."""
    from lammps_slm.run import read_dump
    d = tmp_path / "straight"
    d.mkdir()
    write_deck(d / "in.t", melt_deck(200) + [FINAL_PEAK])
    run_deck(d / "in.t", np=np_, cwd=d)
    frames = read_dump(d / "fl.dump")
    assert len(frames) == 201
    ids = np.sort(frames[0][1]["id"].astype(int))
    fl = np.array([[dict(zip(f["id"].astype(int), f["f_hub[3]"]))[i] for i in ids]
                   for _, f in frames])
    peak = peak_column(d)
    peak = np.array([peak[i] for i in ids])
    assert np.array_equal(peak, fl.max(axis=0))
    # a real test: particles that melted (partly) and froze again
    refrozen = (peak > 0.5) & (fl[-1] < peak - 0.2)
    assert refrozen.sum() >= 64, refrozen.sum()
    r = tmp_path / "two"
    r.mkdir()
    write_deck(r / "in.a", melt_deck(100, False) + ["write_restart half.restart"])
    run_deck(r / "in.a", np=np_, cwd=r, log="log.a")
    write_deck(r / "in.b", ["read_restart half.restart", "neighbor 1e-05 bin",
                            "variable T0 atom 1300", STYLES[0]] +
               STYLES[4:] + ["run 100", FINAL_PEAK])
    run_deck(r / "in.b", np=np_, cwd=r, log="log.b")
    got = peak_column(r)
    assert np.array_equal(np.array([got[i] for i in ids]), peak)
