"""Laser, losses, energy balance (issue 5): verification cases at CI resolution,
1 vs 2 ranks, newton on/off, restart."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

import lammps_slm
from conftest import REPO, write_deck
from lammps_slm.analytic import gaussian_beer_lambert_rise, gaussian_surface_centre_rise
from lammps_slm.run import read_dump, run_deck
from test_flow import verify
from test_flow_invariance import assert_same, run_case


def test_analytic_limits():
    """The Beer-Lambert solution tends to the Gaussian surface-flux solution at the
    spot centre for alpha -> inf (closed form, Carslaw & Jaeger), to 1e-4."""
    t = np.array([1e-4, 1e-3, 3e-3])
    a = gaussian_beer_lambert_rise(t, 0.0, 0.0, 54.0, 0.428e-3, 1e9, 19.3, 7200, 711.6)
    b = gaussian_surface_centre_rise(t, 54.0, 0.428e-3, 19.3, 7200, 711.6)
    assert np.max(np.abs(a / b - 1)) < 1e-4


@pytest.mark.mpi
def test_laser_deposit(tmp_path):
    """Energy-exact deposit = (1 - K) P (times the footprint fraction, erf(3 sqrt 2)^2)
    within 0.1 % on flat, tilted and rough surfaces, half of it with the beam on an
    edge; the lateral share within r_L is 1 - e^-2 within 1 %; the point sampling
    gives alpha dx/(1 - exp(-alpha dx)) = 1.582 on a flat lattice (alpha dx = 1)."""
    r = verify("laser_deposit", tmp_path, np_=1)
    for name, c in r["criteria"].items():
        assert c["passed"], name
    m = r["metrics"]
    assert m["power_ratio_flat_point_surface"] == pytest.approx(1 / (1 - np.exp(-1.0)), rel=1e-3)


@pytest.mark.mpi
def test_line_scan(tmp_path):
    """A beam crossing a plate at constant speed: energy per unit length (1 - K) P/v
    within 0.5 %; velocity, variable and scan-path beams give identical dumps."""
    r = verify("line_scan", tmp_path, np_=1)
    assert r["criteria"]["max_rel_error_per_length"]["value"] <= 5e-3
    assert r["criteria"]["path_variable_identical"]["passed"]


@pytest.mark.mpi
def test_gaussian_conduction(tmp_path):
    """Stationary Gaussian source on a solid block (conduction only) against the
    analytic semi-infinite solution: below the top layer within 2 % (the top layer's
    own error is reported in the closing figures, see doc/verification.md); the
    energy balance closes to 1e-9."""
    r = verify("gaussian_conduction", tmp_path, np_=1)
    m = r["metrics"]
    assert m["max_rel_error_layers_2_to_8_end"] <= 0.02
    assert m["energy_balance_rel"] <= 1e-9


@pytest.mark.mpi
def test_gaussian_conduction_narrow_kernel(tmp_path):
    """The same case with the exchange on a kernel of h = 1.1 dx (pair slm/conduction
    keyword h, --var hcond=1.1; fix slm's h, the colour and the images' geometry stay at
    1.5 dx), whose layer sums have nearly the three-point stencil's dispersion and the
    exact second moment (to 0.3 %): the top layer on the axis is within 2 % of the
    analytic rise at every time from 0.1 ms (measured 1.1 %), the layers below within
    1 % at 3 ms (0.3 %). So the deposit, the images and the sums are right, and the
    deck's +4.6 % with the paper's kernel is its dispersion (doc/verification.md)."""
    m = verify("gaussian_conduction", tmp_path, np_=1, variables=["hcond=1.1"])["metrics"]
    assert m["max_rel_error_top_layer"] <= 0.02
    assert m["max_rel_error_layers_2_to_8_end"] <= 0.01
    assert m["energy_balance_rel"] <= 1e-9


def test_lattice_model():
    """bench/gaussian_lattice_model.py, the 1-D model of the conduction lattice sums
    behind the top-layer figure of doc/verification.md: the layer sums have the exact
    second moment (to 0.2 %); with the same images and deposit, the three-point
    stencil's top layer is within 1 % of the continuum from 0.6 dx^2/kappa on, and the
    SPH stencil's (h = 1.5 dx) is 3-4.5 % hot at 1.8 dx^2/kappa (0.3 ms at dx = 25 um),
    and with h = 1.1 dx within 1 %."""
    sys.path.insert(0, str(REPO / "bench"))
    import gaussian_lattice_model as model
    g = model.layer_sums()
    assert abs(sum(v * D * D for D, v in g.items()) - 1) < 2e-3
    times = (0.6, 1.8, 18.0)
    e3 = model.errors("three-point", times=times)
    assert np.max(np.abs(e3[:, 0])) < 0.01
    e = model.errors("sph", times=times)
    assert 0.03 < e[1, 0] < 0.045
    assert e[2, 0] < e[1, 0]  # the error decays
    # h = 1.1 dx: nearly the three-point dispersion, the second moment within 0.3 %
    g11 = model.layer_sums(1.1)
    assert abs(sum(v * D * D for D, v in g11.items()) - 1) < 3e-3
    assert np.max(np.abs(model.errors("sph", times=times, hfac=1.1)[:, 0])) < 0.01


# --- a small laser-melting deck for invariance and restart: a steel slab whose
# top melts under a moving beam, with flow, surface tension and losses
STEEL = ("density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
         "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1 "
         "viscosity 6e-3 sound_speed 10 beta 1.06e-5 T_ref 300 "
         "surface_tension 1.4 dsigma_dT -4.3e-4 T_sigma 1727")


def geometry(newton="on"):
    return [f"newton {newton}", "units si", "atom_style sph", "boundary f f fm",
            "atom_modify map array", "lattice sc 2e-5 origin 0.5 0.5 0.5",
            "region box block 0 16 0 10 0 6", "create_box 1 box",
            "create_atoms 1 box", f"mass 1 {7200 * 8e-15}", "neighbor 2e-6 bin"]


STYLES = [
    f"fix hub all slm h 3e-5 temperature 1650 material 1 {STEEL}",
    "pair_style hybrid/overlay slm/flow delta 0.1 slm/conduction slm/surface",
    "pair_coeff * * slm/flow", "pair_coeff * * slm/conduction", "pair_coeff * * slm/surface",
    "fix laser all slm/laser power 60 radius 6e-5 reflectance 0.7 absorption 1e5 "
    "position 0.8e-4 1e-4 velocity 0.5 0",
    "fix loss all slm/loss ambient 300 convection 20 radiation 0.4",
    "fix g all gravity 9.81 vector 0 0 -1",
    "fix dt all slm/dt 1",
    "compute energy all slm/energy",
    "thermo_style custom step time dt f_laser[1] f_laser[3] f_loss c_energy[6] f_hub[2]",
    "thermo 50",
]


def ranks_and_newton(tmp_path, tag, styles):
    """The deck's state after 200 steps on 1 rank with newton on, after checking that 1
    rank with newton off and 2 ranks with newton on and off agree with it to 1e-10."""
    ref = run_case(tmp_path, f"{tag}np1_on", geometry("on") + styles + ["run 200"], 1)
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = run_case(tmp_path, f"{tag}np{np_}_{newton}",
                       geometry(newton) + styles + ["run 200"], np_)
        assert_same(ref, got, 1e-10)
    return ref


@pytest.mark.mpi
def test_laser_ranks_and_newton(tmp_path):
    """Same positions, velocities and temperatures on 1 and 2 ranks, newton on/off,
    after 200 steps of laser melting with flow, surface tension and losses (1e-10)."""
    ref = ranks_and_newton(tmp_path, "", STYLES)
    assert np.max(np.abs(ref["vx"])) > 1e-4    # the pool moves
    assert ref["f_hub[2]"].max() > 1727        # and is molten


@pytest.mark.mpi
def test_narrow_conduction_kernel_ranks_and_newton(tmp_path):
    """pair slm/conduction h (a kernel of its own for the exchange, narrower than fix
    slm's) in the laser-melting deck: 1 and 2 ranks, newton on/off agree to 1e-10 after
    200 steps; the result differs from the default kernel's (the option acts)."""
    narrow = [s.replace("slm/conduction slm/surface", "slm/conduction h 2.2e-5 slm/surface")
              for s in STYLES]
    assert narrow != STYLES
    ref = ranks_and_newton(tmp_path, "n_", narrow)
    assert ref["f_hub[2]"].max() > 1727
    wide = run_case(tmp_path, "w_np1", geometry("on") + STYLES + ["run 200"], 1)
    assert np.max(np.abs(wide["f_hub[2]"] - ref["f_hub[2]"])) > 1.0


def test_dt_warns_of_forces_added_after_it(tmp_path):
    """fix slm/dt takes the first step's acceleration limit in its setup: a fix defined
    after it that adds forces (fix gravity) adds them later, so the fix says so; in the
    order of the examples (gravity first) it says nothing."""
    late = list(STYLES)
    late.insert(late.index("fix dt all slm/dt 1") + 1,
                late.pop(late.index("fix g all gravity 9.81 vector 0 0 -1")))
    text = {}
    for name, styles in (("first", STYLES), ("late", late)):
        deck = write_deck(tmp_path / f"in.{name}", geometry() + styles + ["run 0"])
        _, log = run_deck(deck, cwd=tmp_path, log=f"log.{name}")
        text[name] = log.read_text()
    assert "acceleration limit misses them: g (gravity)" in text["late"]
    assert "acceleration limit misses" not in text["first"]


def test_laser_warns_once_per_run_of_a_beam_that_heats_nothing(tmp_path):
    """A beam that is on over no atom of its group (off the box, or beside the part
    when the group is part of the material) deposits nothing: the fix says so once in
    each run, and not when the beam is on the material."""
    laser = next(i for i, s in enumerate(STYLES) if s.startswith("fix laser"))
    cases = {
        "on": STYLES[laser],
        "off_box": STYLES[laser].replace("position 0.8e-4 1e-4", "position 1e-3 1e-3"),
        "beside": "fix laser left slm/laser power 60 radius 6e-5 reflectance 0.7 "
                  "absorption 1e5 position 3.1e-4 1e-4",
    }
    text = {}
    for name, line in cases.items():
        styles = STYLES[:laser] + [line] + STYLES[laser + 1:]
        deck = write_deck(tmp_path / f"in.{name}", geometry() + [
            "region left block INF 1e-4 INF INF INF INF units box",
            "group left region left"] + styles + ["run 0", "run 3"])
        _, log = run_deck(deck, cwd=tmp_path, log=f"log.{name}")
        text[name] = log.read_text()
    assert "heats nothing" not in text["on"]
    for name in ("off_box", "beside"):
        assert text[name].count("heats nothing") == 2, text[name][-2000:]
    assert "Fix slm/laser laser: the beam at (0.001, 0.001) m is on (60 W)" in text["off_box"]
    assert "no atom of group left lies within 3 r_L" in text["beside"]


@pytest.mark.mpi
def test_bad_path_file_stops_every_rank(tmp_path):
    """Rank 0 reads a scan-path file and every rank parses its text, so a bad line stops
    a 2-rank run with the message on all ranks (none waits for another)."""
    from lammps_slm.run import LammpsError
    (tmp_path / "bad.path").write_text("line 0 1e-4 2e-4 1e-4 0.5 60\n"
                                       "line 2e-4 1e-4 1e999 1e-4 0.5 60\n")
    deck = write_deck(tmp_path / "in.bad", geometry() + STYLES[:5] + [
        "fix laser all slm/laser path bad.path radius 6e-5 reflectance 0.7 absorption 1e5",
        "run 1"])
    with pytest.raises(LammpsError) as err:
        run_deck(deck, np=2, cwd=tmp_path, timeout=120)
    assert "bad.path' line 2: '1e999' is out of range" in str(err.value)


@pytest.mark.mpi
def test_heating_limit_ranks_newton_and_restart(tmp_path):
    """fix slm/dt heating in the laser-melting deck, where it sets most steps (f_dt[2] =
    7): 1 and 2 ranks, newton on/off agree to 1e-10 after 200 steps, and on 2
    ranks run 200 = run 100 + write_restart/read_restart + run 100 (1e-12; the step is
    recomputed from the restart state at the second run's setup)."""
    heat = [s.replace("fix dt all slm/dt 1", "fix dt all slm/dt 1 heating 2") for s in STYLES]
    assert heat != STYLES
    # the share of the last 100 steps whose step the heating limit set
    heat += ["variable bind equal f_dt[2]==7", "fix bind all ave/time 1 100 100 v_bind"]
    ref = ranks_and_newton(tmp_path, "h_", heat)
    assert ref["f_hub[2]"].max() > 1727
    out = ["write_dump all custom final.dump id x y z vx vy vz f_hub[2] "
           "modify sort id format float %.17g", 'print "ACTIVE $(f_bind) $(time:%.17g)"']
    logs = {}
    for name, decks in (("straight", [geometry() + heat + ["run 200"] + out]),
                        ("two", [geometry() + heat + ["run 100", "write_restart half.rst"],
                                 ["read_restart half.rst", "neighbor 2e-6 bin"] + heat +
                                 ["run 100"] + out])):
        d = tmp_path / name
        d.mkdir()
        for k, lines in enumerate(decks):
            write_deck(d / f"in.{k}", lines)
            run_deck(d / f"in.{k}", np=2, cwd=d, log=f"log.{k}")
        line = [ln for ln in (d / f"log.{len(decks) - 1}").read_text().splitlines()
                if ln.startswith("ACTIVE")][-1]
        logs[name] = (read_dump(d / "final.dump")[-1][1], [float(v) for v in line.split()[1:]])
    (a, (act_a, t_a)), (b, (act_b, t_b)) = logs["straight"], logs["two"]
    assert act_a == act_b > 0.5
    assert abs(t_a - t_b) <= 1e-12 * t_a
    for k in ("x", "y", "z", "vx", "vy", "vz", "f_hub[2]"):
        scale = np.max(np.abs(a[k])) or 1.0
        assert np.max(np.abs(a[k] - b[k])) <= 1e-12 * scale, k


@pytest.mark.mpi
def test_shared_colour_sums(tmp_path):
    """pair slm/surface takes the colour sums of pair slm/conduction when that runs
    first on the same neighbour list, and sums them itself when it runs first: the
    two orders of hybrid/overlay give the same state after 200 steps (1e-10), on 1
    and 2 ranks."""
    swapped = [ln.replace("slm/flow delta 0.1 slm/conduction slm/surface",
                          "slm/flow delta 0.1 slm/surface slm/conduction") for ln in STYLES]
    assert swapped != STYLES
    for np_ in (1, 2):
        a = run_case(tmp_path, f"cs{np_}", geometry() + STYLES + ["run 200"], np_)
        b = run_case(tmp_path, f"sc{np_}", geometry() + swapped + ["run 200"], np_)
        assert np.max(np.abs(a["vx"])) > 1e-4
        assert_same(a, b, 1e-10)


@pytest.mark.mpi
@pytest.mark.parametrize("np_", [1, 2])
def test_laser_restart_continues_exactly(tmp_path, np_):
    """run 200 = run 100, write_restart, read_restart, run 100: same state (1e-12),
    same laser and loss energies and energy balance (the sources' totals, the
    per-atom energies and the hub's energy reference are in the restart file)."""
    out = ["write_dump all custom final.dump id x y z vx vy vz f_hub[2] f_laser[2] f_loss[2] "
           "modify sort id format float %.17g",
           'print "ENERGY $(f_laser[2]:%.17g) $(f_loss[2]:%.17g) $(c_energy[1]:%.17g) '
           '$(c_energy[6]:%.17g)"']
    d1 = tmp_path / "straight"
    d1.mkdir()
    write_deck(d1 / "in.t", geometry() + STYLES + ["run 200"] + out)
    run_deck(d1 / "in.t", np=np_, cwd=d1)
    d2 = tmp_path / "two"
    d2.mkdir()
    write_deck(d2 / "in.a", geometry() + STYLES + ["run 100", "write_restart half.rst"])
    run_deck(d2 / "in.a", np=np_, cwd=d2, log="log.a")
    write_deck(d2 / "in.b", ["read_restart half.rst", "neighbor 2e-6 bin"] + STYLES +
               ["run 100"] + out)
    run_deck(d2 / "in.b", np=np_, cwd=d2, log="log.b")

    def state(d, log):
        fr = read_dump(d / "final.dump")[-1][1]
        line = [ln for ln in (d / log).read_text().splitlines() if ln.startswith("ENERGY")][-1]
        return fr, np.array([float(v) for v in line.split()[1:]])

    a, ea = state(d1, "log.lammps")
    b, eb = state(d2, "log.b")
    for k in ("x", "y", "z", "vx", "vy", "vz", "f_hub[2]", "f_laser[2]", "f_loss[2]"):
        scale = np.max(np.abs(a[k])) or 1.0
        assert np.max(np.abs(a[k] - b[k])) <= 1e-12 * scale, k
    assert np.allclose(ea[:3], eb[:3], rtol=1e-12, atol=0)
    assert abs(ea[3] - eb[3]) <= 1e-12 * ea[0]


@pytest.mark.mpi
def test_spot_melting_deck_continues_from_a_restart(tmp_path):
    """The spot-melting deck continued from a restart file its run wrote at step 80
    (`restartevery`, while fix slm/dt changes dt) ends where the uninterrupted run
    ends, on 2 ranks: the appended history rows are the same rows (time to 1e-15, the
    rest to 1e-9 of each column's scale, the
    energy residual's that of the deposited energy), the end state the same to round-off. The
    block melts (dx = 50 um, to 0.5 ms). Without the clock in fix slm's restart
    record the continued run's time fell 78 steps behind (LAMMPS's Integrate::init
    drops the steps since the last change of dt)."""
    deck = REPO / "examples" / "spot_melting" / "in.spot_melting"
    base = {"dx": 50e-6, "tend": 0.5e-3}
    run_deck(deck, dict(base, restartevery=40), np=2, cwd=tmp_path / "a")
    (tmp_path / "b").mkdir()
    # the files alternate: .a at steps 40 and 120, .b at step 80
    (tmp_path / "b" / "r80").write_bytes((tmp_path / "a" / "spot.dump.restart.b").read_bytes())
    run_deck(deck, dict(base, restart="r80"), np=2, cwd=tmp_path / "b")
    ha = np.loadtxt(tmp_path / "a" / "spot.dump.hist")
    hb = np.loadtxt(tmp_path / "b" / "spot.dump.hist")
    assert 5 <= len(hb) < len(ha)
    tail = ha[-len(hb):]
    assert np.allclose(hb[:, 0], tail[:, 0], rtol=1e-15, atol=0)
    scale = np.abs(ha).max(axis=0) + 1e-300
    scale[9] = scale[6]    # the energy residual: round-off of the deposited energy
    assert np.all(np.abs(hb - tail) <= 1e-9 * scale)
    assert ha[-1, 2] > 0    # liquid mass: the continued part melts and flows
    ea = read_dump(tmp_path / "a" / "spot.dump.end")[-1][1]
    eb = read_dump(tmp_path / "b" / "spot.dump.end")[-1][1]
    assert np.array_equal(ea["id"], eb["id"])
    for c in ("x", "y", "z"):
        assert np.max(np.abs(ea[c] - eb[c])) <= 1e-12 * 1.2e-3
    for c in ("vx", "vy", "vz"):
        assert np.max(np.abs(ea[c] - eb[c])) <= 1e-9 * (np.max(np.abs(ea[c])) + 1e-30)
    assert np.max(np.abs(ea["f_hub[3]"] - eb["f_hub[3]"])) <= 1e-10 * np.max(ea["f_hub[3]"])


@pytest.mark.mpi
def test_spot_melting_continuation_keeps_its_loss_group_and_grid(tmp_path, monkeypatch):
    """A continuation of the spot deck takes the loss group (the top three layers of
    t = 0) from the restart file and cuts the ranks' domains in x and y only, also when
    particles have moved into the top region and a particle thrown far up has grown the
    box. The restart file is written after such moves (ten particles of the fourth layer
    lifted one spacing above the top face, particle 1 put 2 mm above the block, so the
    box is 2.4 mm tall against 1.2 mm across): redefining the group from its region
    counted 11 more particles (more loss power), and a grid chosen from the grown box
    split z, giving one rank every particle but one."""
    deck = REPO / "examples" / "spot_melting" / "in.spot_melting"
    dx, lz = 50e-6, 0.4e-3
    a = tmp_path / "a"
    a.mkdir()
    shutil.copyfile(deck, a / deck.name)
    monkeypatch.chdir(a)
    lmp = lammps_slm.lammps(["-log", "log.a", "-screen", "none", "-var", "dx", str(dx),
                             "-var", "tend", "2e-5"])
    try:
        lmp.file(deck.name)
        lmp.command("variable ntop equal count(top)")
        ntop = lmp.extract_variable("ntop")
        assert ntop == 3 * 24 * 24
        ids = lmp.numpy.extract_atom("id")[:lmp.extract_global("nlocal")]
        z = lmp.numpy.extract_atom("x")[:len(ids), 2]
        fourth = np.sort(ids[np.abs(z - (lz - 3.5 * dx)) < 0.1 * dx])[:10]
        for i in fourth:
            lmp.command(f"set atom {i} z {lz + 0.5 * dx}")
        lmp.command(f"set atom 1 z {lz + 2e-3}")
        lmp.command("write_restart moved.rst")
    finally:
        lmp.close()
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "moved.rst").write_bytes((a / "moved.rst").read_bytes())
    monkeypatch.chdir(tmp_path / "b")
    shutil.copyfile(deck, deck.name)
    lmp = lammps_slm.lammps(["-log", "log.b", "-screen", "none", "-var", "dx", str(dx),
                             "-var", "tend", "3e-5", "-var", "restart", "moved.rst"])
    try:
        lmp.file(deck.name)
        lmp.command("variable ntop equal count(top)")
        lmp.command(f"region chk block INF INF INF INF {lz - 3 * dx} INF units box")
        lmp.command("variable inregion equal count(all,chk)")
        assert lmp.extract_variable("ntop") == ntop
        assert lmp.extract_variable("inregion") == ntop + 11    # particle 1 too
        assert lmp.extract_global("boxhi")[2] > lz + 2e-3
    finally:
        lmp.close()
    _, log = run_deck(deck, {"dx": dx, "tend": 3e-5, "restart": "moved.rst"}, np=2,
                      cwd=tmp_path / "b", log="log.c")
    grid = [ln for ln in log.read_text().splitlines() if "MPI processor grid" in ln]
    assert grid and all(ln.split()[4] == "1" for ln in grid), grid


@pytest.mark.mpi
def test_spot_melting_deck_stops_at_its_walltime(tmp_path):
    """`walltime` stops a piece of a long run: the CI block (dx = 25 um) to 0.3 ms on 2
    ranks, stopped after 1 s of its run (a fraction of its steps on any machine),
    writes spot.dump.restart.c and its end state at that time; continued from that
    file it ends where the uninterrupted run ends (to round-off)."""
    deck = REPO / "examples" / "spot_melting" / "in.spot_melting"
    base = {"dx": 25e-6, "tend": 0.3e-3}
    run_deck(deck, base, np=2, cwd=tmp_path / "a", log="log.spot")
    run_deck(deck, dict(base, walltime="00:00:01"), np=2, cwd=tmp_path / "c", log="log.spot")
    assert "walltime 00:00:01 reached" in (tmp_path / "c" / "log.spot").read_text()
    stopped = read_dump(tmp_path / "c" / "spot.dump.end")[-1][1]
    ea = read_dump(tmp_path / "a" / "spot.dump.end")[-1][1]
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "rc").write_bytes((tmp_path / "c" / "spot.dump.restart.c").read_bytes())
    run_deck(deck, dict(base, restart="rc"), np=2, cwd=tmp_path / "d", log="log.spot")
    hc = np.loadtxt(tmp_path / "c" / "spot.dump.hist")
    ha = np.loadtxt(tmp_path / "a" / "spot.dump.hist")
    assert 0 < hc[-1, 0] < ha[-1, 0]    # it did stop early
    assert not np.array_equal(stopped["x"], ea["x"])
    ed = read_dump(tmp_path / "d" / "spot.dump.end")[-1][1]
    assert np.array_equal(ea["id"], ed["id"])
    for c in ("x", "y", "z"):
        assert np.max(np.abs(ea[c] - ed[c])) <= 1e-12 * 1.2e-3
    assert np.max(np.abs(ea["f_hub[2]"] - ed["f_hub[2]"])) <= 1e-10 * np.max(ea["f_hub[2]"])


@pytest.mark.mpi
@pytest.mark.verification
def test_spot_melting_short(tmp_path):
    """SPEC 3.3 at dx = 25 um on 2 ranks, the first 1.2 ms of the pulse (the full
    coarse run loses particles from 2.2 ms on): no particle is lost (the deck stops on a lost
    atom), a melt pool forms and grows, and the energy balance closes to 0.5 % of the
    deposited energy (issue 5)."""
    js = tmp_path / "spot.json"
    r = subprocess.run([sys.executable, "-m", "lammps_slm.cli", "verify", "spot_melting",
                        "--resolution", "short", "--np", "2", "--quiet",
                        "--out", str(tmp_path / "spot"), "--json", str(js)])
    assert r.returncode in (0, 1)
    m = json.loads(js.read_text())["metrics"]
    assert m["t_end_s"] >= 1.2e-3 * (1 - 1e-9)
    assert m["particles"] == 36864 and m["particles_lost"] == 0
    assert m["energy_residual_rel"] <= 5e-3
    assert m["depth_mm"] > 0.05 and m["radius_mm"] > 0.2
    # the connected pool is part of the liquid: it can only be smaller
    assert 0.2 < m["pool_radius_mm"] <= m["radius_mm"]
    assert 0.05 < m["pool_depth_mm"] <= m["depth_mm"]
    # slm verify --measure on the folder runs nothing and reports the same metrics, but
    # for the wall time (None: from the files only)
    js2 = tmp_path / "measured.json"
    r = subprocess.run([sys.executable, "-m", "lammps_slm.cli", "verify", "spot_melting",
                        "--resolution", "short", "--measure", "--out", str(tmp_path / "spot"),
                        "--json", str(js2)], capture_output=True, text=True)
    assert r.returncode in (0, 1) and "--measure  (the run in" in r.stdout
    mm = json.loads(js2.read_text())["metrics"]
    assert mm.pop("wall_time_s") is None
    assert mm == {k: v for k, v in m.items() if k != "wall_time_s"}


def test_spot_melting_fusion_line_of_a_cooling_run(tmp_path):
    """A run past the pulse (tend > tpulse): the pool metrics are those of the first
    row at or after the pulse's end, the fusion line the largest connected pool of the
    whole history (here deepest 0.2 ms after the laser stopped, widest during the
    pulse); a run that ends on that row (tend = tpulse) has no fusion line. The melted
    zone of the end dump (peak liquid fraction f_hub[13] > 0.5): the cluster under the
    beam, its radius at and below the top face (not the rim piled up above it, not a
    droplet landed far off), its depth to the lowest melted particle."""
    from lammps_slm.cases.spot_melting import HIST_COLUMNS, evaluate
    t = np.r_[np.linspace(0.0, 2.9e-3, 30), 3.0001e-3, np.linspace(3.1e-3, 3.6e-3, 6)]
    h = np.zeros((len(t), len(HIST_COLUMNS)))
    col = {c: k for k, c in enumerate(HIST_COLUMNS)}
    h[:, col["time"]] = t
    h[:, col["laser_energy"]] = np.minimum(t, 3e-3) * 531.0
    h[:, col["depth_pool"]] = 0.2e-3 * np.minimum(t, 3.2e-3) / 3e-3 - 1e-4 * (t > 3.2e-3 + 1e-9)
    h[:, col["radius_pool"]] = 0.5e-3 * np.minimum(t, 2.5e-3) / 2.5e-3 - 1e-4 * (t > 3e-3)
    h[:, col["radius"]] = h[:, col["radius_pool"]]
    h[:, col["depth"]] = h[:, col["depth_pool"]]
    np.savetxt(tmp_path / "spot.dump.hist", h)
    (tmp_path / "log.spot").write_text("Step Time Atoms\n0 0 36864\n100 0.0036 36864\n"
                                       "Loop time of 1 on 2 procs for 100 steps with 36864 atoms\n")
    m = evaluate(tmp_path, tmp_path / "log.spot", {"dx": 25e-6}, "ci", 2, 1.0, plot=False)["metrics"]
    # the row just past 3 ms (where a run to tend = tpulse stops), not the one before it
    assert m["t_end_s"] == pytest.approx(3.0001e-3) and m["t_run_end_s"] == pytest.approx(3.6e-3)
    assert m["pool_depth_mm"] == pytest.approx(0.2 * 3.0001 / 3) and m["pool_radius_mm"] == pytest.approx(0.4)
    assert m["fusion_depth_mm"] == pytest.approx(0.2 * 3.2 / 3.0)
    assert m["fusion_depth_time_s"] == pytest.approx(3.2e-3)
    assert m["fusion_radius_mm"] == pytest.approx(0.5)
    assert m["fusion_depth_deviation"] == pytest.approx(0.2 * 3.2 / 3.0 / 0.26 - 1)
    # a run that crashed has no end dump: measured with plot=True (slm verify --measure)
    # it reports the history's metrics and draws no section
    res = evaluate(tmp_path, tmp_path / "log.spot", {"dx": 25e-6}, "ci", 2, None, plot=True)
    assert res["metrics"] == dict(m, wall_time_s=None) and "cross_section" not in res["files"]
    # the melted zone from the end dump's peak liquid fraction f_hub[13]: a bowl of
    # radius 0.3 mm and depth 0.1 mm, resolidified (f_hub[4] = 0), a melted rim one
    # spacing above the top face out to r = 0.45 mm (piled up, not the section's width)
    # and a melted droplet far off on the top face (not connected)
    dx = 25e-6
    g = (np.arange(48) + 0.5) * dx
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, (np.arange(16) + 0.5) * dx, indexing="ij"))
    r = np.hypot(x - 0.6e-3, y - 0.6e-3)
    melted = (r / 0.3e-3) ** 2 + ((0.4e-3 - z) / 0.1e-3) ** 2 <= 1.0
    top = z == z.max()
    rim = top & (r < 0.45e-3) & (r > 0.25e-3)
    x, y = np.r_[x, x[rim], 0.05e-3], np.r_[y, y[rim], 0.05e-3]
    z = np.r_[z, z[rim] + dx, 0.4e-3 + 0.5 * dx]
    peak = np.r_[melted, np.ones(rim.sum() + 1)].astype(float)
    rows = "\n".join(f"{i + 1} {a:.9g} {b:.9g} {c:.9g} 0 {p:g}"
                     for i, (a, b, c, p) in enumerate(zip(x, y, z, peak)))
    (tmp_path / "spot.dump.end").write_text(
        f"ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{len(x)}\nITEM: BOX BOUNDS ff ff fm\n"
        "0 1.2e-3\n0 1.2e-3\n0 0.5e-3\nITEM: ATOMS id x y z f_hub[4] f_hub[13]\n" + rows + "\n")
    m = evaluate(tmp_path, tmp_path / "log.spot", {"dx": dx}, "ci", 2, 1.0, plot=False)["metrics"]
    inside = melted & (z[:len(melted)] < 0.4e-3)
    rmax = np.hypot(x[:len(melted)][inside] - 0.6e-3, y[:len(melted)][inside] - 0.6e-3).max()
    assert m["melted_radius_mm"] == pytest.approx((rmax + 0.5 * dx) * 1e3, rel=1e-12)
    assert 0.3 - dx * 1e3 < m["melted_radius_mm"] <= 0.3 + 0.5 * dx * 1e3
    zmin = z[:len(melted)][melted].min()
    assert m["melted_depth_mm"] == pytest.approx((0.4e-3 - zmin + 0.5 * dx) * 1e3, rel=1e-12)
    assert 0.1 - 0.5 * dx * 1e3 <= m["melted_depth_mm"] <= 0.1 + 0.5 * dx * 1e3
    assert m["melted_particles"] == melted.sum() + rim.sum()
    assert m["melted_depth_deviation"] == pytest.approx(m["melted_depth_mm"] / 0.26 - 1)
    assert m["liquid_outside_pool"] == 0
    (tmp_path / "spot.dump.end").unlink()
    # the same history up to the first row past 3 ms: a run to tend = tpulse
    np.savetxt(tmp_path / "spot.dump.hist", h[:31])
    m = evaluate(tmp_path, tmp_path / "log.spot", {"dx": 25e-6}, "ci", 2, 1.0, plot=False)["metrics"]
    assert m["t_end_s"] == pytest.approx(3.0001e-3) and "fusion_depth_mm" not in m
