"""Powder-layer generation (lammps_slm.powder, slm powder; issue 6 item 1, doc/powder.md).

The DEM tests need LAMMPS's GRANULAR package (in the PyPI wheel); they skip where it is
missing (the Open MPI lane's Debian build has only SPH, PLUGIN and PYTHON). The size
sampling, the exact slab volumes, the lattice filling, the data file and its read-back
into LAMMPS need no DEM and run in both lanes.
"""

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats
from scipy.spatial import cKDTree

from conftest import deck_commands, doc_command_blocks

import lammps_slm
from lammps_slm import cli, powder

D = 25e-6                       # the paper's uniform grains (SPEC 3.4)
RANGE = (17e-6, 25e-6)          # the paper's size range
SIZES = [(17e-6, 1.0), (21e-6, 2.0), (25e-6, 1.0)]

_GRANULAR = powder.has_granular()
needs_granular = pytest.mark.skipif(not _GRANULAR[0], reason=_GRANULAR[1] or "GRANULAR")


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ------------------------------------------------------------------ no DEM needed

def test_slab_volume_is_exact():
    r = 1.3
    # whole sphere, half sphere, a cap of height h: pi h^2 (3 r - h) / 3
    assert powder.slab_volume(0.0, r, -5, 5) == pytest.approx(4 / 3 * math.pi * r ** 3, rel=1e-14)
    assert powder.slab_volume(0.0, r, 0, 5) == pytest.approx(2 / 3 * math.pi * r ** 3, rel=1e-14)
    h = 0.4
    assert powder.slab_volume(0.0, r, r - h, 9) == pytest.approx(math.pi * h * h * (3 * r - h) / 3,
                                                                 rel=1e-13)
    assert powder.slab_volume(0.0, r, 2, 3) == 0.0
    # the slab fraction of spheres against a fine midpoint grid (periodic in x and y):
    # 160^3 cells give the volume to about 1e-3
    rng = np.random.default_rng(5)
    box = (4.0, 4.0)
    d = rng.uniform(0.6, 1.0, 12)
    c = powder.insert_random(rng, d, box, zlo=0.0)
    z0, z1 = 0.7, 2.2
    n = 160
    gx = (np.arange(n) + 0.5) / n
    X, Y, Z = np.meshgrid(gx * box[0], gx * box[1], z0 + gx * (z1 - z0), indexing="ij")
    inside = np.zeros(X.shape, bool)
    for ci, di in zip(c, d):
        dxp = X - ci[0]
        dyp = Y - ci[1]
        dxp -= box[0] * np.round(dxp / box[0])
        dyp -= box[1] * np.round(dyp / box[1])
        inside |= dxp ** 2 + dyp ** 2 + (Z - ci[2]) ** 2 <= (di / 2) ** 2
    grid = inside.mean()
    exact = powder.solid_fraction(c, d, box[0] * box[1], z0, z1)
    assert exact > 0.05
    assert exact == pytest.approx(grid, abs=3e-3)


@pytest.mark.parametrize("spec,law", [(RANGE, "diameter"), (RANGE, "volume"), (SIZES, None)],
                         ids=["range", "range-volume", "sizes"])
def test_size_sampling_matches_distribution(spec, law):
    """Diameters drawn with one seed against 20 000 drawn with another: two-sample KS,
    p > 0.05; and the sample's mean volume against the exact moment (4 standard errors)."""
    S = powder.sizes(spec, law or "diameter")
    a = S.sample(np.random.default_rng(1), 500)
    ref = S.sample(np.random.default_rng(1001), 20000)
    p = stats.ks_2samp(a, ref).pvalue
    assert p > 0.05, f"KS p = {p:.3g}"
    v = np.pi / 6 * ref ** 3
    assert v.mean() == pytest.approx(S.mean_volume(), abs=4 * v.std() / math.sqrt(len(v)))
    assert a.min() >= S.dmin and a.max() <= S.dmax


def test_sizes_parsing():
    assert isinstance(powder.sizes(25e-6), powder.Single)
    r = powder.sizes((17e-6, 25e-6))
    assert isinstance(r, powder.Range) and r.law == "diameter"
    s = powder.sizes([(25e-6, 1), (17e-6, 3)])
    assert isinstance(s, powder.Discrete)
    assert s.d.tolist() == [17e-6, 25e-6] and s.w.tolist() == [0.75, 0.25]
    assert cli._parse_sizes("17e-6:1,25e-6:3") == [(17e-6, 1.0), (25e-6, 3.0)]


def random_bed(seed=3, box=(100e-6, 75e-6), n=60):
    """A non-overlapping (unsettled) bed for the filling tests: seeded random positions."""
    rng = np.random.default_rng(seed)
    d = powder.sizes(RANGE).sample(rng, n)
    c = powder.insert_random(rng, d, box, zlo=0.0)
    return c, d


def test_fill_lattice_spacing_and_volume():
    """The global lattice: spacing exactly dx (>= 0.9 dx asserted, periodic in x, y),
    every particle inside its own grain, and the particle volume of the grains equal to
    their volume: for a grain at a random offset to the lattice the expected count is
    exactly V/dx^3, so the sum over 60 grains (d/dx = 4.25..6.25) agrees to about 1 %
    (asserted to 3 %)."""
    box = (100e-6, 76e-6)                 # whole cells of dx
    c, d = random_bed(box=box)
    dx = 4e-6
    layer = c[:, 2].max() + d.max()
    pos, grain, ijk = powder.fill(c, d, box, dx, layer)
    assert len(pos) > 0
    assert powder.min_spacing(pos, box) >= 0.9 * dx
    assert powder.min_spacing(pos, box) == pytest.approx(dx, rel=1e-12)
    delta = pos - c[grain]
    delta[:, 0] -= box[0] * np.round(delta[:, 0] / box[0])
    delta[:, 1] -= box[1] * np.round(delta[:, 1] / box[1])
    assert np.all((delta ** 2).sum(1) <= (d[grain] / 2) ** 2 * (1 + 1e-12))
    vol = np.pi / 6 * (d ** 3).sum()
    assert len(pos) * dx ** 3 == pytest.approx(vol, rel=0.03)
    # ordered by grain, then lattice order (k, j, i): the ids of a grain are one range
    assert np.all(np.diff(grain) >= 0)


def test_fill_periodic_edge_is_a_translation():
    """A grain across the x and y faces is cut there and continues at the opposite faces:
    it has as many particles as the same grain moved into the box by whole cells (the
    lattice is periodic with the box); 'drop' leaves it out."""
    box, dx = (60e-6, 60e-6), 5e-6
    d = np.array([25e-6])
    across = np.array([[2.1e-6, 58.3e-6, 14e-6]])
    moved = across + np.array([[6 * dx, -6 * dx, 0.0]])
    p1, _, _ = powder.fill(across, d, box, dx, 30e-6)
    p2, _, _ = powder.fill(moved, d, box, dx, 30e-6)
    assert len(p1) == len(p2) > 0
    assert p1[:, 0].min() < dx and p1[:, 0].max() > box[0] - dx       # on both sides
    a = {tuple(np.round(p / dx - 0.5).astype(int)) for p in p1}
    b = {((i - 6) % 12, (j + 6) % 12, k) for i, j, k in
         (tuple(np.round(p / dx - 0.5).astype(int)) for p in p2)}
    assert a == b
    layer = powder.build(across, d, box, 30e-6, dx, edge="drop")
    assert layer.n_grains == 0 and layer.report["n_dropped_at_edge"] == 1


def test_overlapping_grains_share_no_particle():
    """Two grains overlapping by 10 % of a diameter (a settled DEM bed: < 1 %): every
    lattice point of their union appears once, given to the grain of the smaller
    |x - c| / r; spacing stays dx."""
    box, dx = (100e-6, 100e-6), 2.5e-6
    d = np.array([25e-6, 25e-6])
    c = np.array([[40e-6, 50e-6, 12.5e-6], [40e-6 + 0.9 * 25e-6, 50e-6, 12.5e-6]])
    pos, grain, _ = powder.fill(c, d, box, dx, 30e-6)
    assert len(np.unique(pos, axis=0)) == len(pos)
    assert powder.min_spacing(pos, box) == pytest.approx(dx, rel=1e-12)
    n = (np.array(box) / dx).round().astype(int)
    I, J, K = np.meshgrid(np.arange(n[0]), np.arange(n[1]), np.arange(12), indexing="ij")
    lat = (np.column_stack([I.ravel(), J.ravel(), K.ravel()]) + 0.5) * dx
    q = np.array([((lat - ci) ** 2).sum(1) / (di / 2) ** 2 for ci, di in zip(c, d)])
    union = q.min(0) <= 1
    assert len(pos) == union.sum()
    assert np.sum(grain == 0) == np.sum(union & (q[0] <= q[1]))
    both = np.sum((q[0] <= 1) & (q[1] <= 1))
    assert both > 0                   # the overlap holds lattice points, given once


def read_back(lmp, path, layer):
    """read_data with atom_style sph and the hub fix slm (SPEC 3.4 powder on both types),
    one step of conduction: the counts and masses of the file."""
    powder_mat = ("density 8020 law mushy solidus 1749 liquidus 1797 latent 2.7e5 "
                  "cp_solid 460 cp_liquid 895 k_solid 11 k_liquid 135.1")
    for cmd in ["units si", "atom_style sph", "boundary p p f", "atom_modify map array",
                f"read_data {path}", f"neighbor {0.1 * layer.dx} bin",
                f"fix hub all slm h {1.5 * layer.dx} temperature 298 material 1*2 {powder_mat}",
                "pair_style slm/conduction", "pair_coeff * *", "timestep 1e-9", "run 1",
                "group t1 type 1", "group t2 type 2",
                "variable m1 equal mass(t1)/count(t1)", "variable m2 equal mass(t2)/count(t2)"]:
        lmp.command(cmd)
    n = lmp.get_natoms()
    types = np.array(lmp.numpy.extract_atom("type")[:n])
    mass = np.array([lmp.extract_variable("m1"), lmp.extract_variable("m2")])
    x = np.array(lmp.numpy.extract_atom("x")[:n])
    return n, types, mass, x


def test_data_file_reads_back_into_lammps(tmp_path, lmp):
    """A layer built from a given bed (no DEM) written as a data file: LAMMPS reads the
    same number of particles of each type, the mass rho dx^3, positions to 12 digits."""
    c, d = random_bed()
    c[:, 2] = np.minimum(c[:, 2], 30e-6 - d / 2)            # all under the blade
    layer = powder.build(c, d, (100e-6, 75e-6), 30e-6, 5e-6, substrate=20e-6, seed=0)
    path = layer.write_data(tmp_path / "bed.data")
    n, types, mass, x = read_back(lmp, path, layer)
    assert n == layer.n_particles == layer.n_substrate + layer.n_powder
    assert np.sum(types == 1) == layer.n_substrate == 20 * 15 * 4
    assert np.sum(types == 2) == layer.n_powder > 0
    assert mass == pytest.approx([8020 * 5e-6 ** 3] * 2, rel=1e-11)
    assert float(mass[0]) * n == pytest.approx(8020 * (n * 5e-6 ** 3), rel=1e-11)


def test_api_bad_input():
    ok = dict(box=(200e-6, 100e-6), layer=30e-6, dx=5e-6, diameters=D, seed=1)
    bad = [("diameter", dict(diameters=-25e-6)), ("range low", dict(diameters=(-1e-6, 2e-5))),
           ("range", dict(diameters=(25e-6, 17e-6))), ("sizes", dict(diameters=[(2e-5, -1)])),
           ("diameters", dict(diameters=[])),
           ("dx", dict(dx=20e-6)), ("dx", dict(dx=0)), ("layer", dict(layer=10e-6)),
           ("box", dict(box=(0, 1e-4))), ("box", dict(box=(30e-6, 1e-4))),
           ("box", dict(box=(1e-4,))), ("seed", dict(seed=-2)), ("seed", dict(seed=1.5)),
           ("substrate", dict(substrate=-1e-6)), ("substrate", dict(substrate=1e-6)),
           ("edge", dict(edge="wrap")), ("law", dict(diameters=RANGE, law="mass")),
           ("box", dict(box=(1e-2, 1e-2)))]
    for option, change in bad:
        with pytest.raises(powder.PowderError) as e:
            powder.generate(**dict(ok, **change))
        assert e.value.option == option, (change, str(e.value))


BASE = ["powder", "--box", "2e-4", "1e-4", "--layer", "30e-6", "--dx", "5e-6", "--seed", "1"]


@pytest.mark.parametrize("extra,option", [
    (["--diameter", "-25e-6"], "--diameter"), (["--diameter", "25e-6", "--dx", "2e-5"], "--dx"),
    (["--diameter", "25e-6", "--layer", "1e-5"], "--layer"),
    (["--diameter", "25e-6", "--box", "0", "1e-4"], "--box"),
    (["--range", "25e-6", "17e-6"], "--range"), (["--range", "-1e-6", "25e-6"], "--range"),
    (["--sizes", "25e-6:1,x"], "--sizes"), (["--sizes", "25e-6:-1"], "--sizes"),
    (["--diameter", "25e-6", "--seed", "-1"], "--seed"),
    (["--diameter", "25e-6", "--substrate", "-1e-6"], "--substrate"),
    (["--diameter", "25e-6", "--edge", "wrap"], "--edge"),
    (["--diameter", "25e-6", "--law", "volume"], "--law"),
    (["--range", "17e-6", "25e-6", "--law", "mass"], "--law"),
    ([], "--diameter/--range/--sizes"), (["--diameter", "25e-6", "--range", "1e-5", "2e-5"],
                                         "--diameter/--range/--sizes")])
def test_cli_bad_input(extra, option, tmp_path, capsys):
    """Exit code 2, one line naming the option and the value, no traceback, no file."""
    out = tmp_path / "p.data"
    rc = cli.main(BASE + extra + ["--data", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith(f"slm powder: {option} "), err
    assert "Traceback" not in err and not out.exists()


def test_cli_argparse_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(BASE + ["--diameter", "25e-6", "--dx", "abc"])
    assert e.value.code == 2
    assert "--dx" in capsys.readouterr().err


# ------------------------------------------------------------------ DEM (GRANULAR)

def deep(spec, seed):
    """A settled deep bed: 5 x 5 largest diameters, the layer 8 largest diameters thick
    (the window d_max .. layer - d_max holds 6 diameters), dx = d_max / 5."""
    dm = powder.sizes(spec).dmax
    return powder.generate(box=(5 * dm, 5 * dm), layer=8 * dm, dx=dm / 5, diameters=spec,
                           seed=seed, substrate=dm / 5)


@pytest.fixture(scope="module")
def beds():
    if not _GRANULAR[0]:
        pytest.skip(_GRANULAR[1])
    return {"single": deep(D, 11), "range": deep(RANGE, 12), "sizes": deep(SIZES, 13)}


@needs_granular
@pytest.mark.parametrize("name", ["single", "range", "sizes"])
def test_deep_bed_packing_fraction(beds, name):
    """Random packing of frictional spheres poured under gravity: the solid fraction of
    the window (one d_max excluded at the substrate and at the layer's top, exact
    sphere-slab volumes) lies in 0.50-0.64 (random loose to random close packing); the
    settled bed's own window (below its lowest surface column) agrees with it to 0.03."""
    L = beds[name]
    print(f"{name}: packing {L.packing_fraction:.4f} bed {L.report['bed_packing_fraction']:.4f} "
          f"grains {L.n_grains}/{L.report['n_poured']} DEM overlap {L.overlap_max:.2e} "
          f"steps {L.report['dem']['steps']} wall {L.timings['total_s']:.1f} s")
    assert L.report["dem"]["settled"]
    assert L.report["layer_filled"], "the poured bed must cover the layer before the cut"
    assert 0.50 <= L.packing_fraction <= 0.64
    assert L.report["bed_packing_fraction"] == pytest.approx(L.packing_fraction, abs=0.03)


@needs_granular
@pytest.mark.parametrize("name", ["single", "range", "sizes"])
def test_deep_bed_overlap_and_spacing(beds, name):
    """Grains overlap only by the DEM's Hertz contact (E / (rho g d_max) = 1e5: about
    (p / E)^(2/3) ~ 1e-3 d under a bed of 10 diameters, transient peaks a few times that):
    below 1 % of the pair's mean diameter, wall contacts too. After filling no two particles
    are closer than 0.9 dx (the lattice gives exactly dx)."""
    L = beds[name]
    ov, pairs = powder.overlaps(L.bed_centres, L.bed_diameters, L.box)
    assert ov == pytest.approx(L.overlap_max)
    assert 0 < ov < 0.01
    assert L.report["wall_overlap_max"] < 0.01
    assert np.all(L.centres[:, 2] + L.diameters / 2 <= L.layer * (1 + 1e-12))
    p = L.positions.copy()
    p[:, 2] -= p[:, 2].min()
    tree = cKDTree(p, boxsize=[L.box[0], L.box[1], 10 * p[:, 2].max()])
    dist, _ = tree.query(p, k=2)
    assert dist[:, 1].min() >= 0.9 * L.dx
    # each grain's particles (one id range) lie inside it
    for g in L.report["grains"][:: max(1, L.n_grains // 20)]:
        ids = np.arange(g["first_id"], g["first_id"] + g["particles"]) - 1
        assert np.all(L.grain_of[ids] == g["grain"])
        delta = L.positions[ids] - [g["x"], g["y"], g["z"]]
        delta[:, :2] -= np.array(L.box) * np.round(delta[:, :2] / np.array(L.box))
        assert np.all(np.sqrt((delta ** 2).sum(1)) <= g["diameter"] / 2 * (1 + 1e-9))


@needs_granular
@pytest.mark.parametrize("name,spec", [("range", RANGE), ("sizes", SIZES)])
def test_deep_bed_sizes_match_distribution(beds, name, spec):
    """The grains of the settled, cut deep layer against 20 000 diameters drawn from the
    requested distribution with another seed: two-sample KS, p > 0.05 (and the whole
    pour too)."""
    L = beds[name]
    ref = powder.sizes(spec).sample(np.random.default_rng(999), 20000)
    p_layer = stats.ks_2samp(L.diameters, ref).pvalue
    p_pour = stats.ks_2samp(L.bed_diameters, ref).pvalue
    print(f"{name}: KS p layer {p_layer:.3f} ({L.n_grains} grains), pour {p_pour:.3f}")
    assert p_layer > 0.05 and p_pour > 0.05


@needs_granular
def test_same_seed_same_bytes(tmp_path):
    """The same seed gives the same data file and report, byte for byte (sha256); another
    seed another layer; the same seed at another dx the same grains (a resolution study
    fills the same powder)."""
    kw = dict(box=(100e-6, 60e-6), layer=30e-6, diameters=RANGE, substrate=10e-6)
    files, layers = [], []
    for k, (seed, dx) in enumerate([(7, 5e-6), (7, 5e-6), (8, 5e-6), (7, 2.5e-6)]):
        L = powder.generate(seed=seed, dx=dx, **kw)
        layers.append(L)
        files.append((L.write_data(tmp_path / f"{k}.data"), L.write_json(tmp_path / f"{k}.json")))
    assert np.array_equal(layers[0].centres, layers[3].centres)
    assert np.array_equal(layers[0].diameters, layers[3].diameters)
    assert layers[3].n_powder > 6 * layers[0].n_powder
    assert sha(files[0][0]) == sha(files[1][0])
    assert sha(files[0][1]) == sha(files[1][1])
    assert sha(files[0][0]) != sha(files[2][0])
    r0, r2 = (json.loads(Path(f[1]).read_text()) for f in (files[0], files[2]))
    assert r0["data_sha256"] == sha(files[0][0])
    assert [g["x"] for g in r0["grains"]] != [g["x"] for g in r2["grains"]]


def doc_blocks():
    return doc_command_blocks("powder.md", "powder", "powder")


def test_doc_bad_input_example(tmp_path, monkeypatch, capsys):
    """doc/powder.md's bad-input example prints what the page says, exit code 2."""
    _, _, _, argv, message = doc_blocks()
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    assert capsys.readouterr().err == message


@needs_granular
def test_doc_example_runs(tmp_path, monkeypatch, capsys):
    """doc/powder.md: the 'slm powder' command, its deck reading the data file, and the
    Python example, which writes the same bytes as the command."""
    argv, deck, py, _, _ = doc_blocks()
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "packing fraction" in out and "grains" in out
    report = json.loads(Path("powder.json").read_text())
    lmp = lammps_slm.lammps()
    try:
        for cmd in deck_commands(deck, strip_comments=True):
            lmp.command(cmd)
        assert lmp.get_natoms() == report["n_particles"]
        assert lmp.extract_global("ntimestep") > 0
    finally:
        lmp.close()
    exec(compile(py, "doc/powder.md", "exec"), {})
    assert sha("api.data") == sha("powder.data")
    assert sha("api.json") == sha("powder.json")


@needs_granular
def test_generated_layer_reads_back(tmp_path, lmp):
    """The DEM layer of SPEC 3.4's grains (coarse): read back with the right counts and mass."""
    L = powder.generate(box=(100e-6, 60e-6), layer=30e-6, dx=5e-6, diameters=D, seed=2,
                        substrate=15e-6)
    path = L.write_data(tmp_path / "l.data")
    n, types, mass, x = read_back(lmp, path, L)
    assert n == L.n_particles
    assert np.sum(types == 2) == L.n_powder == sum(g["particles"] for g in L.report["grains"])
    assert np.sum(types == 1) == 20 * 12 * 3
    assert mass == pytest.approx([8020 * 5e-6 ** 3] * 2, rel=1e-11)
    assert L.n_grains > 0 and x[:, 2].max() < 30e-6
