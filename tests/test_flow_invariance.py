"""Melt flow: 1 vs 2 ranks, newton on/off, restart; phase switching integration."""

import numpy as np
import pytest

from conftest import write_deck
from lammps_slm.run import read_dump, run_deck

STEEL_FLOW = ("density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
              "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1 "
              "viscosity 6e-3 sound_speed 10 beta 1.06e-5 T_ref 300")


def geometry(newton="on"):
    return [f"newton {newton}", "units si", "atom_style sph", "boundary f f f",
            "atom_modify map array", "lattice sc 1e-4 origin 0.5 0.5 0.5",
            "region box block -3 11 -3 7 -3 9", "create_box 1 box",
            "region outer block -3 11 -3 7 -3 6",
            "create_atoms 1 region outer", f"mass 1 {7200e-12}", "neighbor 1e-5 bin",
            "variable pool atom (x>0)*(x<8e-4)*(y>0)*(y<4e-4)*(z>2e-4)"]


# a steel block, the top part molten and moving (a sloshing melt pool in its solid)
STYLES = [
    "variable T0 atom 1500+400*v_pool",
    f"fix hub all slm h 1.5e-4 temperature v_T0 material 1 {STEEL_FLOW}",
    "pair_style hybrid/overlay slm/flow slm/conduction",
    "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction",
    "fix g all gravity 9.81 vector 0 0 -1",
    "fix dt all slm/dt 1",
    "thermo 50",
]
INIT_V = ["variable vx atom 0.05*sin(PI*x/8e-4)*v_pool",
          "velocity all set v_vx 0 0 units box"]


def final_state(d, by_site=True):
    """Final state ordered by each particle's initial lattice site: create_atoms
    numbers atoms differently on 1 and 2 ranks, so ids cannot be compared."""
    step, fr = read_dump(d / "final.dump")[-1]
    if by_site:
        site = [np.round(fr[f"f_x0[{k}]"] / 1e-5).astype(np.int64) for k in (3, 2, 1)]
        order = np.lexsort(site)
    else:
        order = np.argsort(fr["id"])
    return {k: fr[k][order] for k in ("x", "y", "z", "vx", "vy", "vz", "f_hub[2]")}


def run_case(tmp_path, name, lines, np_, by_site=True):
    d = tmp_path / name
    d.mkdir()
    write_deck(d / "in.t", lines[:-1] + ["fix x0 all store/state 0 x y z"] + lines[-1:] + [
        "write_dump all custom final.dump id x y z vx vy vz f_hub[2] f_x0[1] f_x0[2] f_x0[3] "
        "modify sort id format float %.17g"])
    run_deck(d / "in.t", np=np_, cwd=d)
    return final_state(d, by_site)


def assert_same(a, b, tol):
    for k in a:
        scale = np.max(np.abs(a[k])) or 1.0
        assert np.max(np.abs(a[k] - b[k])) <= tol * scale, k


@pytest.mark.mpi
def test_flow_ranks_and_newton(tmp_path):
    """Same positions, velocities and temperatures on 1 and 2 ranks, newton on/off,
    after 200 steps, from the very first step (issue 3: 1e-10 relative)."""
    ref = run_case(tmp_path, "np1_on", geometry("on") + INIT_V + STYLES + ["run 200"], 1)
    assert np.max(np.abs(ref["vx"])) > 1e-3    # the melt moves
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = run_case(tmp_path, f"np{np_}_{newton}",
                       geometry(newton) + INIT_V + STYLES + ["run 200"], np_)
        assert_same(ref, got, 1e-10)


@pytest.mark.mpi
@pytest.mark.parametrize("np_", [1, 2])
def test_flow_restart_continues_exactly(tmp_path, np_):
    straight = run_case(tmp_path, "straight", geometry() + INIT_V + STYLES + ["run 200"], np_,
                        by_site=False)    # same ranks: the ids match
    d = tmp_path / "two"
    d.mkdir()
    write_deck(d / "in.a", geometry() + INIT_V + STYLES + ["run 100", "write_restart half.rst"])
    run_deck(d / "in.a", np=np_, cwd=d, log="log.a")
    write_deck(d / "in.b", ["read_restart half.rst", "neighbor 1e-5 bin",
                            "variable pool atom (x>0)*(x<8e-4)*(y>0)*(y<4e-4)*(z>2e-4)"] + STYLES +
               ["run 100", "write_dump all custom final.dump id x y z vx vy vz f_hub[2] "
                "modify sort id format float %.17g"])
    run_deck(d / "in.b", np=np_, cwd=d, log="log.b")
    assert_same(straight, final_state(d, by_site=False), 1e-12)


@pytest.mark.mpi
@pytest.mark.xfail(strict=True, reason="known limitation: without density diffusion the "
                   "last liquid particles of the refreezing pool rattle in their solid "
                   "pocket (density noise +-10 %, 1-2 m/s) until four of them escape at "
                   "the free surface and leave the box (Lost atoms, step 3500)")
def test_phase_switching_without_density_diffusion(tmp_path):
    """The same melt and refreeze without density diffusion. It failed with the plain
    conduction sum (pair slm/conduction surface none), passed with the surface images
    as they were from the session of 2026-12-21, and fails again since their image
    distance is bounded below by the pair's distance (session of 2026-12-22,
    twelfth): the lone liquid particles' rattling is the flow's, and the small change
    of the surface's cooling only decides whether one of them escapes before it
    freezes. With density diffusion (test_phase_switching) the pool refreezes cleanly."""
    phase_switching(tmp_path, "")


@pytest.mark.mpi
def test_phase_switching(tmp_path):
    phase_switching(tmp_path, " delta 0.1")


def phase_switching(tmp_path, flow_args):
    """A steel block heated from the top partly melts, then (heater off, base
    cooled) resolidifies. At every output: liquid (f_L > 0.5) particles are the
    only ones that move; every other particle has v = 0 and has not moved since
    the previous output if it was solid there too; no particle is lost."""
    lines = geometry() + [
        f"fix hub all slm h 1.5e-4 temperature 1600 material 1 {STEEL_FLOW}",
        f"pair_style hybrid/overlay slm/flow{flow_args} slm/conduction",
        "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction",
        "fix g all gravity 9.81 vector 0 0 -1",
        "region top block 2e-4 6e-4 1e-4 3e-4 4.5e-4 INF units box", "group top region top",
        "region base block INF INF INF INF INF -2e-4 units box", "group base region base",
        "fix heat top slm/temperature 2000",
        "fix dt all slm/dt 1",
        "dump d all custom 200 phases.dump id x y z vx vy vz f_hub[3] f_hub[4]",
        "dump_modify d sort id format float %.17g",
        "run 400", "unfix heat", "fix cool base slm/temperature 800", "run 6000"]
    d = tmp_path / "ps"
    d.mkdir()
    write_deck(d / "in.t", lines)
    run_deck(d / "in.t", np=2, cwd=d)
    frames = read_dump(d / "phases.dump")
    n0 = len(frames[0][1]["id"])
    melted = resolid = False
    prev = None
    for step, fr in frames:
        assert len(fr["id"]) == n0
        fl, ph = fr["f_hub[3]"], fr["f_hub[4]"]
        speed = np.abs(fr["vx"]) + np.abs(fr["vy"]) + np.abs(fr["vz"])
        assert np.array_equal(ph == 1, fl > 0.5)
        assert np.all(speed[ph == 0] == 0.0)
        if prev is not None:
            both_solid = (ph == 0) & (prev["ph"] == 0)
            for k in ("x", "y", "z"):
                assert np.array_equal(fr[k][both_solid], prev[k][both_solid])
        if np.any(ph == 1):
            melted = True
        if melted and prev is not None and np.count_nonzero(ph) < np.count_nonzero(prev["ph"]):
            resolid = True
        prev = {"ph": ph, "x": fr["x"], "y": fr["y"], "z": fr["z"]}
    assert melted and resolid
    assert np.count_nonzero(frames[-1][1]["f_hub[4]"]) < max(
        np.count_nonzero(fr["f_hub[4]"]) for _, fr in frames)
