"""Multi-track and multi-layer builds (issue 6 item 3): a powder layer poured onto
existing, uneven material (lammps_slm.powder.generate(floor=...)), the measurements of
the multilayer case on constructed states, and the small example end to end (slow)."""

import hashlib

import numpy as np
import pytest

from lammps_slm import powder
from lammps_slm.cases import powder_multilayer as ml


def _granular():
    ok, why = powder.has_granular()
    if not ok:
        pytest.skip(why)


def _floor(box, dx, depth=3, seed=5):
    """A substrate lattice (depth layers below z = 0) with a resolidified bump: a
    half-ellipsoid of particles off the lattice (random shifts up to 0.3 dx) around the
    middle, as a frozen melt track leaves it."""
    nx, ny = (int(round(L / dx)) for L in box)
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(depth), indexing="ij")
    sub = np.column_stack([(i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx,
                           -(k.ravel() + 0.5) * dx])
    rng = np.random.default_rng(seed)
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(4), indexing="ij")
    p = np.column_stack([(i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx, (k.ravel() + 0.5) * dx])
    inside = (((p[:, 1] - 0.5 * box[1]) / (0.25 * box[1])) ** 2
              + (p[:, 2] / (3.5 * dx)) ** 2) <= 1.0
    bump = p[inside] + rng.uniform(-0.3, 0.3, (int(inside.sum()), 3)) * dx
    return np.vstack([sub, bump])


def test_floor_surface_column_tops():
    dx, box = 5e-6, (40e-6, 30e-6)
    f = _floor(box, dx)
    top = powder.floor_surface(f, box, dx)
    assert top.shape == (6, 8)
    # columns away from the bump: the substrate's top face z = 0
    assert top[0, 0] == pytest.approx(0.0, abs=1e-18)
    assert top.max() > 2 * dx


def test_deposit_bad_input():
    dx, box = 5e-6, (100e-6, 100e-6)
    f = _floor(box, dx)
    with pytest.raises(powder.PowderError) as e:
        powder.generate(box=box, layer=60e-6, dx=dx, diameters=25e-6, seed=1, floor=f,
                        substrate=20e-6)
    assert e.value.option == "substrate"
    with pytest.raises(powder.PowderError) as e:
        powder.generate(box=(101e-6, 100e-6), layer=60e-6, dx=dx, diameters=25e-6, seed=1,
                        floor=f)
    assert e.value.option == "box"
    with pytest.raises(powder.PowderError) as e:      # blade below floor + smallest grain
        powder.generate(box=box, layer=10e-6, dx=dx, diameters=25e-6, seed=1, floor=f)
    assert e.value.option == "layer"
    with pytest.raises(powder.PowderError) as e:
        powder.generate(box=box, layer=60e-6, dx=dx, diameters=25e-6, seed=1,
                        floor=np.empty((0, 3)))
    assert e.value.option == "floor"


def test_read_positions(tmp_path):
    d = tmp_path / "a.data"
    d.write_text("x\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n"
                 "Atoms # sph\n\n1 1 8020 0 0 0.1 0.2 0.3 0 0 0\n2 1 8020 0 0 0.4 0.5 0.6 0 0 0\n\n"
                 "Velocities\n\n1 0 0 0\n2 0 0 0\n")
    assert powder.read_positions(d).tolist() == [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]
    u = tmp_path / "a.dump"
    u.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n"
                 "0 1\n0 1\n0 1\nITEM: ATOMS id type x y z\n1 1 0.1 0.2 0.3\n")
    assert powder.read_positions(u).tolist() == [[0.1, 0.2, 0.3]]


def test_deposit_on_an_uneven_floor(tmp_path):
    """A layer poured on a substrate with a resolidified bump, a spatter droplet and
    material bulged out of the box (0.1 x 0.1 mm, dx = 10 um, 25 um grains, blade at
    60 um): the droplet and the bulge are not floor of the pour: every new particle on the global lattice, at least
    0.9 dx from the floor's particles (criterion of issue 6) and dx from each other,
    every kept grain under the blade, the same seed gives the same bytes, and the data
    file reads into a system holding the floor with read_data add append."""
    _granular()
    dx, box = 10e-6, (100e-6, 100e-6)
    # with a spatter droplet high above and material bulged out of the box at x < 0
    base = _floor(box, dx)
    f = np.vstack([base, [[50e-6, 50e-6, 400e-6]],
                   [[-12e-6, 50e-6, -5e-6], [-12e-6, 60e-6, -5e-6]]])
    lay = powder.generate(box=box, layer=60e-6, dx=dx, diameters=25e-6, seed=3, floor=f,
                          atom_type=2)
    assert lay.n_grains > 0 and lay.report["dem"]["settled"]
    # neither is floor of the pour (the droplet would set the insertion height)
    r = lay.report
    assert r["floor_detached"] == 1 and r["floor_outside_box"] == 2
    assert r["floor_surface"]["max"] < 60e-6
    p = lay.positions
    # the substrate's lattice continued (k of either sign): (p/dx - 1/2) whole numbers
    assert np.allclose(p / dx - 0.5, np.round(p / dx - 0.5), atol=1e-9)
    assert lay.min_spacing_floor >= 0.9 * dx
    assert lay.min_spacing_new >= dx * (1 - 1e-9)
    assert np.all(lay.centres[:, 2] + 0.5 * lay.diameters <= 60e-6 * (1 + 1e-12))
    # the bump's off-lattice particles crowd some lattice points of the grains
    assert lay.n_skipped > 0
    # grains rest on the floor (a DEM overlap with its spheres below 2 % of a diameter)
    assert lay.report["floor_overlap_max"] < 0.02
    a, b = tmp_path / "a.data", tmp_path / "b.data"
    lay.write_data(a)
    powder.generate(box=box, layer=60e-6, dx=dx, diameters=25e-6, seed=3, floor=f,
                    atom_type=2).write_data(b)
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()
    # the floor as a system (the particles inside the box), then the new layer appended
    import lammps_slm
    lmp = lammps_slm.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        for c in ["units si", "atom_style sph", "boundary p p f", "atom_modify map array",
                  f"region box block 0 {box[0]} 0 {box[1]} {-4 * dx} {70e-6}",
                  "create_box 2 box", f"mass * {8020 * dx ** 3}"]:
            lmp.command(c)
        for x, y, z in base:
            lmp.command(f"create_atoms 1 single {float(x)!r} {float(y)!r} {float(z)!r} units box")
        lmp.command(f"read_data {a} add append")
        assert lmp.get_natoms() == len(base) + lay.n_particles
        ids = np.array(lmp.numpy.extract_atom("id")[:lmp.extract_setting("nlocal")])
        typ = np.array(lmp.numpy.extract_atom("type")[:lmp.extract_setting("nlocal")])
        assert ids.max() == len(base) + lay.n_particles
        assert np.all(typ[ids > len(base)] == 2)
    finally:
        lmp.close()


def test_doc_floor_example_runs(tmp_path, monkeypatch, capsys):
    """doc/powder.md, section --floor: the two commands, the deck reading both files
    (every particle once, the new ones after the old ids, of type 3), the Python lines,
    and the command's bytes again from the API with the data file's floor."""
    _granular()
    import re
    import shlex
    from pathlib import Path
    import lammps_slm
    from lammps_slm import cli
    text = (Path(__file__).resolve().parents[1] / "doc" / "powder.md").read_text()
    sec = text[text.index("## A next layer on existing material"):]
    sh = re.search(r"^```sh\n(.*?)^```", sec, re.S | re.M).group(1)
    deck = re.search(r"^```lammps floor\n(.*?)^```", sec, re.S | re.M).group(1)
    py = re.search(r"^```python\n(.*?)^```", sec, re.S | re.M).group(1)
    monkeypatch.chdir(tmp_path)
    for line in sh.strip().splitlines():
        assert cli.main(shlex.split(line)[1:]) == 0
    out = capsys.readouterr().out
    assert "on the floor of layer1.data" in out
    n2 = len(powder.read_positions("layer2.data"))
    n1 = len(powder.read_positions("layer1.data"))
    lmp = lammps_slm.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        for cmd in deck.strip().splitlines():
            lmp.command(cmd)
        assert lmp.get_natoms() == n1 + n2
        nl = lmp.extract_setting("nlocal")
        ids = np.array(lmp.numpy.extract_atom("id")[:nl])
        typ = np.array(lmp.numpy.extract_atom("type")[:nl])
        assert sorted(ids.tolist()) == list(range(1, n1 + n2 + 1))
        assert np.all(typ[ids > n1] == 3) and np.all(typ[ids <= n1] <= 2)
    finally:
        lmp.close()
    exec(compile(py, "doc/powder.md", "exec"), {})
    second = powder.read_positions("second.data")
    assert len(second) > 0
    assert powder.min_spacing(second, (0.1e-3, 0.1e-3)) >= 10e-6 * (1 - 1e-9)
    # the command's bytes from the data file's (rounded) floor, as the page says
    again = powder.generate(box=(0.1e-3, 0.1e-3), layer=60e-6, dx=10e-6, diameters=25e-6,
                            seed=2, floor=powder.read_positions("layer1.data"), atom_type=3)
    again.write_data("again.data")
    assert Path("again.data").read_bytes() == Path("layer2.data").read_bytes()


def test_hatch_bond_and_fusion_on_constructed_states():
    """Two melted bands of half-width 4 dx around y1, y2 = y1 + 6 dx: the union covers
    the hatch in every slice and 2 dx of each slice are melted by both; a gap between
    them (bands of half-width 2 dx) is found. A melted new particle one dx above a
    re-melted old one is fused; 3 dx away it is not."""
    dx = 10e-6
    i, j = np.meshgrid(np.arange(30), np.arange(20), indexing="ij")
    x, y = (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx
    y1, y2 = 4 * dx, 10 * dx
    a = np.abs(y - y1) < 4 * dx
    b = np.abs(y - y2) < 4 * dx
    m = ml.hatch_bond(x, y, a, b, dx, y1, y2, 0.0, 30 * dx)
    assert m["hatch_coverage_min"] == 1.0 and m["hatch_gap_max_dx"] == pytest.approx(1.0)
    assert m["remelted_slices_min"] == 2          # y = 6.5 and 7.5 dx, one column per slice
    m = ml.hatch_bond(x, y, np.abs(y - y1) < 2 * dx, np.abs(y - y2) < 2 * dx, dx, y1, y2,
                      0.0, 30 * dx)
    # melted up to y = 5.5 dx and from 8.5 dx: a gap of 3 dx
    assert m["hatch_coverage_min"] < 1.0 and m["remelted_by_track2"] == 0
    assert m["hatch_gap_max_dx"] == pytest.approx(3.0)
    pos = np.array([[5e-6, 5e-6, 0.0], [5e-6, 5e-6, dx], [50e-6, 5e-6, 0.0], [50e-6, 5e-6, 3 * dx]])
    new = np.array([False, True, False, True])
    f = ml.fusion(pos, new, np.ones(4, bool), ~new, dx, 0.0, 60e-6)
    assert f["fused_particles"] == 1 and f["fused_slices"] == 1 and f["fused_slices_of"] == 6


@pytest.mark.slow
@pytest.mark.mpi
def test_powder_multilayer_example(tmp_path):
    """The example on 1 rank (dx = 10 um): two tracks over layer 1, a second layer
    poured on the resolidified surface, a track over it. Energy closes to 1 % of the
    laser energy over the whole sequence (the hub's reference moved by the new layer's
    enthalpy: dH is continuous across the deposit), no particle lost, both tracks
    continuous and bonded across the hatch (track 2 re-melted track 1's material in
    every slice), layer-2 powder melted and fused to layer-1 material that re-melted,
    in every slice of the track, no overlap after the deposit. Runs lmp subprocesses on
    1 rank."""
    _granular()
    res = ml.run(resolution="ci", np_ranks=1, outdir=tmp_path, plot=True)
    m, c = res["metrics"], res["criteria"]
    assert m["energy_residual_rel"] <= 0.01
    # the deposit is not a source: dH before and after adding the layer agree to round-off
    assert m["dH_jump_at_deposit_rel"] <= 1e-9
    assert m["lost_particles_stage1"] == 0 and m["lost_particles_stage2"] == 0
    assert m["particles_stage2"] == m["particles_stage1"] + m["particles_layer2"]
    assert m["track1_gaps"] == 0 and m["track2_gaps"] == 0
    # the melted regions overlap: track 2 re-melted track 1's material in every slice
    assert m["remelted_slices_min"] >= 1
    assert m["powder2_melted_fraction"] > 0
    assert m["fused_slices"] == m["fused_slices_of"] > 0
    assert m["layer2_min_spacing_new_dx"] >= 0.9 and m["layer2_min_spacing_to_layer1_dx"] >= 0.9
    assert all(v["passed"] for v in c.values())
    assert (tmp_path / "multilayer_section.png").stat().st_size > 10_000


@pytest.mark.parametrize("extra, option", [
    (["--type", "3"], "--type"),                                  # --type needs --floor
    (["--floor", "FLOOR", "--substrate", "20e-6"], "--substrate"),
    (["--floor", "MISSING.data"], "--floor"),
])
def test_cli_floor_bad_input(extra, option, tmp_path, capsys):
    """slm powder --floor/--type: bad input names the option, exit code 2 (no DEM)."""
    from lammps_slm import cli
    f = tmp_path / "floor.data"
    f.write_text("x\n\n1 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n"
                 "Atoms # sph\n\n1 1 8020 0 0 5e-6 5e-6 -5e-6\n")
    extra = [str(f) if e == "FLOOR" else str(tmp_path / e) if e.endswith(".data") else e
             for e in extra]
    argv = ["powder", "--box", "1e-4", "1e-4", "--layer", "60e-6", "--dx", "1e-5",
            "--diameter", "25e-6", "--data", str(tmp_path / "o.data")] + extra
    assert cli.main(argv) == 2
    assert capsys.readouterr().err.startswith(f"slm powder: {option} ")
