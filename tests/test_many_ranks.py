"""The complete laser-melting model on more than two ranks: 3 ranks in a row and a
2 x 2 grid, whose ranks meet at edges and corners that a cut between two ranks never
has (ghosts from diagonal neighbours, forward and reverse exchanges through two
directions, the free drops' labels agreeing across four ranks), against 1 rank.

On a 2-core machine these runs oversubscribe the cores (the Open MPI lane passes
--oversubscribe in SLM_MPIRUN_ARGS); the decks are small enough for that."""

import re

import numpy as np
import pytest

from conftest import write_deck
from lammps_slm.run import run_deck
from test_flow_invariance import assert_same, final_state, run_case
from test_laser import STEEL
from test_surface import STYLES as SURFACE, geometry as surface_geometry

# the slab of the laser invariance tests (16 x 10 x 6 particles of 20 um), with every
# option of the example decks that exchanges data between ranks: the surface gradient
# of the Marangoni term, free drops' momentum (drops conserve: a union-find whose
# labels travel between ranks until they agree), particle shifting (its own pass and
# exchange), the connected melt pool (an occasional full list, labels exchanged), the
# energy balance and, with `balance`, a load balance that moves the cuts
STYLES = [
    f"fix hub all slm h 3e-5 temperature 1650 material 1 {STEEL}",
    "pair_style hybrid/overlay slm/flow delta 0.1 slm/conduction "
    "slm/surface gradient surface drops conserve",
    "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction", "pair_coeff * * slm/surface",
    "fix laser all slm/laser power 60 radius 6e-5 reflectance 0.7 absorption 1e5 "
    "position 0.8e-4 1e-4 velocity 0.5 0",
    "fix loss all slm/loss ambient 300 convection 20 radiation 0.4",
    "fix g all gravity 9.81 vector 0 0 -1",
    "fix shift all slm/shift coefficient 4",
    "fix dt all slm/dt 1",
    "compute energy all slm/energy",
    "compute pool all slm/meltpool criterion liquid pool connected top 1.2e-4",
    "thermo_style custom step time dt c_energy[2] c_energy[6] c_pool[5] c_pool[6] c_pool[7]",
    "thermo 50",
]
# what the comparison reads besides the particles: time, deposited energy, the
# balance's residual, the connected pool's length, width, depth and mass, the total
# enthalpy and the liquid mass
GLOBALS = ["time", "c_energy[2]", "c_energy[6]", "c_pool[5]", "c_pool[6]", "c_pool[7]",
           "c_pool[10]", "f_hub[1]", "f_hub[2]"]


STEPS = 100


def geometry(newton, procs):
    return [f"newton {newton}", f"processors {procs}", "units si", "atom_style sph",
            "boundary f f fm", "atom_modify map array",
            "lattice sc 2e-5 origin 0.5 0.5 0.5", "region box block 0 16 0 10 0 6",
            "create_box 1 box", "create_atoms 1 box", f"mass 1 {7200 * 8e-15}",
            "neighbor 2e-6 bin"]


def finish(steps, balance=False):
    """Run, print the globals (and the balancer's imbalance before and after its last
    rebalance), dump the particles."""
    lines = ["fix x0 all store/state 0 x y z", f"run {steps}"]
    if balance:
        lines.append("print 'IMBALANCE $(f_lb[3]:%.6g) $(f_lb:%.6g)'")
    for k, g in enumerate(GLOBALS):
        lines += [f"variable g{k} equal {g}", f"print 'GLOBAL {k} $(v_g{k}:%.17g)'"]
    lines.append("write_dump all custom final.dump id x y z vx vy vz f_hub[2] "
                 "f_x0[1] f_x0[2] f_x0[3] modify sort id format float %.17g")
    return lines


def deck(newton, procs, balance):
    lines = geometry(newton, procs)
    if balance:
        # the powder deck's balancer, every 50 steps, with the particles at x < 0.12 mm
        # weighing five times the others, so the cuts move off the lattice's middle
        lines += ["variable w atom 1+4*(x<1.2e-4)",
                  "fix lb all balance 50 1.0 shift xy 10 1.0 weight var w"]
    return lines + STYLES + finish(STEPS, balance)


def run(tmp_path, name, np_, newton="on", procs="* * *", balance=False, lines=None,
        by_site=True):
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    write_deck(d / "in.t", lines or deck(newton, procs, balance))
    _, log = run_deck(d / "in.t", np=np_, cwd=d)
    text = log.read_text()
    glob = np.array([float(v) for _, v in sorted(
        (int(k), v) for k, v in re.findall(r"^GLOBAL (\d+) (\S+)$", text, re.M))])
    grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", text).groups()
    imb = re.findall(r"^IMBALANCE (\S+) (\S+)$", text, re.M)
    return final_state(d, by_site), glob, tuple(int(g) for g in grid), imb


def assert_globals(g, gref, name):
    """The globals to 1e-9 relative; the residual, near zero, to 1e-9 of the deposit."""
    for k in range(len(GLOBALS)):
        scale = gref[1] if GLOBALS[k] == "c_energy[6]" else abs(gref[k])
        assert abs(g[k] - gref[k]) <= 1e-9 * scale, (name, GLOBALS[k])


@pytest.fixture(scope="module")
def grid_run(tmp_path_factory):
    """The deck on the 2 x 2 grid, newton on: its folder and globals (shared by the
    rank and the restart tests)."""
    d = tmp_path_factory.mktemp("grid")
    _, g, grid, _ = run(d, "np4_on", 4, procs="2 2 1")
    assert grid == (2, 2, 1)
    return d / "np4_on", g


@pytest.mark.mpi
def test_complete_model_on_three_and_four_ranks(tmp_path, grid_run):
    """1 rank (newton on) against 3 ranks in a row and 4 ranks in a 2 x 2 grid (newton on,
    and newton off with the cuts moved by fix balance) after 100 steps of the complete
    model: positions, velocities and temperatures to 1e-10 of their range, the time,
    deposited energy, energy residual and the connected pool's length, width, depth and
    liquid mass to 1e-9 relative (absolute for the residual: 1e-9 of the deposit)."""
    ref, gref, grid, _ = run(tmp_path, "np1", 1)
    assert grid == (1, 1, 1)
    assert np.max(np.abs(ref["vx"])) > 1e-4       # the pool moves
    assert ref["f_hub[2]"].max() > 1727           # and is molten
    assert gref[6] > 0 and gref[4] > 0            # a pool with mass and width
    assert_same(ref, final_state(grid_run[0]), 1e-10)
    assert_globals(grid_run[1], gref, "np4_on")
    for name, np_, newton, procs, balance, want in (
            ("np3", 3, "on", "3 1 1", False, (3, 1, 1)),
            ("np4_off_balance", 4, "off", "2 2 1", True, (2, 2, 1))):
        got, g, grid, imb = run(tmp_path, name, np_, newton, procs, balance)
        assert grid == want, name
        if balance:    # the cuts moved: the weighted imbalance fell from before to after
            before, after = map(float, imb[-1])
            assert before > 1.5 and after < before, imb
        assert_same(ref, got, 1e-10)
        assert_globals(g, gref, name)


@pytest.mark.mpi
def test_restart_on_other_rank_counts(tmp_path, grid_run):
    """write_restart on the 2 x 2 grid after 50 steps, read_restart on 1 rank and on 3
    ranks in a row, 50 more steps: the state of 100 steps on the 2 x 2 grid (the same
    atom ids), particles to 1e-10 and the globals (time, energies, the pool, enthalpy)
    to 1e-9 with the balance's residual, so every per-atom and global state of the
    complete model travels in the file whatever the ranks that read it."""
    half = STEPS // 2
    ref, gref = final_state(grid_run[0], by_site=False), grid_run[1]
    d = tmp_path / "write"
    d.mkdir()
    write_deck(d / "in.t", geometry("on", "2 2 1") + STYLES + [f"run {half}",
               f"write_restart {d / 'half.rst'}"])
    run_deck(d / "in.t", np=4, cwd=d)
    for np_, procs in ((1, "* * *"), (3, "3 1 1")):
        lines = (["newton on", f"processors {procs}", f"read_restart {d / 'half.rst'}",
                  "neighbor 2e-6 bin"] + STYLES + finish(half))
        got, g, grid, _ = run(tmp_path, f"read{np_}", np_, lines=lines, by_site=False)
        assert grid == ((1, 1, 1) if np_ == 1 else (3, 1, 1))
        assert g[0] == pytest.approx(gref[0], rel=1e-12)    # the time went on
        assert_same(ref, got, 1e-10)
        assert_globals(g, gref, f"read{np_}")


def rod_geometry(newton, procs):
    """test_surface's liquid cube on its solid slab, and above them a free liquid rod
    along x through the whole box (x = -3 to 25 lattice, 1.7 in radius), which sigma(T)
    pulls along its length (T rises with x)."""
    g = surface_geometry(newton)
    g[g.index("region box block -4 10 -4 10 -4 10")] = "region box block -4 26 -4 10 -4 12"
    k = g.index(f"mass * {7200e-12}")
    return (g[:1] + [f"processors {procs}"] + g[1:k] +
            ["region rod cylinder x 3.6 8.5 1.7 -3 25 units lattice",
             "create_atoms 2 region rod"] + g[k:])


def rod_momentum(state):
    """|sum v| / sum |v| of the rod's velocities along x and y (above z = 6 lattice)."""
    up = state["z"] > 6e-4
    v = np.c_[state["vx"][up], state["vy"][up]]
    assert up.sum() > 200 and np.abs(v).sum() > 0
    return np.linalg.norm(v.sum(0)) / np.linalg.norm(v, axis=1).sum()


@pytest.mark.mpi
def test_free_rod_across_four_ranks(tmp_path):
    """drops conserve with a free body longer than a rank's ghosts reach: a liquid rod
    through four ranks in a row (7.5 lattice each, ghosts to 3.1), whose parts learn the
    rod's one label (the smallest tag, on the first rank) only over several exchanges,
    and through a 2 x 2 grid (both cuts run through it). On every grid the rod is one
    body, so its surface forces sum to zero and its momentum along x and y stays zero
    to round-off (1e-12 of sum |v|; without drops conserve 7.8e-4), and the state
    after 100 steps is the 1-rank state to 1e-10, newton on and off. (Stopped after one
    exchange, the labels split the rod into bodies of their own and the 4 x 1 x 1 state
    moves off the 1-rank one.)"""
    conserve = [l.replace("slm/surface", "slm/surface drops conserve")
                if l.startswith("pair_style") else l for l in SURFACE]
    ref = run_case(tmp_path, "np1", rod_geometry("on", "* * *") + conserve + ["run 100"], 1)
    assert rod_momentum(ref) <= 1e-12
    free = run_case(tmp_path, "none", rod_geometry("on", "* * *") + SURFACE + ["run 100"], 1)
    assert rod_momentum(free) > 1e-4    # 7.8e-4
    for newton, procs in (("on", "4 1 1"), ("off", "2 2 1")):
        name = f"np4_{newton}"
        got = run_case(tmp_path, name, rod_geometry(newton, procs) + conserve + ["run 100"], 4)
        grid = procs.replace(" ", " by ")
        assert f"{grid} MPI processor grid" in (tmp_path / name / "log.lammps").read_text()
        assert rod_momentum(got) <= 1e-12
        assert_same(ref, got, 1e-10)


def test_oversubscribed_runs_throttle_mpich():
    """run_deck switches MPICH's progress throttle on only for more ranks than cores,
    and keeps a value the environment already sets."""
    import os
    from lammps_slm.run import THROTTLE, oversubscribed_env
    cores = len(os.sched_getaffinity(0))
    assert oversubscribed_env({"A": "1"}, cores) == {"A": "1"}
    over = oversubscribed_env({"A": "1"}, cores + 1)
    assert over == dict({"A": "1"}, **THROTTLE)
    mine = {"MPIR_CVAR_CH4_PROGRESS_THROTTLE": "0"}
    assert oversubscribed_env(mine, cores + 1)["MPIR_CVAR_CH4_PROGRESS_THROTTLE"] == "0"
