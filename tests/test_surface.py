"""Surface tension (issue 4): verification cases at CI resolution, flat surface at
rest, 1 vs 2 ranks, newton on/off, restart."""

import numpy as np
import pytest

from conftest import write_deck
from lammps_slm.run import read_dump, run_deck
from test_flow import verify
from test_flow_invariance import assert_same, run_case

# a liquid cube on a solid slab (3-D), heated on one side so that sigma(T) varies
# along its surface: capillary and Marangoni forces, conduction, walls, gravity
FLUID = "density 7200 law constant cp 700 k 30 viscosity 6e-3 sound_speed 10 beta 0 T_ref 1800"


def geometry(newton="on"):
    return [f"newton {newton}", "units si", "atom_style sph", "boundary f f f",
            "atom_modify map array", "lattice sc 1e-4 origin 0.5 0.5 0.5",
            "region box block -4 10 -4 10 -4 10", "create_box 2 box",
            "region slab block -3 9 -3 9 -3 0", "create_atoms 1 region slab",
            "region cube block 1 6 1 6 0 5", "create_atoms 2 region cube",
            f"mass * {7200e-12}", "neighbor 1e-5 bin"]


STYLES = [
    "variable T0 atom 1800+20000*x",
    "fix hub all slm h 1.5e-4 temperature v_T0 "
    f"material 1 {FLUID} state solid "
    f"material 2 {FLUID} state liquid surface_tension 1.5 dsigma_dT -4e-4 T_sigma 1800",
    "pair_style hybrid/overlay slm/flow slm/conduction slm/surface",
    "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction", "pair_coeff * * slm/surface",
    "fix g all gravity 9.81 vector 0 0 -1",
    "fix dt all slm/dt 1",
    "thermo 50",
]


@pytest.mark.mpi
@pytest.mark.verification
def test_static_drops(tmp_path):
    """Circular (2-D, R = 15 and 25 dx) and spherical (3-D, R = 6 and 8 dx) drops at
    rest: interior pressure within 5 % of (d-1) sigma/R and the mean curvature of the
    surface particles within 5 % of (d-1)/R (issue 4)."""
    r = verify("static_drop", tmp_path)
    assert len(r["criteria"]) == 8
    for name, c in r["criteria"].items():
        assert c["value"] <= 0.05, name


@pytest.mark.mpi
@pytest.mark.verification
def test_square_droplet(tmp_path):
    """SPEC 3.2 at 25 x 25 particles: the square relaxes to a circle (circularity
    >= 0.99) of radius a/sqrt(pi) within 1 %, interior pressure sigma/R within 5 %."""
    m = verify("square_droplet", tmp_path, np_=1)["metrics"]    # 625 particles: 1 rank
    assert m["circularity_initial"] < 0.81
    assert m["circularity_final"] >= 0.99
    assert abs(m["radius_rel_error"]) <= 0.01
    assert abs(m["pressure_rel_error"]) <= 0.05
    assert m["time_to_circularity_0.99_s"] < m["t_end"]


@pytest.mark.mpi
@pytest.mark.verification
def test_marangoni_layer(tmp_path):
    """Closed liquid layer on a solid floor with T = T0 + G x held: the surface moves
    towards the cold end (high sigma) at the analytic steady speed of the creeping
    flow with return flow within 10 % (issue 4), evaluated at the top layer's depth;
    the flow is smooth along the middle of the layer and has settled (KE no longer
    rising)."""
    m = verify("marangoni_layer", tmp_path)["metrics"]
    assert m["top_layer_speed"] < 0
    assert abs(m["speed_ratio"] - 1.0) <= 0.1
    assert m["top_layer_speed_rel_std"] <= 0.1
    assert m["ke_last_over_midrun"] <= 1.0


@pytest.mark.mpi
@pytest.mark.verification
def test_oscillating_drop(tmp_path):
    """2-D drop (R = 20 dx) released as an ellipse at rest: the mode-2 period within
    5 % of Rayleigh-Lamb's 2 pi sqrt(rho R^3/(6 sigma)) (issue 4), from a damped-cosine
    fit that describes the signal (misfit below 5 %) and decays (damping > 0)."""
    m = verify("oscillating_drop", tmp_path, np_=1)["metrics"]    # 1260 particles: 1 rank
    assert abs(m["period_rel_error"]) <= 0.05
    assert abs(m["period_zero_crossings"] / m["period_exact"] - 1.0) <= 0.05
    assert m["fit_rel_misfit"] < 0.05
    assert m["damping_rate"] > 0


@pytest.mark.mpi
def test_flat_surface_stays_at_rest(tmp_path):
    """A periodic liquid layer on a solid floor settling under gravity: surface
    tension on a flat surface adds no force (kappa = 0, no self-acceleration), so
    the motion equals that without surface tension to round-off."""
    def lines(sigma):
        return ["units si", "atom_style sph", "boundary p p f", "atom_modify map array",
                "lattice sc 1e-4 origin 0.5 0.5 0.5", "region box block 0 6 0 6 -3 10",
                "create_box 2 box", "region floor block 0 6 0 6 -3 0",
                "region layer block 0 6 0 6 0 6", "create_atoms 1 region floor",
                "create_atoms 2 region layer", f"mass * {1000e-12}", "neighbor 1e-5 bin",
                "fix hub all slm h 1.5e-4 temperature 300 "
                "material 1 density 1000 law constant cp 4000 k 0.6 state solid "
                "viscosity 0.01 sound_speed 2 beta 0 T_ref 300 "
                "material 2 density 1000 law constant cp 4000 k 0.6 state liquid "
                f"viscosity 0.01 sound_speed 2 beta 0 T_ref 300 surface_tension {sigma}",
                "pair_style hybrid/overlay slm/flow slm/surface",
                "pair_coeff * * slm/flow", "pair_coeff * * slm/surface",
                "fix g all gravity 9.81 vector 0 0 -1", "timestep 2e-5", "run 300"]
    plain = run_case(tmp_path, "sigma0", lines("0"), 1, by_site=False)
    d = tmp_path / "sigma"
    d.mkdir()
    write_deck(d / "in.t", lines("0.07") + [
        "write_dump all custom final.dump id x y z vx vy vz f_hub[2] f_hub[10] f_hub[11] "
        "type modify sort id format float %.17g"])
    run_deck(d / "in.t", np=1, cwd=d)
    fr = read_dump(d / "final.dump")[-1][1]
    top = (fr["type"] == 2) & (fr["z"] > fr["z"][fr["type"] == 2].max() - 5e-5)
    # exactly the top layer of the liquid is flagged, and its curvature vanishes
    assert np.array_equal(fr["f_hub[11]"][fr["type"] == 2] > 0.5, top[fr["type"] == 2])
    assert np.max(np.abs(fr["f_hub[10]"][top])) <= 1e-6    # 1/m, against 1/dx = 1e4
    assert np.max(np.abs(plain["vz"])) > 1e-5    # the layer does settle
    vscale = max(np.max(np.abs(plain[k])) for k in ("vx", "vy", "vz"))
    for k in ("vx", "vy", "vz"):
        assert np.max(np.abs(fr[k] - plain[k])) <= 1e-9 * vscale, k
    assert np.max(np.abs(fr["z"] - plain["z"])) <= 1e-12 * np.max(np.abs(plain["z"]))


@pytest.mark.mpi
def test_surface_ranks_and_newton(tmp_path):
    """Capillary and Marangoni forces on a liquid cube on a solid slab: the same
    positions, velocities and temperatures on 1 and 2 ranks, newton on/off, after
    200 steps (1e-10 relative)."""
    ref = run_case(tmp_path, "np1_on", geometry("on") + STYLES + ["run 200"], 1)
    assert np.max(np.abs(ref["vx"])) > 1e-3    # surface tension drives the cube
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = run_case(tmp_path, f"np{np_}_{newton}", geometry(newton) + STYLES + ["run 200"], np_)
        assert_same(ref, got, 1e-10)


def drop_geometry(newton="on"):
    """The cube on its slab and a free drop beside it, more than the support 2h from
    both, which the cut between two ranks (processors * 1 1, at x = 11) splits."""
    g = geometry(newton)
    g[g.index("region box block -4 10 -4 10 -4 10")] = "region box block -4 26 -4 10 -4 12"
    return g[:1] + ["processors * 1 1"] + g[1:] + [
        "region drop sphere 11 3.6 7.5 2.2 units lattice", "create_atoms 2 region drop"]


def free_drop_momentum(state):
    """|sum v| / sum |v| of the free drop's horizontal velocities (gravity adds the
    same vz to every particle): the particles beyond x = 7.2 and above z = 2.5 lattice
    (the cube's liquid spreads along the slab's top)."""
    up = (state["x"] > 7.2e-4) & (state["z"] > 2.5e-4)
    v = np.c_[state["vx"][up], state["vy"][up]]
    assert up.sum() > 40 and np.abs(v).sum() > 0
    return np.linalg.norm(v.sum(0)) / np.linalg.norm(v, axis=1).sum()


@pytest.mark.mpi
def test_free_drop_conserves_momentum_ranks_and_newton(tmp_path):
    """drops conserve: the surface forces on a free drop (a cut-out sphere relaxing
    under capillary and Marangoni forces, sigma falling along x) sum to zero, so its
    horizontal momentum stays zero to round-off (equal masses: |sum v| <= 1e-12
    sum |v|), while the cube resting on the slab keeps its uncorrected forces. Without
    it the CSF force propels the drop (|sum v| above 0.1 % of sum |v|). 1 and 2 ranks
    (the cut runs through the drop), newton on/off: the same state to 1e-10."""
    styles = [l.replace("slm/surface", "slm/surface drops conserve") if l.startswith("pair_style")
              else l for l in STYLES]
    ref = run_case(tmp_path, "np1_on", drop_geometry("on") + styles + ["run 200"], 1)
    assert free_drop_momentum(ref) <= 1e-12
    free = run_case(tmp_path, "none", drop_geometry("on") + STYLES + ["run 200"], 1)
    assert free_drop_momentum(free) > 1e-3
    # the supported cube is not touched
    low = (ref["x"] < 7.2e-4) | (ref["z"] < 2.5e-4)
    for k in ("x", "y", "z", "vx", "vy", "vz"):
        assert np.array_equal(ref[k][low], free[k][low]), k
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = run_case(tmp_path, f"np{np_}_{newton}", drop_geometry(newton) + styles + ["run 200"],
                       np_)
        assert_same(ref, got, 1e-10)


def assert_restart_exact(tmp_path, styles, geo=geometry):
    """The liquid cube with these styles on 2 ranks: write_restart after 100 steps and
    100 more from the file give the state of 200 uninterrupted steps (1e-12 relative)."""
    straight = run_case(tmp_path, "straight", geo() + styles + ["run 200"], 2, by_site=False)
    d = tmp_path / "two"
    d.mkdir()
    write_deck(d / "in.a", geo() + styles + ["run 100", "write_restart half.rst"])
    run_deck(d / "in.a", np=2, cwd=d, log="log.a")
    write_deck(d / "in.b", ["read_restart half.rst", "neighbor 1e-5 bin"] + styles +
               ["run 100", "write_dump all custom final.dump id x y z vx vy vz f_hub[2] "
                "modify sort id format float %.17g"])
    run_deck(d / "in.b", np=2, cwd=d, log="log.b")
    from test_flow_invariance import final_state
    assert_same(straight, final_state(d, by_site=False), 1e-12)


@pytest.mark.mpi
def test_surface_restart_continues_exactly(tmp_path):
    assert_restart_exact(tmp_path, STYLES)


@pytest.mark.mpi
def test_free_drop_restart_continues_exactly(tmp_path):
    """drops conserve keeps no state between steps: the cube and the free drop continue
    from a restart file exactly."""
    styles = [l.replace("slm/surface", "slm/surface drops conserve") if l.startswith("pair_style")
              else l for l in STYLES]
    assert_restart_exact(tmp_path, styles, drop_geometry)


def test_surface_columns_from_python(lmp):
    """The surface columns reach Python through lammps_slm.state(): on a 10 x 10 square of
    liquid (h = 1.5 dx) exactly the outer ring and the four particles diagonally inside
    its corners (C = 0.947 < 0.95) are flagged, the interior colour is the
    lattice sum of W (1.0034, tests/test_physics.py), and the normal at the middle of
    each edge points straight into the square."""
    import lammps_slm
    for cmd in ["units si", "dimension 2", "atom_style sph", "boundary f f p",
                "atom_modify map array", "lattice sq 1e-4 origin 0.5 0.5 0",
                "region box block -5 15 -5 15 -0.5 0.5", "create_box 1 box",
                "region sq block 0 10 0 10 -0.5 0.5", "create_atoms 1 region sq",
                f"mass 1 {1000 * 1e-8}", "neighbor 1e-5 bin",
                "fix hub all slm h 1.5e-4 temperature 300 material 1 density 1000 law constant "
                "cp 4000 k 0.6 state liquid viscosity 0.1 sound_speed 2 beta 0 T_ref 300 "
                "surface_tension 0.07",
                "pair_style hybrid/overlay slm/flow slm/surface", "pair_coeff * * slm/flow",
                "pair_coeff * * slm/surface", "run 0"]:
        lmp.command(cmd)
    st = lammps_slm.state(lmp)
    i, j = np.round(st["x"][:, 0] / 1e-4 - 0.5).astype(int), np.round(st["x"][:, 1] / 1e-4 - 0.5).astype(int)
    ring = (i == 0) | (i == 9) | (j == 0) | (j == 9)
    inner_corners = np.isin(i, (1, 8)) & np.isin(j, (1, 8))
    assert len(i) == 100
    assert np.array_equal(st["surf"] > 0.5, ring | inner_corners)
    deep = (i >= 3) & (i <= 6) & (j >= 3) & (j <= 6)
    assert np.allclose(st["C"][deep], 1.003440, atol=1e-5)
    for sel, expect in (((i == 0) & (j == 4), (1, 0)), ((i == 9) & (j == 4), (-1, 0)),
                        ((j == 0) & (i == 4), (0, 1)), ((j == 9) & (i == 4), (0, -1))):
        n = st["n"][sel][0]
        assert abs(n[0] - expect[0]) < 0.05 and abs(n[1] - expect[1]) < 0.05
    assert np.all(st["delta"][ring] > 0)


def test_min_radius_bounds_the_curvature():
    """pair slm/surface bounds the curvature at (d-1)/(min_radius dx): a sphere of
    radius 4 dx cut from the lattice has surface curvatures near 2/R at the default
    bound (radius dx/2, far below R), the same as with a bound of 1e-3 dx; with a
    bound radius of 8 dx every flagged particle's curvature is at most 2/(8 dx) and
    those above it are clamped to it exactly."""
    import lammps_slm
    dx = 1e-4

    def kappas(extra):
        lmp = lammps_slm.lammps(cmdargs=["-screen", "none", "-log", "none"])
        try:
            for cmd in ["units si", "atom_style sph", "boundary f f f", "atom_modify map array",
                        f"lattice sc {dx} origin 0.5 0.5 0.5", "region box block -8 8 -8 8 -8 8",
                        "create_box 1 box", "region drop sphere 0 0 0 4", "create_atoms 1 region drop",
                        f"mass 1 {1000 * dx ** 3}", f"neighbor {0.1 * dx} bin",
                        "fix hub all slm h 1.5e-4 temperature 300 material 1 density 1000 law constant "
                        "cp 4000 k 0.6 state liquid viscosity 0.1 sound_speed 2 beta 0 T_ref 300 "
                        "surface_tension 0.07",
                        f"pair_style hybrid/overlay slm/flow slm/surface {extra}",
                        "pair_coeff * * slm/flow", "pair_coeff * * slm/surface", "run 0"]:
                lmp.command(cmd)
            st = lammps_slm.state(lmp)
            return st["kappa"][st["surf"] > 0.5]
        finally:
            lmp.close()

    k_default, k_tiny, k_big = kappas(""), kappas("min_radius 1e-3"), kappas("min_radius 8")
    assert len(k_default) > 100
    assert np.array_equal(k_default, k_tiny)
    assert 0.8 < np.mean(k_default) * 4 * dx / 2 < 1.2    # 2/R with R = 4 dx
    bound = 2 / (8 * dx)
    assert np.all(np.abs(k_big) <= bound * (1 + 1e-12))
    clamped = k_default > bound
    assert clamped.sum() > 0.9 * len(k_default)
    assert np.allclose(k_big[clamped], bound, rtol=1e-12, atol=0)


def test_surface_decks_keep_paper_h_and_take_variables():
    """The four surface-tension decks take h/dx, the colour threshold and the
    curvature normal as deck variables (`hfac`, `threshold`, `normal`) with the
    paper's 1.5, and the pair style's defaults 0.95 and corrected, with which every
    issue-4 criterion is met (doc/verification.md, oscillating drop). Their slm verify
    cases pass extra deck variables on (--var)."""
    import re
    from lammps_slm.cases import CASES
    for name in ("static_drop", "square_droplet", "marangoni_layer", "oscillating_drop"):
        mod = CASES[name]
        text = mod.DECK.read_text()
        assert re.search(r"^variable\s+hfac\s+index\s+1\.5\s", text, re.M), name
        assert re.search(r"^variable\s+threshold\s+index\s+0\.95\s", text, re.M), name
        assert "h $(v_hfac*v_dx)" in text, name
        assert "slm/surface threshold ${threshold}" in text, name
        assert re.search(r"^variable\s+normal\s+index\s+corrected\s", text, re.M), name
        assert "normal ${normal}" in text, name
        assert getattr(mod, "DECK_VARIABLES", False), name
