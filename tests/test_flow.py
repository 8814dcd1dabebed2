"""Melt flow (issue 3): verification cases at CI resolution and flow invariants."""

import json
import subprocess
import sys

import numpy as np
import pytest

import lammps_slm
from conftest import block, run_lines

# a liquid and a solid with the same fluid properties (constant laws: phase fixed)
FLUID = ("density 1000 law constant cp 4000 k 0.6 state {state} "
         "viscosity 0.1 sound_speed 2 beta 0 T_ref 300")


def verify(case, tmp_path, np_=2, variables=()):
    """slm verify CASE (at the CI resolution) with deck variables NAME=VALUE."""
    js = tmp_path / f"{case}.json"
    # exit status 1 means "a criterion failed": the tests assert the metrics themselves
    r = subprocess.run([sys.executable, "-m", "lammps_slm.cli", "verify", case, "--np",
                        str(np_), "--quiet", "--out", str(tmp_path / case), "--json", str(js)]
                       + [f"--var={v}" for v in variables])
    assert r.returncode in (0, 1)
    return json.loads(js.read_text())


@pytest.mark.mpi
@pytest.mark.verification
def test_hydrostatic_pressure(tmp_path):
    """3-D column in a solid container, settled from uniform density: P vs depth
    matches rho g depth (relative L2 <= 2 %) and the kinetic energy at 0.2 s is
    <= 1e-6 of its peak (issue 3; measured 1.25 % and 6.0e-7, the KE still falling
    at about 5/s, so the margin grows with time rather than shrinking)."""
    m = verify("hydrostatic", tmp_path)["metrics"]
    assert m["pressure_l2_rel_error"] <= 0.02
    assert m["ke_final_over_peak"] <= 1e-6


@pytest.mark.verification
def test_pressurised_box_comes_to_rest(tmp_path):
    """A periodic liquid box at P = 16 Pa, particles displaced at random by 0.02 dx,
    comes to rest with h = 1.3 dx, the smoothing length of the hydrostatic deck
    (measured: KE falls at 12/s; with h = 1.5 dx it grows at 12/s, the reason
    the hydrostatic column never came to rest there, doc/verification.md)."""
    from lammps_slm.run import EXAMPLES, read_thermo, run_deck
    _, log = run_deck(EXAMPLES / "hydrostatic" / "in.pressurised_box",
                      {"hfac": 1.3, "tend": 0.2}, np=1, cwd=tmp_path)
    th = read_thermo(log)
    t, ke = th["Time"], th["c_ke"]
    ke1 = ke[np.searchsorted(t, 0.1)]
    # e^(-12 * 0.1) = 0.3; e^(+12 * 0.1) = 3.3 at h = 1.5 dx
    assert ke[-1] < 0.5 * ke1


@pytest.mark.mpi
@pytest.mark.verification
def test_poiseuille_profiles(tmp_path):
    """Velocity profile vs the series solution, L2 <= 2 % at t = 0.05, 0.2 s
    (spin-up) and 2 s (steady), ny = 20; the error falls with resolution."""
    r = verify("poiseuille", tmp_path, np_=1)
    m = r["metrics"]
    for t in ("0.05", "0.2", "2"):
        assert m[f"l2_rel_error_t{t}"] <= 0.02
        assert m[f"l2_rel_error_ny40_t{t}"] < m[f"l2_rel_error_ny10_t{t}"]
        assert m[f"convergence_order_t{t}"] > 0.5


@pytest.mark.mpi
@pytest.mark.verification
def test_thermal_expansion(tmp_path):
    """Free liquid block heated by 100 K with beta = 1e-5 1/K: the interior's volume
    grows by beta dT within 5 % (issue 3)."""
    m = verify("thermal_expansion", tmp_path)["metrics"]
    assert m["rel_error_vs_beta_dT"] <= 0.05


def _liquid_block(lmp, n=6, extra=""):
    run_lines(lmp, block(n, boundary="s s s", rho=1000))
    run_lines(lmp, [f"fix hub all slm h 1.5e-4 temperature 300 material 1 "
                    f"{FLUID.format(state='liquid')} {extra}",
                    "pair_style slm/flow", "pair_coeff * *"])


def test_momentum_of_isolated_drop_conserved(lmp):
    """No walls, no gravity, random velocities: pairwise antisymmetric forces keep
    the total momentum to round-off (relative to sum m|v|), mass is exact."""
    _liquid_block(lmp)
    run_lines(lmp, ["velocity all create 1.0 4928 dist gaussian",
                    "variable px equal mass(all)*vcm(all,x)",
                    "variable py equal mass(all)*vcm(all,y)",
                    "variable pz equal mass(all)*vcm(all,z)",
                    "timestep 2e-5", "run 0"])
    v = lmp.numpy.extract_atom("v")[:lmp.extract_global("nlocal")].copy()
    m = 1000 * 1e-12
    scale = m * np.abs(v).sum()
    p0 = np.array([lmp.extract_variable(k) for k in ("px", "py", "pz")])
    natoms = lmp.get_natoms()
    lmp.command("run 500")
    p1 = np.array([lmp.extract_variable(k) for k in ("px", "py", "pz")])
    assert scale > 0
    assert np.max(np.abs(p1 - p0)) <= 1e-13 * scale
    assert lmp.get_natoms() == natoms
    v1 = lmp.numpy.extract_atom("v")[:lmp.extract_global("nlocal")]
    assert np.abs(v1).sum() < np.abs(v).sum()    # viscosity dissipates


def test_walls_hold_liquid_pool(lmp):
    """A liquid pool in a steel container kept below its solidus, under gravity
    for 10 000 steps: no liquid particle leaves the container's hollow."""
    dx = 1e-4
    run_lines(lmp, [
        "units si", "atom_style sph", "boundary f f f", "atom_modify map array",
        f"lattice sc {dx} origin 0.5 0.5 0.5",
        "region box block -3 9 -3 9 -3 12", "create_box 2 box",
        "region liquid block 0 6 0 6 0 6",
        "region outer block -3 9 -3 9 -3 10",
        "region hole block 0 6 0 6 0 INF side out",
        "region walls intersect 2 outer hole",
        "create_atoms 2 region liquid", "create_atoms 1 region walls",
        f"mass * {1000 * dx ** 3}", f"neighbor {0.1 * dx} bin",
        "group liquid type 2",
        "fix hub all slm h 1.5e-4 temperature 300 "
        "material 1 density 1000 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
        "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1 "
        "viscosity 0.1 sound_speed 2 beta 0 T_ref 300 "
        f"material 2 {FLUID.format(state='liquid')}",
        "pair_style hybrid/overlay slm/flow slm/conduction",
        "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction",
        "fix g all gravity 9.81 vector 0 0 -1",
        "timestep 2.5e-5",
        "variable out atom (type==2)*((x<0)||(x>6e-4)||(y<0)||(y>6e-4)||(z<0))",
        "compute out all reduce sum v_out",
        "thermo_style custom step c_out", "thermo 1000",
        "run 0"])
    natoms = lmp.get_natoms()
    lmp.command("run 10000")
    st = lammps_slm.state(lmp)
    x = st["x"]
    liq = lmp.numpy.extract_atom("type")[:lmp.extract_global("nlocal")].copy()[np.argsort(
        lmp.numpy.extract_atom("id")[:lmp.extract_global("nlocal")])] == 2
    assert lmp.extract_compute("out", 0, 0) == 0
    inside = ((x[liq, 0] > 0) & (x[liq, 0] < 6e-4) & (x[liq, 1] > 0) & (x[liq, 1] < 6e-4)
              & (x[liq, 2] > 0))
    assert inside.all()
    assert lmp.get_natoms() == natoms
    assert np.all(st["phase"][~liq] == 0)    # the container stayed solid


def _wall_force_on_liquid(lmp, wall_pressure, rho):
    """A liquid slab on a solid floor (periodic in x and y, top free, no gravity), the
    liquid at density rho (rho0 = 1000): the force on the liquid layer next to the
    floor and on the layer three spacings above it (out of the floor's reach),
    per particle, along z."""
    dx = 1e-4
    run_lines(lmp, [
        "units si", "atom_style sph", "boundary p p f", "atom_modify map array",
        f"lattice sc {dx} origin 0.5 0.5 0.5",
        "region box block 0 6 0 6 -4 12", "create_box 2 box",
        "region floor block 0 6 0 6 -4 0", "region layer block 0 6 0 6 0 8",
        "create_atoms 1 region floor", "create_atoms 2 region layer",
        f"mass * {1000 * dx ** 3}", f"neighbor {0.1 * dx} bin",
        f"set type 2 sph/rho {rho}",
        "fix hub all slm h 1.5e-4 temperature 300 "
        f"material 1 {FLUID.format(state='solid')} material 2 {FLUID.format(state='liquid')}",
        f"pair_style slm/flow wall_pressure {wall_pressure}", "pair_coeff * *",
        "timestep 1e-6", "run 0"])
    n = lmp.extract_global("nlocal")
    z = lmp.numpy.extract_atom("x")[:n, 2]
    fz = lmp.numpy.extract_atom("f")[:n, 2]
    return fz[np.abs(z - 0.5 * dx) < 1e-9].copy(), fz[np.abs(z - 3.5 * dx) < 1e-9].copy()


def test_wall_pressure_nonnegative_never_pulls():
    """pair slm/flow wall_pressure: under tension (rho = 0.99 rho0, P = -40 Pa) the
    Adami wall of the default (signed) takes the liquid's pressure, so the uniform
    tension leaves the layer next to the floor as force-free as a layer in the bulk;
    a nonnegative wall (P_w = 0) cannot pull, so the tension draws that layer off the
    floor (+z), by the missing pull -P0 V sum_wall V_j grad W. Under compression both
    are the same to the bit."""
    forces = {}
    for mode in ("signed", "nonnegative"):
        for rho in (990, 1010):
            inst = lammps_slm.lammps()
            try:
                forces[mode, rho] = _wall_force_on_liquid(inst, mode, rho)
            finally:
                inst.close()
    bottom, bulk = forces["nonnegative", 990]
    sbottom, sbulk = forces["signed", 990]
    # P0 V^2 / dx: the scale of a pressure force on one particle
    scale = 40.0 * (1e-4 ** 3) ** 2 / 1e-4 * 1e12
    assert bottom.size == 36 and np.all(bottom > 0.05 * scale)
    assert np.max(np.abs(sbottom)) <= 1e-6 * np.min(bottom)
    assert np.max(np.abs(bulk)) <= 1e-6 * np.min(bottom)
    for k in (0, 1):
        assert np.array_equal(forces["signed", 1010][k], forces["nonnegative", 1010][k])


def _liquid_solid_push(lmp, wall_gradient, sep, layer=False):
    """A compressed liquid (rho = 1.01 rho0, P = +40 Pa) at SEP spacings above a solid
    (no gravity): one liquid particle over one solid particle, or (LAYER) a liquid
    layer over the top of a solid floor, periodic in x and y. The z-force per liquid
    particle."""
    dx = 1e-4
    cmds = ["units si", "atom_style sph", f"boundary {'p p f' if layer else 'f f f'}",
            "atom_modify map array", f"lattice sc {dx} origin 0.5 0.5 0.5"]
    if layer:
        cmds += ["region box block 0 6 0 6 -4 4", "create_box 2 box",
                 "region floor block 0 6 0 6 -4 0", "create_atoms 1 region floor",
                 "region layer block 0 6 0 6 0 1", "create_atoms 2 region layer"]
    else:
        cmds += ["region box block -3 3 -3 3 -3 3", "create_box 2 box",
                 "create_atoms 1 single 0 0 -1", "create_atoms 2 single 0 0 0"]
    run_lines(lmp, cmds + [
        "group liquid type 2",
        f"displace_atoms liquid move 0 0 {(sep - 1.0) * dx} units box",
        f"mass * {1000 * dx ** 3}", f"neighbor {0.1 * dx} bin",
        "set type 2 sph/rho 1010",
        "fix hub all slm h 1.5e-4 temperature 300 "
        f"material 1 {FLUID.format(state='solid')} material 2 {FLUID.format(state='liquid')}",
        f"pair_style slm/flow wall_gradient {wall_gradient}", "pair_coeff * *",
        "timestep 1e-6", "run 0"])
    n = lmp.extract_global("nlocal")
    liq = lmp.numpy.extract_atom("type")[:n] == 2
    return lmp.numpy.extract_atom("f")[:n, 2][liq].copy()


def test_wall_gradient_peak_keeps_the_push_of_close_walls():
    """pair slm/flow wall_gradient: a compressed liquid brought closer than one spacing
    to a solid. With the spline, whose gradient falls to 0 at r = 0, the push of a
    solid particle on a liquid one fades below 2h/3 (= dx at h = 1.5 dx): at 0.2 dx it
    is 0.36 of its push at dx, the lack of resistance behind liquid pairing up with a
    wall. With peak it stays at its value at 2h/3. A liquid layer over a floor: peak
    pushes at least as hard as the spline at every gap, and at a full spacing, where
    no pair is inside 2h/3, both are the same (to round-off: r and 2h/3 may differ by
    an ulp where the gradient is flat)."""
    seps = [1.0, 0.8, 0.6, 0.4, 0.2]
    fz = {}
    for layer in (False, True):
        for mode in ("spline", "peak"):
            for sep in seps:
                inst = lammps_slm.lammps()
                try:
                    f = _liquid_solid_push(inst, mode, sep, layer)
                finally:
                    inst.close()
                assert f.size == (36 if layer else 1)
                assert np.ptp(f) <= 1e-9 * abs(f.mean())    # a uniform layer
                fz[layer, mode, sep] = f.mean()
    pair = {m: np.array([fz[False, m, s] for s in seps]) for m in ("spline", "peak")}
    # one pair: -V^2 (P_f + P_w) W'(r), P_w = P_f; the spline's W'(q) = 3 q (3q/4 - 1)
    q = np.array(seps) / 1.5    # r / h with h = 1.5 dx
    shape = q * (3.0 - 2.25 * q) / (2.0 / 3.0 * (3.0 - 1.5))
    assert pair["spline"][0] > 0
    assert np.allclose(pair["spline"] / pair["spline"][0], shape, rtol=1e-9, atol=0)
    assert np.allclose(pair["peak"], pair["spline"][0], rtol=1e-9, atol=0)
    layer = {m: np.array([fz[True, m, s] for s in seps]) for m in ("spline", "peak")}
    assert layer["spline"][0] > 0
    assert abs(layer["peak"][0] - layer["spline"][0]) <= 1e-12 * layer["spline"][0]
    assert np.all(layer["peak"] >= layer["spline"] * (1 - 1e-12))
    assert np.all(layer["peak"][1:] > layer["spline"][1:] * (1 + 1e-3))


@pytest.mark.parametrize("limit", ["acoustic", "viscous", "capillary", "thermal", "velocity",
                                   "acceleration"])
def test_dt_picks_the_smallest_limit(lmp, limit):
    """Each limit of SPEC 2.7 made the smallest in turn: fix slm/dt reports it as
    active and sets dt = coefficient * limit computed here from the inputs."""
    h, rho, cp, k, mu, c, sigma, vel, g = 1.5e-4, 1000.0, 4000.0, 0.6, 1e-3, 2.0, 0.0, 0.0, 0.0
    if limit == "acoustic":
        c = 50.0
    elif limit == "viscous":
        mu = 50.0
    elif limit == "capillary":
        sigma = 5e3
    elif limit == "thermal":
        k = 5e4
    elif limit == "velocity":
        vel = 300.0
    elif limit == "acceleration":
        g = 1e7
    mat = (f"density {rho} law constant cp {cp} k {k} state liquid viscosity {mu} "
           f"sound_speed {c} beta 0 T_ref 300" + (f" surface_tension {sigma}" if sigma else ""))
    run_lines(lmp, block(4, boundary="s s s", rho=1000))
    run_lines(lmp, [f"fix hub all slm h {h} temperature 300 material 1 {mat}",
                    "pair_style slm/flow", "pair_coeff * *",
                    f"velocity all set {vel} 0 0 units box",
                    f"fix g all gravity {g} vector 0 0 -1",
                    "fix dt all slm/dt 1", "run 0"])
    expect = {"acoustic": 0.25 * h / c, "viscous": 0.125 * h * h * rho / mu,
              "thermal": 0.125 * rho * cp * h * h / k}
    if sigma:
        expect["capillary"] = 0.25 * np.sqrt(rho * h ** 3 / (2 * np.pi * sigma))
    if vel:
        expect["velocity"] = 0.25 * h / vel
    if g:
        expect["acceleration"] = 0.25 * np.sqrt(h / g)
    names = ["acoustic", "viscous", "capillary", "thermal", "velocity", "acceleration"]
    active = int(lmp.extract_fix("dt", 0, 1, 1))
    assert names[active - 1] == limit
    dt = lmp.extract_fix("dt", 0, 0)
    assert dt == lmp.extract_global("dt")
    if limit == "acceleration":
        # the pair forces add to gravity; gravity dominates by construction
        assert abs(dt - expect[limit]) <= 1e-3 * expect[limit]
    else:
        assert abs(dt - expect[limit]) <= 1e-12 * expect[limit]
    assert min(expect.values()) == expect[limit]


def test_dt_reports_mach_and_compression(lmp):
    """f_dt[9] and f_dt[10]: the liquid's largest |v|/c_s and |rho/rho0(T) - 1|, with
    rho0(T) = rho0 [1 - beta (T - T_ref)]; solid particles (which do not move) do not
    count, however fast or compressed."""
    rho0, beta, T, Tref, c = 1000.0, 1e-4, 500.0, 300.0, 20.0
    ref = rho0 * (1 - beta * (T - Tref))    # 980
    mat = (f"law constant cp 4000 k 0.6 viscosity 0.01 sound_speed {c} beta {beta} "
           f"T_ref {Tref}")
    run_lines(lmp, block(4, boundary="s s s", rho=rho0))
    run_lines(lmp, ["region low block INF INF INF INF INF 1.5 units lattice",
                    "region one block -0.5 0.5 -0.5 0.5 2.5 3.5 units lattice",
                    "set region low type 2", "group solid type 2", "group liquid type 1",
                    f"fix hub all slm h 1.5e-4 temperature {T} "
                    f"material 1 density {rho0} {mat} state liquid "
                    f"material 2 density {rho0} {mat} state solid",
                    "pair_style slm/flow", "pair_coeff * *",
                    "set group liquid sph/rho 990", "set region one sph/rho 950",
                    "set group solid sph/rho 1500",
                    "velocity liquid set 0.6 0.8 0 units box",
                    "velocity solid set 1.2 1.6 0 units box",
                    "fix dt all slm/dt 1", "run 0"])
    assert int(lmp.extract_fix("dt", 0, 1, 1)) == 1    # acoustic
    assert abs(lmp.extract_fix("dt", 0, 1, 8) - 1.0 / c) <= 1e-14
    assert abs(lmp.extract_fix("dt", 0, 1, 9) - (1 - 950 / ref)) <= 1e-14


def test_dt_adapts_and_time_accumulates(lmp):
    """With a growing velocity the step shrinks; 'time' integrates the varying dt."""
    _liquid_block(lmp, 4)
    run_lines(lmp, ["fix g all gravity 5e4 vector 0 0 -1",
                    "fix dt all slm/dt 1", "variable t equal time",
                    "fix sum all ave/time 1 1 1 v_t", "run 0"])
    dt0 = lmp.extract_global("dt")
    total = 0.0
    for _ in range(50):
        total += lmp.extract_global("dt")
        lmp.command("run 1")
    assert lmp.extract_global("dt") < dt0
    assert abs(lmp.extract_variable("t") - total) <= 1e-12 * total


def _temperatures(lmp):
    """The hub's temperatures of the (single-rank) particles, in id order."""
    from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY
    n = lmp.extract_global("nlocal")
    arr = lmp.numpy.extract_fix("hub", LMP_STYLE_ATOM, LMP_TYPE_ARRAY, nrow=n, ncol=13)
    return arr[np.argsort(lmp.numpy.extract_atom("id")[:n]), 1].copy()


def _heated_block(lmp, T0, law, dtkw):
    """A steel block under a laser (conduction, no flow): the fix slm/dt deck of the
    heating-limit tests; returns the reader of its temperatures."""
    dx = 2e-5
    run_lines(lmp, block(8, dx=dx, boundary="p p f"))
    run_lines(lmp, [f"fix hub all slm h {1.5 * dx} temperature {T0} material 1 {law}",
                    "pair_style slm/conduction", "pair_coeff * *",
                    "fix laser all slm/laser power 50 radius 4e-5 reflectance 0.7 "
                    f"absorption 1e5 position {4 * dx} {4 * dx}",
                    f"fix dt all slm/dt 1 {dtkw}", "run 0"])
    return lambda: _temperatures(lmp)


@pytest.mark.parametrize("law", ["constant", "mushy"])
def test_dt_heating_limit_bounds_the_temperature_change(lmp, law):
    """fix slm/dt heating dT: the step is the one in which the fastest-changing
    particle changes its temperature by exactly dT (to round-off), and no particle
    changes by more, also across the solidus and the liquidus (the limit takes the
    enthalpy at T + dT, latent heat included); f_dt[2] = 7 and f_dt[11] = dt."""
    dT = 20.0
    mats = {"constant": ("density 7200 law constant cp 700 k 20 state solid", 300.0),
            "mushy": ("density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
                      "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1", 1650.0)}
    mat, T0 = mats[law]
    temperatures = _heated_block(lmp, T0, mat, f"heating {dT}")
    crossed = 0
    for _ in range(30):
        assert int(lmp.extract_fix("dt", 0, 1, 1)) == 7
        assert lmp.extract_fix("dt", 0, 1, 10) == lmp.extract_global("dt")
        t0 = temperatures()
        lmp.command("run 1")
        t1 = temperatures()
        change = np.abs(t1 - t0)
        assert abs(change.max() - dT) <= 1e-9 * dT
        if law == "mushy":
            crossed += np.count_nonzero((t0 < 1679) & (t1 > 1679)) + \
                np.count_nonzero((t0 < 1727) & (t1 > 1727))
    assert law == "constant" or crossed > 0
    assert t1.max() > T0 + 10 * dT


def test_dt_heating_limit_skips_held_particles(lmp):
    """Particles that fix slm/temperature holds do not set the heating limit: with the
    beam's peak on a held column, the free particles beside it (at exp(-1/2) = 0.61 of
    the peak flux) are the ones that change by exactly dT (the check that fails if the
    held column sets the limit: the free ones then change by 12.1 K of 20); the held
    ones do not change (fix slm/temperature resets them)."""
    dT, dx = 20.0, 2e-5
    temperatures = _heated_block(lmp, 300.0, "density 7200 law constant cp 700 k 20 "
                                 "state solid", f"heating {dT}")
    run_lines(lmp, [f"region col block {3.5 * dx} {4.5 * dx} {3.5 * dx} {4.5 * dx} INF INF "
                    "units box", "group col region col", "fix hold col slm/temperature 300",
                    "run 0"])
    n = lmp.extract_global("nlocal")
    x = lmp.numpy.extract_atom("x")[:n][np.argsort(lmp.numpy.extract_atom("id")[:n])]
    mask = (np.abs(x[:, 0] - 4 * dx) < 0.5 * dx) & (np.abs(x[:, 1] - 4 * dx) < 0.5 * dx)
    assert 0 < mask.sum() < len(mask)
    for _ in range(5):
        assert int(lmp.extract_fix("dt", 0, 1, 1)) == 7
        t0 = temperatures()
        lmp.command("run 1")
        change = np.abs(temperatures() - t0)
        assert np.all(change[mask] == 0.0)
        assert abs(change[~mask].max() - dT) <= 1e-9 * dT


def test_dt_heating_limit_bounds_cooling(lmp):
    """The cooling side of the heating limit: 2000 K liquid steel against a wall held at
    300 K (fix slm/temperature, which the limit skips; no source): the step is the one
    in which the fastest-cooling particle loses exactly dT (to round-off) wherever the
    heating limit is the smallest (while particles cross the melting range, with its
    latent heat, the thermal limit is), no particle changes by more, and particles
    cool through the liquidus and the solidus."""
    dT, dx = 20.0, 2e-5
    run_lines(lmp, block(8, dx=dx, boundary="p p p"))
    run_lines(lmp, [f"fix hub all slm h {1.5 * dx} temperature 2000 material 1 "
                    "density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
                    "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1",
                    "pair_style slm/conduction", "pair_coeff * *",
                    f"region wall block INF {1.5 * dx} INF INF INF INF units box",
                    "group wall region wall", "fix wall wall slm/temperature 300",
                    f"fix dt all slm/dt 1 heating {dT}", "run 0"])
    crossed = {1727: 0, 1679: 0}
    bound = 0
    for _ in range(60):
        active = int(lmp.extract_fix("dt", 0, 1, 1))
        assert active in (4, 7)
        t0 = _temperatures(lmp)
        lmp.command("run 1")
        t1 = _temperatures(lmp)
        change = t1 - t0
        free = t0 > 300.0    # the wall stays at 300 K
        assert np.all(change[~free] == 0.0) and np.all(change[free] <= 1e-9)
        assert change.min() >= -dT * (1 + 1e-9)
        if active == 7:
            bound += 1
            assert abs(change.min() + dT) <= 1e-9 * dT
        for T in crossed:
            crossed[T] += np.count_nonzero((t0 > T) & (t1 < T))
    assert crossed[1727] > 0 and crossed[1679] > 0 and bound >= 30


def test_dt_heating_limit_reported_when_not_active(lmp):
    """f_dt[11] is the heating limit also when another limit is smaller: with a large
    dT the thermal limit sets the step (f_dt[2] = 4) and f_dt[11] stays above it."""
    _heated_block(lmp, 300.0, "density 7200 law constant cp 700 k 20 state solid",
                  "heating 1e5")
    assert int(lmp.extract_fix("dt", 0, 1, 1)) == 4
    assert lmp.extract_fix("dt", 0, 1, 10) > lmp.extract_fix("dt", 0, 1, 5) > 0.0
    assert lmp.extract_fix("dt", 0, 1, 5) == lmp.extract_global("dt")


def test_dt_heating_limit_is_off_by_default(lmp):
    """Without the keyword the heating limit is inactive (f_dt[11] = 0) and the thermal
    limit sets the step, under which the beam heats by far more than dT per step."""
    temperatures = _heated_block(lmp, 300.0, "density 7200 law constant cp 700 k 20 "
                                 "state solid", "")
    assert int(lmp.extract_fix("dt", 0, 1, 1)) == 4
    assert lmp.extract_fix("dt", 0, 1, 10) == 0.0
    t0 = temperatures()
    lmp.command("run 1")
    assert np.abs(temperatures() - t0).max() > 100.0


@pytest.mark.mpi
def test_density_diffusion_keeps_hydrostatics(tmp_path):
    """pair slm/flow delta 0.1 diffuses only the non-hydrostatic density excess:
    the settled column still has P = rho g depth (L2 <= 2 %), with less noise
    than without it (measured 0.36 % vs 1.21 % at t = 0.3 s)."""
    from lammps_slm.cases import hydrostatic
    m = hydrostatic.run("ci", np_ranks=2, outdir=tmp_path, plot=False, delta=0.1,
                        tend=0.05)["metrics"]
    assert m["pressure_l2_rel_error"] <= 0.02
