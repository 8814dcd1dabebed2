"""fix slm/shift: particle shifting regularises the liquid, leaves a free surface
where it is, touches neither velocities nor enthalpies; 1 vs 2 ranks, newton on/off,
restart."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import write_deck
from lammps_slm.run import LammpsError, read_dump, run_deck
from test_flow_invariance import assert_same, run_case
from test_surface import STYLES as SURFACE_STYLES
from test_surface import assert_restart_exact
from test_surface import geometry as surface_geometry

LIQUID = ("material 1 density 1000 law constant cp 4000 k 0.6 state liquid "
          "viscosity 1e-3 sound_speed 10 beta 0 T_ref 300 surface_tension 0")
DX = 1e-4


def block(boundary, zcells, seed=None, vx=1.0):
    """A liquid block of 8 x 8 x zcells sites (dx = 1e-4 m) moving at vx in x;
    seed: displace every particle by up to 0.2 dx at random."""
    lines = ["units si", "atom_style sph", f"boundary {boundary}", "atom_modify map array",
             f"lattice sc {DX} origin 0.5 0.5 0.5",
             f"region box block 0 8 0 8 {-4 if 'f' in boundary else 0} "
             f"{zcells + 4 if 'f' in boundary else zcells}",
             "create_box 1 box", f"region liq block 0 8 0 8 0 {zcells}",
             "create_atoms 1 region liq", f"mass 1 {1000 * DX ** 3}", f"neighbor {0.1 * DX} bin",
             "neigh_modify every 1 delay 0 check yes"]
    if seed is not None:
        lines.append(f"displace_atoms all random {0.2 * DX} {0.2 * DX} {0.2 * DX} {seed} units box")
    lines += [f"velocity all set {vx} 0 0 units box",
              f"fix hub all slm h {1.5 * DX} temperature 300 {LIQUID}",
              "pair_style hybrid/overlay slm/flow slm/surface",
              "pair_coeff * * slm/flow", "pair_coeff * * slm/surface",
              "timestep 2e-6", "thermo 100"]
    return lines


def final(tmp_path, name, lines):
    d = tmp_path / name
    d.mkdir()
    write_deck(d / "in.t", lines + [
        "write_dump all custom final.dump id x y z vx vy vz f_hub[1] f_hub[6] "
        "modify sort id format float %.17g"])
    run_deck(d / "in.t", np=1, cwd=d)
    return read_dump(d / "final.dump")[-1][1]


def colour_spread(fr, box):
    """Standard deviation of the colour C and the smallest pair distance (periodic)."""
    pts = np.stack([fr["x"], fr["y"], fr["z"]], axis=1) % box
    d, _ = cKDTree(pts, boxsize=box).query(pts, k=2)
    return np.std(fr["f_hub[6]"]), d[:, 1].min()


def test_shift_regularises_a_disordered_liquid(tmp_path):
    """A periodic liquid block, its lattice disordered by up to 0.2 dx, translating at
    1 m/s: there are no forces (uniform velocity, rho = rho0), so without shifting it
    keeps its disorder exactly. With fix slm/shift for 400 steps (0.4 dx of travel per
    100 steps) the spread of the colour C falls by more than half and the closest pair
    moves apart, while velocities and enthalpies stay exactly as they were (shifting
    moves positions only: momentum, kinetic energy and enthalpy are untouched)."""
    box = np.array([8, 8, 8]) * DX
    base = block("p p p", 8, seed=4871)
    plain = final(tmp_path, "plain", base + ["fix shift all slm/shift", "run 0"])
    shifted = final(tmp_path, "shifted", base + ["fix shift all slm/shift", "run 400"])
    s0, d0 = colour_spread(plain, box)
    s1, d1 = colour_spread(shifted, box)
    assert s0 > 0.01    # a real disorder to begin with
    assert s1 < 0.5 * s0, (s0, s1)
    assert d1 > d0, (d0, d1)
    for k in ("vx", "vy", "vz", "f_hub[1]"):
        scale = np.max(np.abs(plain[k])) or 1.0
        assert np.max(np.abs(shifted[k] - plain[k])) <= 1e-12 * scale, k


def test_shift_leaves_a_flat_free_surface(tmp_path):
    """A regular liquid slab with free top and bottom faces, periodic in x and y, moving
    at 1 m/s along its surfaces: the gradient sums of the layers within the kernel
    support of either face point along the normal (the lattice is regular), and the
    free-surface projection removes exactly that part, so after 300 steps no particle
    has moved off its layer (1e-9 dx). A projection that missed a layer would move
    it by about 0.1 dx per 100 steps."""
    lines = block("p p f", 8) + ["fix shift all slm/shift", "run 300"]
    fr = final(tmp_path, "slab", lines)
    z0 = (np.floor(fr["z"] / DX) + 0.5) * DX
    assert np.max(np.abs(fr["z"] - z0)) <= 1e-9 * DX


def test_shift_shares_the_conduction_sums(tmp_path):
    """With pair slm/conduction's surface images the shift takes its gradient and
    tensile sums from the conduction pair's colour sums instead of its own kernel
    pass. The two routes sum the same terms in another order: on the disordered slab
    (free faces, so the surface projection acts) at one temperature, where conduction
    exchanges nothing, `surface none` (own sums) and `surface image` (shared) give the
    same positions after 200 steps to round-off (1e-10 dx), and the shift did move
    the particles (more than 1e-3 dx)."""
    def run(name, surface, cmds):
        lines = [ln.replace("slm/flow slm/surface",
                            f"slm/flow slm/conduction surface {surface} slm/surface")
                 for ln in block("p p f", 8, seed=4871)]
        return final(tmp_path, name, lines + ["pair_coeff * * slm/conduction"] + cmds)

    own = run("own", "none", ["fix shift all slm/shift", "run 200"])
    shared = run("shared", "image", ["fix shift all slm/shift", "run 200"])
    still = run("still", "image", ["run 200"])
    moved = max(np.max(np.abs(own[k] - still[k])) for k in ("x", "y", "z"))
    assert moved > 1e-3 * DX, moved
    for k in ("x", "y", "z"):
        assert np.max(np.abs(own[k] - shared[k])) <= 1e-10 * DX, k


@pytest.mark.mpi
def test_shift_ranks_and_newton(tmp_path):
    """The liquid cube of test_surface (capillary, Marangoni and wall forces) with
    shifting: the same positions, velocities and temperatures on 1 and 2 ranks, newton
    on and off, after 200 steps (1e-10 relative); and shifting did move particles."""
    styles = SURFACE_STYLES + ["fix shift all slm/shift"]
    ref = run_case(tmp_path, "np1_on", surface_geometry("on") + styles + ["run 200"], 1)
    plain = run_case(tmp_path, "noshift", surface_geometry("on") + SURFACE_STYLES +
                     ["run 200"], 1)
    assert np.max(np.abs(ref["x"] - plain["x"])) > 1e-4 * DX
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = run_case(tmp_path, f"np{np_}_{newton}",
                       surface_geometry(newton) + styles + ["run 200"], np_)
        assert_same(ref, got, 1e-10)


@pytest.mark.mpi
def test_shift_restart_continues_exactly(tmp_path):
    """write_restart after 100 steps and 100 more from the restart file: the state of
    200 uninterrupted steps (1e-12 relative): the shift pending at the restart is
    per-atom restart data."""
    assert_restart_exact(tmp_path, SURFACE_STYLES + ["fix shift all slm/shift"])


def test_shift_names_a_blown_up_particle(tmp_path):
    """A liquid particle expanded beyond the kernel's support (rho = rho0 / 100, so
    its spacing (m/rho)^(1/3) = 4.6 dx > 2h and W(dp) = 0: an infinite weight of the
    anti-clustering term), the state a drop is in right after a blow-up: the fix stops
    with an error naming the particle instead of LAMMPS's later "Non-numeric atom
    coords" (the way the point-deposit spot run at dx = 12.5 um ended)."""
    d = tmp_path / "b"
    d.mkdir()
    write_deck(d / "in.t", block("p p p", 8) + ["fix s all slm/shift", "set atom 100 sph/rho 10",
                                                "run 5"])
    with pytest.raises(LammpsError) as err:
        run_deck(d / "in.t", np=1, cwd=d)
    assert "Fix slm/shift: shift of atom 100 is not finite" in str(err.value)
    assert "the flow has blown up" in str(err.value)
