"""compute slm/meltpool and the MDAnalysis analysis of dumps (lammps_slm.meltpool).

The temperature is imposed (fix slm/temperature with an atom-style variable) on a
lattice of steel particles without flow, as an ellipsoid about a lattice point on the
top layer:  T = T_L + A (1 - q),  q = (x-xc)^2/a^2 + (y-yc)^2/b^2 + (z-zc)^2/c^2,
so the T_L iso-surface is the ellipsoid q = 1 with semi-axes a, b, c (the upper half
is cut off by the top of the material at zc).

Isotherm criterion, tolerance: along any segment T is a concave quadratic, so the
linearly interpolated crossing lies inside the true ellipsoid (extents never exceed
2a, 2b, c), and on the lattice line through the centre along x it falls short by at
most dx^2/(8a) (the chord error of a parabola of curvature 2A/a^2 over one spacing,
divided by the slope 2A/a at the tip). Hence 2a - dx^2/(4a) <= length <= 2a, and
likewise for the width (b) and the depth (c, one side).
"""

import numpy as np
import pytest

import lammps_slm
from conftest import STEEL, write_deck
from lammps_slm.meltpool import COLUMNS, connected_pool, cross_section_png, meltpool_frames
from lammps_slm.run import read_dump, read_thermo, run_deck

def _have_mda():
    """MDAnalysis >= 2.8 (additional dump columns); the Open MPI lane's Debian root has none."""
    try:
        import MDAnalysis
    except ImportError:
        return False
    return tuple(int(p) for p in MDAnalysis.__version__.split(".")[:2]) >= (2, 8)


NEEDS_MDA = pytest.mark.skipif(not _have_mda(), reason="MDAnalysis >= 2.8 not installed")
BOTH = ["compute", pytest.param("python", marks=NEEDS_MDA)]

DX = 1e-4
H = 1.5e-4
TL, TS = 1727.0, 1679.0
A = 25.0    # K above T_L at the centre; T >= T_L - 64 A > 0 everywhere in the box
SEMI = (6.3 * DX, 4.6 * DX, 3.4 * DX)
CENTRE = (10 * DX, 8 * DX, 8 * DX)    # a lattice point of the top layer (z = 0 .. 8 dx)
NX, NY, NZ = 20, 16, 9
MASS = 7200 * DX ** 3
DUMP = ("write_dump all custom {} id type x y z mass c_rho f_hub[2] f_hub[4] "
        "modify sort id format float %.17g")


def field(amp="25", centre=CENTRE, semi=SEMI, size="1", dy=None):
    """The ellipsoid, its semi-axes scaled by sqrt(size); dy: the expression of y - yc."""
    (xc, yc, zc), (a, b, c) = centre, semi
    dy = dy or f"y-{yc}"
    return (f"variable T atom {TL}+({amp})*(1-(((x-{xc})/{a})^2+(({dy})/{b})^2"
            f"+((z-{zc})/{c})^2)/({size}))")


def deck(boundary="f f f", newton="on", computes=(), amp="25", hub=True, size="1"):
    lines = [f"newton {newton}", "units si", "dimension 3", "atom_style sph",
             f"boundary {boundary}", "atom_modify map array", f"lattice sc {DX}",
             f"region box block 0 {NX} 0 {NY} 0 {NZ}", "create_box 1 box",
             "create_atoms 1 box", f"mass * {MASS}", f"neighbor {0.1 * DX} bin",
             field(amp, size=size)]
    if hub:
        lines += [f"fix hub all slm h {H} temperature 300 {STEEL}",
                  "fix hold all slm/temperature v_T", "pair_style slm/conduction",
                  "pair_coeff * *", "compute rho all property/atom rho", "timestep 1e-6"]
    return lines + list(computes)


def vector(lmp, cid):
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
    v = lmp.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
    return np.array([v[k] for k in range(len(COLUMNS))])


def run_in_process(lines, cids, dump=None):
    lmp = lammps_slm.lammps()
    try:
        for line in lines:
            lmp.command(line)
        out = {c: vector(lmp, c) for c in cids}
        if dump:
            lmp.command(DUMP.format(dump))
        return out
    finally:
        lmp.close()


def q_of(x):
    return sum(((x[:, k] - CENTRE[k]) / SEMI[k]) ** 2 for k in range(3))


ISO = f"compute iso all slm/meltpool criterion isotherm top {CENTRE[2]}"
ISO_AUTO = f"compute isoa all slm/meltpool criterion isotherm axis {CENTRE[0]} {CENTRE[1]}"
LIQ = "compute liq all slm/meltpool"


def test_isotherm_ellipsoid(tmp_path):
    """Isotherm extents 2a, 2b, c within the interpolation bound; Tmax and its position
    exact; top auto adds half a spacing; radius about the axis within the bound of a;
    volume and mass of the T >= T_L particles."""
    dump = tmp_path / "state.dump"
    v = run_in_process(deck(computes=[ISO, ISO_AUTO, "run 0"]), ["iso", "isoa"], dump)
    iso, isoa = v["iso"], v["isoa"]
    step, fr = read_dump(dump)[-1]
    x = np.column_stack([fr["x"], fr["y"], fr["z"]])
    T = fr["f_hub[2]"]
    k = int(np.argmax(T))
    assert iso[0] == T[k] and abs(T[k] - (TL + A)) <= 1e-9 * TL
    assert np.array_equal(iso[1:4], x[k]) and np.allclose(x[k], CENTRE, rtol=0, atol=1e-15)
    a, b, c = SEMI
    length, width, depth, radius = iso[4:8]
    eps = 1e-12 * a    # round-off
    assert 2 * a - DX ** 2 / (4 * a) - eps <= length <= 2 * a + eps, length / (2 * a)
    assert 2 * b - DX ** 2 / (4 * b) - eps <= width <= 2 * b + eps, width / (2 * b)
    assert c - DX ** 2 / (8 * c) - eps <= depth <= c + eps, depth / c
    assert radius == pytest.approx((length + width) / 4, rel=1e-15)
    # top auto: the top layer (z = zc) plus half a spacing
    assert isoa[6] == pytest.approx(depth + DX / 2, rel=1e-12)
    assert a - DX ** 2 / (8 * a) - eps <= isoa[7] <= a + eps
    assert np.array_equal(isoa[4:6], iso[4:6])
    n_in = int(np.sum(T >= TL))
    assert n_in == int(np.sum(q_of(x) <= 1.0)) > 50
    assert iso[8] == pytest.approx(n_in * DX ** 3, rel=1e-12)
    assert iso[9] == pytest.approx(n_in * MASS, rel=1e-12)
    # a single evaluation: the peaks are the current values
    assert np.array_equal(iso[10:], iso[[0, 4, 5, 6, 7, 8]])


def test_liquid_criterion_matches_particle_geometry(tmp_path):
    """The liquid particles (f_L > 0.5, i.e. T > (T_S+T_L)/2 for the mushy law) extended
    by half a spacing: extents, depth from the top, volume and mass from counting them."""
    dump = tmp_path / "state.dump"
    liq = run_in_process(deck(computes=[LIQ, "run 0"]), ["liq"], dump)["liq"]
    step, fr = read_dump(dump)[-1]
    x = np.column_stack([fr["x"], fr["y"], fr["z"]])
    phase = fr["f_hub[4]"]
    liquid = phase > 0.5
    # the phase follows the imposed field: T > (T_S + T_L)/2 <=> q < 1 + (T_L - T_S)/(2A)
    assert np.array_equal(liquid, q_of(x) < 1 + (TL - TS) / (2 * A))
    p = x[liquid]
    n = len(p)
    assert n > 100
    half = DX / 2
    assert liq[4] == pytest.approx(p[:, 0].max() - p[:, 0].min() + DX, rel=1e-12)
    assert liq[5] == pytest.approx(p[:, 1].max() - p[:, 1].min() + DX, rel=1e-12)
    top = x[:, 2].max() + half
    assert liq[6] == pytest.approx(top - (p[:, 2].min() - half), rel=1e-12)
    assert liq[7] == pytest.approx((liq[4] + liq[5]) / 4, rel=1e-15)
    assert liq[8] == pytest.approx(n * DX ** 3, rel=1e-12)
    assert liq[9] == pytest.approx(n * MASS, rel=1e-12)


def test_connected_pool_leaves_out_droplets():
    """connected_pool on a constructed lattice: a liquid hemisphere (radius 6 dx) in a
    solid block, a detached droplet outside it and a liquid chain touching it at one
    spacing. The pool is the hemisphere with the chain, measured exactly as the
    liquid extents (largest distance + dx/2, lowest particle - dx/2); the droplet only
    counts as outside."""
    dx, n = 1.0e-5, 24
    g = (np.arange(n) + 0.5) * dx
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, g, indexing="ij"))
    top, c = n * dx, 12 * dx
    liquid = (x - c) ** 2 + (y - c) ** 2 + (z - top) ** 2 < (6 * dx) ** 2
    r = np.hypot(x - c, y - c)
    chain = (np.abs(y - c - 0.5 * dx) < 1e-12) & (z > top - dx) \
        & (x > c + 6 * dx) & (x < c + 8 * dx)
    assert chain.sum() == 2 and not (chain & liquid).any()
    drop = (r > 10 * dx) & (z > top - dx) & (x < 2 * dx) & (y < 2 * dx)
    pos = np.c_[x, y, z]
    got = connected_pool(pos, liquid | chain | drop, link=1.5 * dx, axis=(c, c), top=top,
                         spacing=dx)
    body = liquid | chain
    assert got["particles"] == body.sum() and got["outside"] == drop.sum() > 0
    assert got["radius"] == pytest.approx(r[body].max() + 0.5 * dx, rel=1e-14)
    assert r[chain].max() == r[body].max() and got["radius"] < r[drop].min()
    assert got["depth"] == pytest.approx(top - (z[liquid].min() - 0.5 * dx), rel=1e-14)
    # alone, the droplet is the pool; no liquid, no pool
    assert connected_pool(pos, drop, 1.5 * dx, (c, c), top, dx)["outside"] == 0
    assert connected_pool(pos, np.zeros(len(x), bool), 1.5 * dx, (c, c), top, dx) == \
        {"radius": 0.0, "depth": 0.0, "particles": 0, "outside": 0}


def same_thermo_on_ranks(tmp_path, make_deck):
    """Run make_deck(newton) on 1 rank, and on 2 ranks with newton on and off; assert
    that every thermo column is identical and return the 1-rank columns."""
    rows = {}
    for np_, newton in ((1, "on"), (2, "on"), (2, "off")):
        d = tmp_path / f"np{np_}_{newton}"
        d.mkdir()
        write_deck(d / "in.mp", make_deck(newton))
        run_deck(d / "in.mp", np=np_, cwd=d)
        rows[(np_, newton)] = read_thermo(d / "log.lammps")
    ref = rows[(1, "on")]
    for key, got in rows.items():
        for col in ref:
            assert np.array_equal(ref[col], got[col]), (key, col)
    return ref


# two droplets of 14 liquid particles (radius 1.5 dx about a corner lattice point of
# the bottom layer), one in each half along x, at least 2.2 dx from the liquid of the
# ellipsoid (which reaches down to z = 3.24 dx); their atom IDs are smaller than any of
# the pool's, so the largest cluster is not the one with the smallest label
DROPS = ((1 * DX, 1 * DX, 0.0), (18 * DX, 14 * DX, 0.0))
CON = f"compute con all slm/meltpool pool connected axis {CENTRE[0]} {CENTRE[1]}"
CON_ALL = f"compute conall all slm/meltpool axis {CENTRE[0]} {CENTRE[1]}"


def droplet_deck(newton="on", computes=()):
    hot = "+".join(f"((x-{a})^2+(y-{b})^2+(z-{c})^2<{(1.5 * DX) ** 2 * (1 + 1e-9)})"
                   for a, b, c in DROPS)
    lines = deck(newton=newton, computes=computes)
    k = next(i for i, ln in enumerate(lines) if ln.startswith("variable T"))
    lines[k:k + 1] = [lines[k].replace("variable T", "variable Tpool"),
                      f"variable T atom ternary({hot},{TL + A},v_Tpool)"]
    return lines


def test_connected_pool_compute(tmp_path):
    """pool connected on a pool with two detached droplets: the cluster is the pool, and
    its extents, volume and mass are those of the liquid particles outside the
    droplets, as measured by connected_pool on the dump; Tmax stays the group's; pool
    all takes the droplets in (depth down to the bottom)."""
    dump = tmp_path / "state.dump"
    v = run_in_process(droplet_deck(computes=[CON, CON_ALL, "run 0"]), ["con", "conall"], dump)
    con, every = v["con"], v["conall"]
    step, fr = read_dump(dump)[-1]
    x = np.column_stack([fr["x"], fr["y"], fr["z"]])
    liquid = fr["f_hub[4]"] > 0.5
    drop = np.zeros(len(x), bool)
    for d in DROPS:
        drop |= np.sum((x - d) ** 2, axis=1) < (1.5 * DX) ** 2 * (1 + 1e-9)
    assert drop.sum() == 28 and liquid[drop].all()
    body = liquid & ~drop
    assert body.sum() > 200 and np.min(x[body, 2]) > 3 * DX
    top = x[:, 2].max() + DX / 2
    py = connected_pool(x, liquid, H, CENTRE[:2], top, DX)
    assert py["particles"] == body.sum() and py["outside"] == 28
    p = x[body]
    assert con[4] == pytest.approx(np.ptp(p[:, 0]) + DX, rel=1e-12)
    assert con[5] == pytest.approx(np.ptp(p[:, 1]) + DX, rel=1e-12)
    assert con[6] == pytest.approx(py["depth"], rel=1e-12)
    assert con[7] == pytest.approx(py["radius"], rel=1e-12)
    assert con[8] == pytest.approx(body.sum() * DX ** 3, rel=1e-12)
    assert con[9] == pytest.approx(body.sum() * MASS, rel=1e-12)
    assert np.array_equal(con[:4], every[:4])
    assert every[6] == pytest.approx(top + DX / 2, rel=1e-12)
    assert every[8] == pytest.approx(liquid.sum() * DX ** 3, rel=1e-12)
    assert every[7] > con[7]


@pytest.mark.mpi
def test_connected_ranks_and_newton(tmp_path):
    """pool connected with the pool across the rank boundary and a droplet in each
    half: 1 and 2 ranks, newton on and off, identical vectors."""
    thermo = ["thermo 1", "thermo_style custom step c_con[*]",
              "thermo_modify format float %.17g", "run 2"]
    ref = same_thermo_on_ranks(tmp_path, lambda newton: droplet_deck(newton, [CON] + thermo))
    assert ref["c_con[7]"][-1] == pytest.approx(5 * DX, rel=1e-12)
    assert ref["c_con[9]"][-1] > 200 * DX ** 3


def test_no_pool_gives_zero_extents():
    """All solid: Tmax and its position, every extent, volume and mass zero."""
    lines = [("variable T atom 1500+1e-3*x" if ln.startswith("variable T") else ln)
             for ln in deck(computes=[ISO, LIQ, "run 0"])]
    v = run_in_process(lines, ["iso", "liq"])
    for vec in v.values():
        # the hottest particles are the last x layer; the lowest id among them: y = z = 0
        assert vec[0] == pytest.approx(1500 + 1e-3 * (NX - 1) * DX, rel=1e-14)
        assert np.allclose(vec[1:4], [(NX - 1) * DX, 0, 0], rtol=0, atol=1e-15)
        assert np.all(vec[4:10] == 0.0) and np.all(vec[11:] == 0.0) and vec[10] == vec[0]


@NEEDS_MDA
def test_python_analysis_agrees_with_compute(tmp_path):
    """meltpool_frames on a dump of the state (format %.17g) gives the compute's vector
    bit for bit: the same arithmetic on the same doubles (positions read in double
    precision, the same order-independent sum), for both criteria."""
    dump = tmp_path / "state.dump"
    v = run_in_process(deck(computes=[ISO, ISO_AUTO, LIQ, "run 0"]), ["iso", "isoa", "liq"], dump)
    got = {
        "iso": meltpool_frames(dump, "isotherm", liquidus=TL, h=H, top=CENTRE[2])[-1],
        "isoa": meltpool_frames(dump, "isotherm", liquidus={1: TL}, h=H,
                                axis=CENTRE[:2])[-1],
        "liq": meltpool_frames(dump, "liquid")[-1],
    }
    for cid, fr in got.items():
        assert np.array_equal(np.array([fr[c] for c in COLUMNS]), v[cid]), cid
    png = tmp_path / "section.png"
    m = cross_section_png(dump, png, plane="y", criterion="isotherm", liquidus=TL, h=H)
    assert png.stat().st_size > 5000
    assert m["length"] == got["isoa"]["length"]


@pytest.mark.parametrize("part", BOTH)
def test_isotherm_across_periodic_boundary(tmp_path, part):
    """A pool cut by a periodic face (y periodic, centre on the face y = 0): the images
    nearest to the hottest particle make it whole, so length, width and depth equal
    those of the same pool in the middle of a non-periodic box; the Python analysis
    follows LAMMPS' ghosts and images bit for bit."""
    centre = (CENTRE[0], 0.0, CENTRE[2])
    ref = run_in_process(deck(computes=[ISO, LIQ, "run 0"]), ["iso", "liq"])
    lines = deck(boundary="f p f", computes=[ISO, LIQ, "run 0"])
    # y - yc as the nearest periodic image, so the imposed field is periodic too
    dy = f"y-{NY * DX}*(y>{NY * DX / 2})"
    lines = [field(centre=centre, dy=dy) if ln.startswith("variable T") else ln for ln in lines]
    dump = tmp_path / "state.dump"
    v = run_in_process(lines, ["iso", "liq"], dump)
    for cid in ("iso", "liq"):
        assert v[cid][4:10] == pytest.approx(ref[cid][4:10], rel=1e-9), cid
    if part == "compute":
        return
    for cid, kw in (("iso", dict(criterion="isotherm", liquidus=TL, h=H, top=CENTRE[2])),
                    ("liq", dict(criterion="liquid"))):
        fr = meltpool_frames(dump, **kw)[-1]
        assert np.array_equal(np.array([fr[c] for c in COLUMNS]), v[cid]), cid


@pytest.mark.parametrize("part", BOTH)
def test_2d(tmp_path, part):
    """2-D: depth along y, width 0, radius length/2 (no axis); the same bounds."""
    a, c = 6.3 * DX, 3.4 * DX
    xc, yc = 10 * DX, 8 * DX
    lines = ["units si", "dimension 2", "atom_style sph", "boundary f f p",
             "atom_modify map array", f"lattice sq {DX}",
             f"region box block 0 {NX} 0 9 -0.5 0.5", "create_box 1 box", "create_atoms 1 box",
             f"mass * {7200 * DX ** 2}", f"neighbor {0.1 * DX} bin",
             f"variable T atom {TL}+{A}*(1-((x-{xc})/{a})^2-((y-{yc})/{c})^2)",
             f"fix hub all slm h {H} temperature 300 {STEEL}",
             "fix hold all slm/temperature v_T", "pair_style slm/conduction", "pair_coeff * *",
             "compute rho all property/atom rho",
             f"compute iso all slm/meltpool criterion isotherm top {yc}",
             "compute liq all slm/meltpool", "run 0"]
    dump = tmp_path / "state.dump"
    v = run_in_process(lines, ["iso", "liq"], dump)
    iso, liq = v["iso"], v["liq"]
    eps = 1e-12 * a
    assert 2 * a - DX ** 2 / (4 * a) - eps <= iso[4] <= 2 * a + eps
    assert iso[5] == 0.0 and liq[5] == 0.0
    assert c - DX ** 2 / (8 * c) - eps <= iso[6] <= c + eps
    assert iso[7] == pytest.approx(iso[4] / 2, rel=1e-15)
    if part == "compute":
        return
    for cid, kw in (("iso", dict(criterion="isotherm", liquidus=TL, h=H, top=yc)),
                    ("liq", dict(criterion="liquid"))):
        fr = meltpool_frames(dump, dimension=2, **kw)[-1]
        assert np.array_equal(np.array([fr[c] for c in COLUMNS]), v[cid]), cid


# a pulse: the pool grows (semi-axes up to sqrt(1.5) times) until step 6 and shrinks
# again, so that after step 10 the current pool is smaller than the peak pool
PULSE = "1+0.5*sin(PI*step/12)"


def pulse_deck(steps, computes=(ISO, LIQ, CON)):
    thermo = "thermo_style custom step c_iso[5] c_iso[12] c_liq[5] c_liq[12] c_con[5] c_con[12]"
    return deck(computes=list(computes) + ["thermo 1", thermo, f"run {steps}"], size=PULSE)


def test_peaks_once_per_step_and_over_restart(tmp_path, monkeypatch):
    """Peaks: run 10 + run 10 (step 10 evaluated twice) equals run 20; write_restart at
    step 10 and read_restart with the compute defined again under the same ID gives the
    same peaks at step 20 as the straight run; the peak exceeds the current value."""
    monkeypatch.chdir(tmp_path)
    cids = ["iso", "liq", "con"]
    straight = run_in_process(pulse_deck(20), cids)
    split = run_in_process(pulse_deck(10) + ["run 10"], cids)
    for cid in straight:
        assert np.array_equal(straight[cid], split[cid]), cid
        assert straight[cid][11] > straight[cid][4]    # peak length above the current
    run_in_process(pulse_deck(10) + ["write_restart half.restart"], [])
    second = (["read_restart half.restart", f"neighbor {0.1 * DX} bin", field(size=PULSE)] +
              [ln for ln in deck(size=PULSE) if ln.startswith(("fix ", "pair_", "compute ",
                                                               "timestep"))] +
              [ISO, LIQ, CON, "run 10"])
    second = [ln.replace(f"temperature 300 {STEEL}", STEEL) for ln in second]
    restarted = run_in_process(second, cids)
    for cid in straight:
        assert np.array_equal(straight[cid], restarted[cid]), cid
    # another criterion under the same ID: the stored peaks do not apply (warning), the
    # peaks start again from the state after the restart
    other = [ln.replace("compute liq all slm/meltpool",
                        "compute liq all slm/meltpool criterion isotherm") for ln in second]
    fresh = run_in_process(other, ["liq"])["liq"]
    assert fresh[11] < straight["liq"][11]


@pytest.mark.mpi
def test_ranks_and_newton(tmp_path):
    """1 and 2 MPI ranks, newton on and off: identical vectors (all 16 columns, both
    criteria, printed with 17 digits) over a pulse of 12 steps."""
    thermo = ["thermo 4", "thermo_style custom step c_iso[*] c_liq[*] c_isoa[*]",
              "thermo_modify format float %.17g", "run 12"]
    ref = same_thermo_on_ranks(tmp_path, lambda newton: deck(
        newton=newton, computes=[ISO, LIQ, ISO_AUTO] + thermo, size=PULSE))
    assert ref["c_iso[5]"][-1] > 0 and ref["c_liq[9]"][-1] > 0


@NEEDS_MDA
def test_python_frames_of_a_conduction_run(tmp_path, monkeypatch):
    """A hot spot held at 3000 K on the top face melts a pool by conduction, then cools
    (hold removed): meltpool_frames of the dump (every 25 steps, as thermo) equals the
    compute at every frame, peaks included, bit for bit; h is given to the deck as
    $(1.5*v_dx) = 1.5000000000000001e-4 and to Python as 1.5e-4 (lattice pairs at
    exactly 2h are excluded by both)."""
    monkeypatch.chdir(tmp_path)
    lines = ["units si", "atom_style sph", "boundary f f f", "variable dx equal 1e-4",
             "lattice sc ${dx}", "region box block 0 16 0 16 0 8", "create_box 1 box",
             "create_atoms 1 box", "mass 1 $(7200*v_dx^3)", "neighbor $(0.1*v_dx) bin",
             f"fix hub all slm h $(1.5*v_dx) temperature 300 {STEEL}",
             "region spot cylinder z 7.5 7.5 2.1 6.5 INF", "group spot region spot",
             "fix heat spot slm/temperature 3000", "pair_style slm/conduction",
             "pair_coeff * *", "timestep 5e-5", "compute rho all property/atom rho",
             "compute iso all slm/meltpool criterion isotherm axis 7.5e-4 7.5e-4",
             "compute liq all slm/meltpool",
             "dump d all custom 25 melt.dump id type x y z mass c_rho f_hub[2] f_hub[4]",
             "dump_modify d sort id format float %.17g",
             "thermo_style custom step c_iso[*] c_liq[*]", "thermo_modify format float %.17g",
             "thermo 25", "log melt.log", "run 150", "unfix heat", "run 100"]
    run_in_process(lines, [])
    rows = read_thermo("melt.log")    # the second run; its first row repeats step 150
    for cid, kw in (("iso", dict(criterion="isotherm", liquidus=TL, h=H, axis=(7.5e-4, 7.5e-4))),
                    ("liq", dict(criterion="liquid"))):
        frames = {f["step"]: f for f in meltpool_frames("melt.dump", **kw)}
        assert len(frames) == 11
        for k, step in enumerate(rows["Step"]):
            want = np.array([rows[f"c_{cid}[{c + 1}]"][k] for c in range(len(COLUMNS))])
            got = np.array([frames[int(step)][c] for c in COLUMNS])
            assert np.array_equal(got, want), (cid, step)
        last = frames[250]
        assert last["peak_depth"] > last["depth"] and last["peak_volume"] > last["volume"]


def test_section_outline_does_not_bridge_to_droplets():
    """The T = T_L outline of a section is a contour on the slab's triangulation. A pool
    in a lattice block (top at z = 0), two hot droplets 0.3 mm above the cold surface:
    on the full Delaunay triangulation the contour runs through the void between the
    surface and the droplets; without triangles longer than two spacings it stays in
    the material (every vertex at z <= dx/2, the top particle row's upper edge)."""
    pytest.importorskip("matplotlib")
    from lammps_slm.meltpool import slab_triangulation
    from lammps_slm.plot import pyplot
    import matplotlib.tri as mtri
    plt = pyplot()
    dx, a, c = 1.25e-2, 0.3, 0.15                   # mm: spacing, pool semi-axes
    gx, gz = np.meshgrid(np.arange(-0.6, 0.6, dx) + dx / 2, -np.arange(0, 0.4, dx) - dx / 2)
    xs = np.r_[gx.ravel(), -0.45, 0.5]
    zs = np.r_[gz.ravel(), 0.3, 0.3]
    field = 100.0 * (1.0 - (xs / a) ** 2 - (zs / c) ** 2)   # T - T_L
    field[-2:] = 100.0                                       # molten droplets
    fig, ax = plt.subplots()
    try:
        def top(tri):
            cs = ax.tricontour(tri, field, levels=[0.0])
            return max(seg[:, 1].max() for seg in cs.allsegs[0])
        assert top(mtri.Triangulation(xs, zs)) > 0.1
        assert top(slab_triangulation(xs, zs, 2 * dx)) <= dx / 2 + 1e-12
    finally:
        plt.close(fig)
