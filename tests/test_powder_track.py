"""Laser track over a powder layer (SPEC 3.4, issue 6): the melt-track measurement on
a constructed track, and the coarse variant's physical invariants."""

import re
from pathlib import Path

import numpy as np
import pytest

from lammps_slm.cases import powder_track


def _lattice_frame(nx, ny, nz, dx):
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    x, y, z = ((a.ravel() + 0.5) * dx for a in (i, j, k))
    z = z - 4 * dx                       # four substrate layers below z = 0 ...
    typ = np.where(z > 0, 2, 1)          # ... and the powder above
    ids = np.arange(1, x.size + 1)
    return {"id": ids.astype(float), "type": typ.astype(float), "x": x, "y": y, "z": z}


def test_track_metrics_of_a_constructed_track():
    """A band |y - yc| < W/2 melted down to 2 dx below the substrate's top: width W,
    depth 2 dx, every slice continuous; cutting the band leaves gaps."""
    dx, nx, ny, nz = 5e-6, 100, 32, 6
    f = _lattice_frame(nx, ny, nz, dx)
    yc, W = 0.5 * ny * dx, 12 * dx
    band = (np.abs(f["y"] - yc) < 0.5 * W) & (f["z"] > -2 * dx)
    peak = np.where(band, 1.0, 0.2)
    ids = f["id"].astype(np.int64)
    x_beam = nx * dx
    m, _ = powder_track.track_metrics(f, ids, peak, dx, x_beam, yc, x0=0.0, r_laser=30e-6)
    # particles of the band sit at the lattice sites inside it: 12 columns, extent 12 dx
    assert m["track_width_mean_um"] == pytest.approx(W * 1e6, rel=1e-12)
    assert m["track_width_std_um"] == pytest.approx(0.0, abs=1e-9)
    assert m["melt_depth_mean_um"] == pytest.approx(2 * dx * 1e6, rel=1e-12)
    assert m["track_gaps"] == 0
    assert m["slices"] == int(round((x_beam - 4 * 30e-6) / powder_track.BIN))
    # all powder in the beam's swath (|y - yc| <= r_L = 6 dx) is inside the band
    assert m["powder_melted_fraction_in_beam_swath"] == pytest.approx(1.0)
    assert m["powder_melted_fraction"] == pytest.approx(12 / 32)
    # the band widths: 12 columns of the top layer melted, in every slice
    for k in ("track_band_width", "substrate_band_width"):
        assert m[k + "_mean_um"] == pytest.approx(W * 1e6, rel=1e-12)
        assert m[k + "_std_um"] == pytest.approx(0.0, abs=1e-9)
    assert m["band_saturated"] == 0
    # a melted particle on top at each side of the box (spatter that landed) stretches
    # the extent to the box's width; one particle cannot turn a column of the band
    sides = (np.abs(f["y"] - dx / 2) < 1e-12) | (np.abs(f["y"] - (ny - 0.5) * dx) < 1e-12)
    stray = band | (sides & (np.abs(f["x"] - 50.5 * dx) < 1e-12) & (f["z"] > dx))
    ms, _ = powder_track.track_metrics(f, ids, np.where(stray, 1.0, 0.2), dx, x_beam, yc,
                                       x0=0.0, r_laser=30e-6)
    assert ms["track_width_mean_um"] > m["track_width_mean_um"]
    assert ms["track_band_width_mean_um"] == pytest.approx(W * 1e6, rel=1e-12)
    # the melt pushed away from the axis down to solid that never melted: those
    # columns leave the band (4 of the 12, over the whole track)
    hole = (np.abs(f["y"] - yc) < 2 * dx) & (f["z"] > -2 * dx)
    keep = ~hole
    fh = {k: v[keep] for k, v in f.items()}
    mh, _ = powder_track.track_metrics(fh, ids[keep], np.where(band, 1.0, 0.2)[keep], dx,
                                       x_beam, yc, x0=0.0, r_laser=30e-6)
    assert mh["substrate_band_width_mean_um"] == pytest.approx((W - 4 * dx) * 1e6, rel=1e-12)
    # the centre line's height: the top layer (1.5 dx above z = 0) everywhere, then the
    # hole's floor (-2.5 dx) in 4 of the 6 columns within r_L/2 = 3 dx of the axis
    for mm, h in ((m, 1.5 * dx), (mh, -2.5 * dx)):
        assert mm["track_height_mean_um"] == pytest.approx(h * 1e6, rel=1e-12)
        assert mm["track_height_min_um"] == pytest.approx(h * 1e6, rel=1e-12)
        assert mm["track_height_std_um"] == pytest.approx(0.0, abs=1e-9)
        assert mm["plate_exposed_columns"] == 0
    # everything melted: the band is the box's width, and saturated in every slice
    mf, _ = powder_track.track_metrics(f, ids, np.ones(len(ids)), dx, x_beam, yc, x0=0.0,
                                       r_laser=30e-6)
    assert mf["track_band_width_mean_um"] == pytest.approx(ny * dx * 1e6, rel=1e-12)
    assert mf["band_saturated"] == 2 * mf["slices"]
    # a 30 um stretch not melted: three 10 um slices without melted substrate
    cut = (f["x"] > 200e-6) & (f["x"] < 230e-6)
    m2, _ = powder_track.track_metrics(f, ids, np.where(band & ~cut, 1.0, 0.0), dx, x_beam, yc,
                                       x0=0.0, r_laser=30e-6)
    assert m2["track_gaps"] == 3


def test_track_height_finds_the_bare_build_plate():
    """The melt carried off everything above the build plate (the bottom layer, type 3)
    in the 4 centre columns |y - yc| < 2 dx along the whole track: 4 bare columns per dx
    of x in every slice, and the median height of the 6 centre columns is the plate's
    top; one spatter particle above the axis leaves the median where it is."""
    dx, nx, ny, nz = 5e-6, 100, 32, 6
    f = _lattice_frame(nx, ny, nz, dx)
    f["type"] = np.where(f["z"] < -3 * dx, powder_track.PLATE_TYPE, f["type"])
    yc = 0.5 * ny * dx
    keep = ~((np.abs(f["y"] - yc) < 2 * dx) & (f["z"] > -3 * dx))
    f = {k: v[keep] for k, v in f.items()}
    ids = f["id"].astype(np.int64)
    peak = np.zeros(len(ids))
    m, _ = powder_track.track_metrics(f, ids, peak, dx, nx * dx, yc, x0=0.0, r_laser=30e-6)
    assert m["plate_exposed_columns"] == 4 * 2 * m["slices"]     # 2 columns of x per slice
    assert m["track_height_mean_um"] == pytest.approx(-3.5 * dx * 1e6, rel=1e-12)
    # a spatter particle high above one bare column: the slice's median stays on the
    # plate (7 of its 12 centre columns are still bare), the column no longer counts
    fs = {k: np.r_[v, v[:1]] for k, v in f.items()}
    fs["id"][-1], fs["type"][-1] = f["id"].max() + 1, 2
    fs["x"][-1], fs["y"][-1], fs["z"][-1] = 50.5 * dx, yc + 0.5 * dx, 20 * dx
    ms, _ = powder_track.track_metrics(fs, np.sort(fs["id"].astype(np.int64)),
                                       np.zeros(len(fs["id"])), dx, nx * dx, yc, x0=0.0,
                                       r_laser=30e-6)
    assert ms["track_height_mean_um"] == pytest.approx(m["track_height_mean_um"], rel=1e-12)
    assert ms["plate_exposed_columns"] == m["plate_exposed_columns"] - 1


def test_extent_parts_of_a_constructed_track():
    """The substrate melt extent taken apart: a band melted down to 2 dx below the
    top is one cluster, W wide in depth layers 0 and 1 and in its 2-98 % width;
    a detached melted particle at the side is stray and leaves the core alone; the
    top layer lifted above z = 0 counts as raised."""
    dx, nx, ny, nz = 5e-6, 100, 32, 6
    f = _lattice_frame(nx, ny, nz, dx)
    yc, W = 0.5 * ny * dx, 12 * dx
    ids = f["id"].astype(np.int64)
    sub = f["type"] == 1
    band = (np.abs(f["y"] - yc) < 0.5 * W) & (f["z"] > -2 * dx)
    kw = dict(x0=0.0, r_laser=30e-6)
    p = powder_track.extent_parts(f, ids, np.where(band, 1.0, 0.0), dx, nx * dx, **kw)
    for k in ("core", "q", "layer_0", "layer_1"):
        assert p[k] == pytest.approx(W, rel=1e-12), k
    assert p["layer_2"] == 0.0 and p["raised"] == 0.0 and p["stray"] == 0.0
    assert p["clusters"] == 1
    m, _ = powder_track.track_metrics(f, ids, np.where(band, 1.0, 0.0), dx, nx * dx, yc, **kw)
    side = sub & (np.abs(f["y"] - dx / 2) < 1e-12) & (np.abs(f["x"] - 50.5 * dx) < 1e-12) & \
        (np.abs(f["z"] + 0.5 * dx) < 1e-12)
    assert side.sum() == 1
    ps = powder_track.extent_parts(f, ids, np.where(band | side, 1.0, 0.0), dx, nx * dx, **kw)
    assert ps["core"] == pytest.approx(W, rel=1e-12)
    assert ps["stray"] == pytest.approx(1.0 / m["slices"], rel=1e-12)
    assert ps["clusters"] == 2
    # the band's top substrate layer lifted by 2 dx: raised, and gone from layer 0
    lift = dict(f, z=np.where(band & sub & (f["z"] > -dx), f["z"] + 2 * dx, f["z"]))
    pl = powder_track.extent_parts(lift, ids, np.where(band, 1.0, 0.0), dx, nx * dx, **kw)
    assert pl["raised"] == pytest.approx(W, rel=1e-12)
    assert pl["layer_0"] == 0.0 and pl["layer_1"] == pytest.approx(W, rel=1e-12)


def _write_run(d, f, melted, t):
    """A finished powder-track run for bench/powder_seeds.py: melt record and snapshot."""
    d.mkdir()
    n = len(f["id"])
    head = "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n%d\nITEM: BOX BOUNDS pp pp pp\n" \
        "0 1\n0 1\n0 1\n" % n
    rows = "\n".join(f"{int(i)} {float(m):.1f}" for i, m in zip(f["id"], melted))
    (d / "track.dump.melt").write_text(head.format(0) + "ITEM: ATOMS id f_hub[3]\n" + rows + "\n")
    rows = "\n".join(f"{int(i)} {int(ty)} {x:.17g} {y:.17g} {z:.17g}"
                      for i, ty, x, y, z in zip(f["id"], f["type"], f["x"], f["y"], f["z"]))
    (d / "track.dump.700us").write_text(f"ITEM: TIME\n{t:.17g}\n" + head.format(100) +
                                        "ITEM: ATOMS id type x y z\n" + rows + "\n")


def test_powder_seeds_tabulates_finished_runs(tmp_path):
    """bench/powder_seeds.py --analyse-only on constructed runs: two seeds per powder
    whose melted bands are 10 and 11 dx (uniform) and 12 and 13 dx (17-25 um) wide:
    the pool's extent differs by -2 dx = -10 um with a standard error of 0.5 dx."""
    import json
    import subprocess
    import sys
    dx, nx, ny, nz = 5e-6, 100, 32, 6
    f = _lattice_frame(nx, ny, nz, dx)
    t = nx * dx / powder_track.SPEED    # the beam at the end of the box
    keys = ["track_width_mean_um", "track_band_width_mean_um", "substrate_melt_width_mean_um",
            "substrate_band_width_mean_um", "melt_depth_mean_um", "powder_melted_fraction"]
    for tag, kind, cols in (("ci_s1", "uniform", 10), ("ci_s2", "uniform", 11),
                            ("ci_range_s1", "range", 12), ("ci_range_s2", "range", 13)):
        band = (f["y"] < cols * dx) & (f["z"] > -2 * dx)
        _write_run(tmp_path / tag, f, band, t)
        m = dict({k: float(cols) for k in keys}, powder=kind, dx=dx)
        (tmp_path / f"{tag}.json").write_text(json.dumps({"metrics": m}))
    script = Path(__file__).resolve().parents[1] / "bench" / "powder_seeds.py"
    r = subprocess.run([sys.executable, str(script), "--analyse-only", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    row = [l for l in r.stdout.splitlines() if l.startswith("| extent of the connected pool")]
    assert row == ["| extent of the connected pool | 52.50 +- 2.50 | 62.50 +- 2.50 | "
                   "-10.00 +- 3.54 | -2.8 |"], r.stdout


def test_peak_liquid_fraction(tmp_path):
    """The melt record's peak is the largest f_L per particle over all frames."""
    frames = [(0, [0.0, 0.1, 0.0]), (50, [0.7, 0.2, 0.0]), (100, [0.3, 0.1, 0.4])]
    text = []
    for step, fl in frames:
        text += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", "3",
                 "ITEM: BOX BOUNDS pp pp pp", "0 1", "0 1", "0 1", "ITEM: ATOMS id f_hub[3]"]
        text += [f"{i} {v}" for i, v in zip((3, 1, 2), fl)]    # unsorted ids
    p = tmp_path / "m.dump"
    p.write_text("\n".join(text) + "\n")
    ids, peak, n0 = powder_track.peak_liquid_fraction(p)
    assert list(ids) == [1, 2, 3] and n0 == 3
    assert list(peak) == [0.2, 0.4, 0.7]


@pytest.mark.mpi
@pytest.mark.verification
@pytest.mark.parametrize("resolution", ["ci", pytest.param("ci_range", marks=pytest.mark.slow)])
def test_powder_track_coarse(tmp_path, resolution):
    """The CI variants (dx = 10 um, uniform grains; 8 um, 17-25 um grains, slow tier) on 2 ranks: energy closes to 1 % of the laser energy,
    no particle lost, powder melts, and the track is continuous along the scan."""
    from lammps_slm import powder
    ok, why = powder.has_granular()    # (flag, reason): a tuple is always true
    if not ok:
        pytest.skip(why)
    res = powder_track.run(resolution=resolution, np_ranks=2, outdir=tmp_path, plot=True)
    m = res["metrics"]
    # the run ends on the first step at or after 0.7 ms (the time step is below 1 us)
    assert 0.7e-3 * (1 - 1e-12) <= m["t_end_s"] < 0.7e-3 + 1e-6
    assert m["energy_residual_rel"] <= 0.01
    assert m["lost_particles"] == 0
    assert m["powder_melted_fraction"] > 0.0
    assert m["slices"] > 0 and m["track_gaps"] == 0
    for us in powder_track.SNAPSHOTS_US:
        assert Path(res["files"][f"field_{us}us"]).stat().st_size > 10_000


def test_read_history_supersedes_a_killed_runs_rows(tmp_path):
    """Rows at 0-4 of a run killed after its restart at t = 2, then the continuation's
    rows at 2-5 (and a second continuation from t = 4): the continuations' rows replace
    the killed runs' from their restart times on."""
    from lammps_slm.run import continuation, read_history
    rows = [(t, 10 * t) for t in (0, 1, 2, 3, 4)] + [(t, 10 * t + 1) for t in (2, 3, 4, 5)] \
        + [(t, 10 * t + 2) for t in (4, 5, 6)]
    p = tmp_path / "h.hist"
    p.write_text("# time value\n" + "".join(f"{t} {v}\n" for t, v in rows) + "# time value\n")
    h = read_history(p)
    assert h[:, 0].tolist() == [0, 1, 2, 3, 4, 5, 6]
    assert h[:, 1].tolist() == [0, 10, 21, 31, 42, 52, 62]
    with pytest.raises(FileNotFoundError, match="restart=latest"):
        continuation(tmp_path, "x", "log.x", {"restart": "latest"})
    assert continuation(tmp_path, "x", "log.x", {"dx": 1}) == {"dx": 1}


def test_restart_latest_skips_a_half_written_file(tmp_path):
    """A run killed while writing a restart file leaves the newest file half written:
    restart=latest then continues from the other one, and fails, naming both, if
    neither reads."""
    import os
    from lammps_slm.run import LammpsError, continuation, run_deck
    deck = tmp_path / "in.r"
    deck.write_text("units si\natom_style sph\nregion b block 0 4 0 4 0 4\n"
                    "create_box 1 b\nlattice sc 1.0\ncreate_atoms 1 box\nmass 1 1.0\n"
                    "restart 1 x.restart.a x.restart.b\nrun 2\n")
    run_deck(deck, cwd=tmp_path)
    a, b = tmp_path / "x.restart.a", tmp_path / "x.restart.b"
    os.utime(a, (1e9, 1e9))       # .b the newer, as after an even number of writes
    assert continuation(tmp_path, "x", "log.x", {"restart": "latest"})["restart"] == "x.restart.b"
    b.write_bytes(b.read_bytes()[: b.stat().st_size // 2])
    assert continuation(tmp_path, "x", "log.x", {"restart": "latest"})["restart"] == "x.restart.a"
    a.write_bytes(a.read_bytes()[:100])
    with pytest.raises(LammpsError) as err:
        continuation(tmp_path, "x", "log.x", {"restart": "latest"})
    assert all(f"x.restart.{k} does not read (ERROR: " in str(err.value) for k in "ab")


@pytest.mark.mpi
def test_powder_track_continues_from_a_killed_run(tmp_path):
    """A long run in pieces: the CI variant to 40 us on 2 ranks with restart files every
    60 steps (.a at step 60, .b at 120), its whole output copied as if it had been
    killed after the end, and continued with restart=latest (the newer, .b). The
    continuation's appended history supersedes the rows after step 120, so the
    history read back, the 40 us snapshot and the metrics are the uninterrupted run's
    to round-off; the continuation runs only the steps after 120. The same for a piece
    that the deck's walltime stopped."""
    import os
    import shutil
    from lammps_slm import powder
    from lammps_slm.run import read_dump, read_history
    ok, why = powder.has_granular()    # (flag, reason): a tuple is always true
    if not ok:
        pytest.skip(why)
    a, b = tmp_path / "a", tmp_path / "b"
    ra = powder_track.run(resolution="ci", np_ranks=2, outdir=a, plot=False, tend=40e-6,
                          restartevery=60)
    assert (a / "track.dump.restart.b").is_file()
    shutil.copytree(a, b)
    os.utime(b / "track.dump.restart.a", (1e9, 1e9))    # .b (step 120) is the newer
    rb = powder_track.run(resolution="ci", np_ranks=2, outdir=b, plot=False, tend=40e-6,
                          restart="latest")
    assert (b / "log.track.1").read_text() == (a / "log.track").read_text()
    ha, hb = read_history(a / "track.dump.hist"), read_history(b / "track.dump.hist")
    assert len(np.loadtxt(b / "track.dump.hist")) > len(hb) == len(ha)
    assert np.all(np.diff(hb[:, 0]) > 0)
    scale = np.abs(ha).max(axis=0) + 1e-300
    scale[9] = scale[6]    # the energy residual: round-off of the deposited energy
    assert np.all(np.abs(hb - ha) <= 1e-9 * scale)
    sa = read_dump(a / "track.dump.40us")[-1][1]
    sb = read_dump(b / "track.dump.40us")[-1][1]
    assert sa["time"] == pytest.approx(sb["time"], rel=1e-15)
    for c in ("x", "y", "z"):
        assert np.max(np.abs(sa[c] - sb[c])) <= 1e-12 * 0.5e-3
    assert np.max(np.abs(sa["f_hub[2]"] - sb["f_hub[2]"])) <= 1e-10 * np.max(sa["f_hub[2]"])
    ma, mb = ra["metrics"], rb["metrics"]
    assert mb["steps"] == ma["steps"]
    for k in ("t_end_s", "powder_melted_fraction", "laser_energy_J", "Tmax_peak_K"):
        assert mb[k] == pytest.approx(ma[k], rel=1e-9), k
    # slm verify --measure on the continued folder runs nothing and reports what the
    # continuation reported, but for its wall time (None: measured from the files only)
    import json
    from lammps_slm import cli
    js = tmp_path / "b.json"
    cli.main(["verify", "powder_track", "--measure", "--out", str(b), "--json", str(js),
              "--var", "restart=latest"])
    mm = json.loads(js.read_text())["metrics"]
    assert mm["wall_time_s"] is None
    assert {k: v for k, v in mm.items() if k != "wall_time_s"} == \
        {k: v for k, v in json.loads(json.dumps(mb)).items() if k != "wall_time_s"}

    # a piece stopped by the deck's walltime (1 s of the runs, a fraction of the CI run to
    # 0.7 ms on any machine) writes .restart.c and a snapshot at its time t_s; continued
    # from it (restart=latest: the only file) for 3 us, it is the uninterrupted run to
    # that time (a short span: runs whose round-off differs part at the first discrete
    # event, a particle crossing the top of a laser column, about 39 us into this case)
    c, r = tmp_path / "c", tmp_path / "r"
    rc = powder_track.run(resolution="ci", np_ranks=2, outdir=c, plot=False, walltime="00:00:01")
    assert (c / "track.dump.restart.c").is_file() and "walltime 00:00:01 reached" in \
        (c / "log.track").read_text()
    t_s = rc["metrics"]["t_end_s"]
    assert rc["metrics"]["steps"] > 0 and 0 < t_s < 0.7e-3
    t2 = t_s + 3e-6
    rc = powder_track.run(resolution="ci", np_ranks=2, outdir=c, plot=False, tend=t2,
                          restart="latest")
    rr = powder_track.run(resolution="ci", np_ranks=2, outdir=r, plot=False, tend=t2)
    hc, hr = read_history(c / "track.dump.hist"), read_history(r / "track.dump.hist")
    sc_ = np.abs(hr).max(axis=0) + 1e-300
    sc_[9] = sc_[6]
    assert hc.shape == hr.shape and np.all(np.abs(hc - hr) <= 1e-9 * sc_)
    snap = f"track.dump.{round(t2 * 1e6)}us"
    fc, fr_ = read_dump(c / snap)[-1][1], read_dump(r / snap)[-1][1]
    assert np.max(np.abs(fc["f_hub[2]"] - fr_["f_hub[2]"])) <= 1e-10 * np.max(fr_["f_hub[2]"])
    assert rc["metrics"]["steps"] == rr["metrics"]["steps"]


def test_powder_track_does_not_depend_on_the_skin(tmp_path):
    """The deck's `skin` (neighbour skin, in dx) changes which pairs the lists hold
    beyond the kernel's support and which of a pair's two periodic images a list
    holds, never the physics: the CI variant to 20 us on 1 rank with skins 0.1 and
    0.6 dx (the melt has started; 58 steps) gives the same history to the print's
    precision (1e-10) and the same particles to 1e-11 (the sums' order: round-off,
    1e-15). Before the image distance of pair slm/conduction was bounded below by the
    pair's distance, lattice pairs exactly at the support (kept or not by the
    round-off of a periodic image) exchanged heat through their images, and the
    temperatures differed by 7e-8. Later the runs part, as any two whose round-off
    differs do, once a particle crosses a discrete test (the top of a laser column)."""
    from lammps_slm import powder
    from lammps_slm.run import read_dump, read_history
    ok, why = powder.has_granular()
    if not ok:
        pytest.skip(why)
    skins = (0.1, 0.6)
    for s in skins:
        powder_track.run(resolution="ci", np_ranks=1, outdir=tmp_path / f"s{s}", plot=False,
                         tend=20e-6, skin=s)
    builds = [int(re.findall(r"Neighbor list builds = (\d+)",
                             (tmp_path / f"s{s}" / "log.track").read_text())[-1]) for s in skins]
    assert builds[1] < builds[0]    # the skins did differ
    ha, hb = (read_history(tmp_path / f"s{s}" / "track.dump.hist") for s in skins)
    assert ha.shape == hb.shape and ha[-1, 2] > 0.0    # liquid
    scale = np.abs(ha).max(axis=0) + 1e-300
    scale[9] = scale[6]    # the energy residual: round-off of the deposited energy
    assert np.all(np.abs(hb - ha) <= 1e-9 * scale)
    sa, sb = (read_dump(tmp_path / f"s{s}" / "track.dump.20us")[-1][1] for s in skins)
    ia, ib = np.argsort(sa["id"]), np.argsort(sb["id"])
    for c in ("x", "y", "z"):
        assert np.max(np.abs(sa[c][ia] - sb[c][ib])) <= 1e-11 * 10e-6, c
    T = sa["f_hub[2]"][ia]
    assert np.max(np.abs(T - sb["f_hub[2]"][ib])) <= 1e-11 * T.max()


def test_verify_measure_of_a_folder_without_a_run(tmp_path, capsys):
    """--measure on a folder that holds no run's files names what is missing."""
    from lammps_slm import cli
    assert cli.main(["verify", "spot_melting", "--measure", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path} holds no output of a run of this case" in err and "spot.dump.hist" in err
    (tmp_path / "powder.json").write_text('{"input": {"dx": 1e-5, "seed": 1, "sizes": {"kind": "single"}}}')
    assert cli.main(["verify", "powder_track", "--measure", "--out", str(tmp_path)]) == 2
    assert "holds no output" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["verify", "stefan", "--var", "dx=0.1"], "--var is not supported by this case"),
    (["verify", "spot_melting", "--var", "deposit"], "--var 'deposit': expected NAME=VALUE"),
    (["verify", "powder_track", "--var", "=5"], "--var '=5': expected NAME=VALUE"),
    (["verify", "powder_track", "--resolution", "fine"],
     "unknown resolution 'fine' (this case has ci, ci_range, medium, medium_range, paper"),
    (["verify", "stefan", "--measure", "--out", "."],
     "--measure is not supported by this case (cases that can measure a folder: "),
    (["verify", "powder_track", "--measure"], "--out must name the folder of a run (got None)"),
    (["verify", "spot_melting", "--measure", "--out", "no/such/dir"],
     "--out must name the folder of a run (got 'no/such/dir')"),
])
def test_verify_var_bad_input(argv, message, capsys):
    """slm verify refuses a --var it cannot pass to a deck, or a resolution the case does
    not have, before running anything; the error lists the case's resolutions. --measure
    only for the cases that can measure a folder, and only with --out naming one."""
    from lammps_slm import cli
    assert cli.main(argv) == 2
    assert message in capsys.readouterr().err


def test_drop_stats_of_a_constructed_snapshot():
    """A solid slab with a liquid pool on it (compressed 1 %) and a detached drop of
    8 particles (compressed 10 %, moving at 5 m/s) 5 dx above: one drop, its 8
    particles, their compression and speed; the pool's."""
    dx = 5e-6
    g = np.arange(10) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    slab = [np.c_[X.ravel(), Y.ravel(), np.full(X.size, z)] for z in (-2 * dx, -dx)]
    pool = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)]) * dx
    drop = cube + np.array([4 * dx, 4 * dx, 5 * dx])
    pts = np.vstack(slab + [pool, drop])
    n_s, n_p, n_d = 2 * X.size, X.size, len(drop)
    T = np.full(len(pts), 2000.0)
    ref = 8020 * (1 - 1.06e-5 * (2000 - 298))
    rho = np.r_[np.full(n_s, ref), np.full(n_p, 1.01 * ref), np.full(n_d, 1.1 * ref)]
    fl = np.r_[np.zeros(n_s), np.ones(n_p + n_d)]
    vx = np.r_[np.zeros(n_s + n_p), np.full(n_d, 3.0)]
    vz = np.r_[np.zeros(n_s + n_p), np.full(n_d, 4.0)]
    frame = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2], "c_rho": rho, "f_hub[2]": T,
             "f_hub[3]": fl, "vx": vx, "vy": np.zeros(len(pts)), "vz": vz}
    s = powder_track.drop_stats(frame, dx)
    assert s["drops"] == 1 and s["drop_particles"] == n_d and s["pool_particles"] == n_p
    assert abs(s["drop_compression_median"] - 0.1) < 1e-12
    assert abs(s["drop_speed_max"] - 5.0) < 1e-12
    assert abs(s["pool_compression_max"] - 0.01) < 1e-12 and s["pool_speed_max"] == 0.0


def test_pool_flow_of_a_constructed_snapshot():
    """A pool layer on a solid slab moving at 1 m/s along x, with vy = +-0.2 m/s
    alternating in x: in cubes of 2 dx the mean velocity is the 1 m/s and every
    particle deviates from it by 0.2 m/s; the detached drop above (5 m/s) is not
    the pool's."""
    dx = 5e-6
    g = (np.arange(10) + 0.5) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    slab = [np.c_[X.ravel(), Y.ravel(), np.full(X.size, z)] for z in (-1.5 * dx, -0.5 * dx)]
    pool = np.c_[X.ravel(), Y.ravel(), np.full(X.size, 0.5 * dx)]
    drop = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)]) * dx + 6 * dx
    pts = np.vstack(slab + [pool, drop])
    n_s, n_p, n_d = 2 * X.size, X.size, len(drop)
    wiggle = 0.2 * (-1.0) ** np.arange(10)[:, None].repeat(10, axis=1).ravel()
    frame = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2],
             "f_hub[3]": np.r_[np.zeros(n_s), np.ones(n_p + n_d)],
             "vx": np.r_[np.zeros(n_s), np.ones(n_p), np.full(n_d, 5.0)],
             "vy": np.r_[np.zeros(n_s), wiggle, np.zeros(n_d)], "vz": np.zeros(len(pts))}
    f = powder_track.pool_flow(frame, dx, cell=2 * dx, min_count=4)
    assert f["cells"] == 25
    for q in ("median", "p90"):
        assert abs(f[f"coherent_{q}"] - 1.0) < 1e-12
        assert abs(f[f"fluctuation_{q}"] - 0.2) < 1e-12


def test_surface_profile_of_a_constructed_snapshot():
    """A slab of three layers whose top layer is at T = 2000 K + G x and the layers
    below colder, with a cold particle in a column off the centre line sitting higher:
    the profile takes each column's top particle on the centre line, so its T is the
    top layer's, z the top's and |dT/dx| = G."""
    dx, G = 2e-6, 5e7
    g = (np.arange(100) + 0.5) * dx
    X, Y = np.meshgrid(g, (np.arange(20) + 0.5) * dx, indexing="ij")
    layers = [np.c_[X.ravel(), Y.ravel(), np.full(X.size, z)] for z in (-2 * dx, -dx, 0.0)]
    off = np.array([[50.5 * dx, 0.5 * dx, 3 * dx]])    # |y - yc| > the half width
    pts = np.vstack(layers + [off])
    T = np.r_[np.full(2 * X.size, 300.0), 2000.0 + G * X.ravel(), 300.0]
    frame = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2], "f_hub[2]": T}
    xr, tb, zb, grad = powder_track.surface_profile(frame, dx, x_beam=100e-6, yc=20e-6,
                                                    behind=50e-6, ahead=50e-6)
    assert len(xr) == 20 and np.all(zb == 0.0)
    assert np.allclose(tb, 2000.0 + G * (xr + 100e-6), rtol=0, atol=1e-6)
    assert np.allclose(grad, G, rtol=1e-9)


def test_pool_drift_separates_the_surface_from_the_bulk():
    """A liquid block behind the beam whose top layer moves backwards at 0.2 m/s and
    whose lower layers move forwards at 0.7 m/s, beside solid that rests: each 20 um bin
    holds the block's particles within 15 um of the axis, with the surface's, the
    bulk's and the weighted mean vx; a bin without liquid is left out."""
    dx, nx, ny, nz = 5e-6, 100, 32, 6
    f = _lattice_frame(nx, ny, nz, dx)
    yc, x_beam = 0.5 * ny * dx, 300e-6
    liq = (f["x"] > x_beam - 100e-6) & (f["x"] < x_beam)
    topz = f["z"].max()
    f["f_hub[3]"] = np.where(liq, 1.0, 0.0)
    f["vx"] = np.where(liq, np.where(f["z"] == topz, -0.2, 0.7), 0.0)
    rows = powder_track.pool_drift(f, dx, x_beam, yc)
    assert [round(r[0] * 1e6) for r in rows] == [-100, -80, -60, -40, -20]
    for u, n, v, vt, vb in rows:
        assert n == 4 * 6 * nz                # 4 x columns, 6 y columns (|y - yc| < 3 dx)
        assert vt == pytest.approx(-0.2) and vb == pytest.approx(0.7)
        assert v == pytest.approx((-0.2 + 0.7 * (nz - 1)) / nz)
    # the bulk over the 100 um behind the beam: 0.7 m/s; a frame without velocities
    d = powder_track.drift_metrics(f, dx, x_beam, yc)
    assert d["melt_bulk_vx_min_m_s"] == pytest.approx(0.7)
    assert d["melt_bulk_vx_max_m_s"] == pytest.approx(0.7)
    g = {k: v for k, v in f.items() if k != "vx"}
    assert powder_track.drift_metrics(g, dx, x_beam, yc)["melt_bulk_vx_max_m_s"] is None


def test_powder_drops_reads_a_fast_dump_with_empty_frames(tmp_path):
    """bench/powder_drops.py --fast: a dump_modify thresh dump whose first frame holds
    no atom, then a free pair of particles with opposite forces plus gravity: one
    cluster of 2 at 5 m/s whose net acceleration is g."""
    import subprocess
    import sys
    dx = 5e-6
    m = 8020 * dx ** 3
    cols = "id type x y z vx vy vz fx fy fz f_hub[2] f_hub[3] f_hub[6] c_rho"
    head = ("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp pp pp\n"
            "0 1\n0 1\n0 1\nITEM: ATOMS " + cols + "\n")
    rows = [f"1 1 0 0 0 3 0 4 {1e-3} 0 {-9.81 * m - 2e-3} 2000 1 0.9 8020",
            f"2 1 {dx} 0 0 3 0 4 {-1e-3} 0 {-9.81 * m + 2e-3} 2000 1 0.9 8020"]
    (tmp_path / "f.dump").write_text(head.format(0, 0) + head.format(10, 2) + "\n".join(rows) + "\n")
    script = Path(__file__).resolve().parents[1] / "bench" / "powder_drops.py"
    r = subprocess.run([sys.executable, str(script), "--dx", str(dx), "--fast",
                        str(tmp_path / "f.dump"), "--every", "1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.splitlines() == ["step 10 fast 2: v 5.0 n 2 |a| 9.81e+00 C 0.90"]


def test_pieces_wall_time_sums_the_logs(tmp_path):
    """The wall time of a run in pieces: LAMMPS's totals of log.track and the kept
    log.track.N summed (1:02:03 + 0:00:07 = 3730 s); a killed piece's log without a
    total and without the thermo `cpu` column adds nothing; one with it adds its
    finished runs' loop times and the elapsed time of the run it was killed in
    (100.5 + 12.25 s); no log at all gives None."""
    assert powder_track.pieces_wall_time(tmp_path) is None
    (tmp_path / "log.track.1").write_text("LAMMPS\nLoop time\nTotal wall time: 1:02:03\n")
    (tmp_path / "log.track.2").write_text("LAMMPS\nStep Time\n  100 1e-6\n")
    (tmp_path / "log.track").write_text("LAMMPS\nTotal wall time: 0:00:07\n")
    assert powder_track.pieces_wall_time(tmp_path) == 3730
    (tmp_path / "log.track.3").write_text(
        "LAMMPS\n   Step Time CPU\n  0 0 0\n  100 1e-6 100.2\n"
        "Loop time of 100.5 on 2 procs for 100 steps with 10 atoms\n\n"
        "   Step Time CPU\n  100 1e-6 0\n  200 2e-6 12.25\n")
    assert powder_track.pieces_wall_time(tmp_path) == 3730 + 100.5 + 12.25
    # the same piece killed between its two runs: the loop time alone
    (tmp_path / "log.track.3").write_text(
        "LAMMPS\n   Step Time CPU\n  0 0 0\n  100 1e-6 100.2\n"
        "Loop time of 100.5 on 2 procs for 100 steps with 10 atoms\n")
    assert powder_track.pieces_wall_time(tmp_path) == 3730 + 100.5


def test_undisturbed_wall_time_of_constructed_pieces(tmp_path):
    """Two pieces at 10 s per 100 steps, the second restarted 100 steps before the first
    ended (the overlap counts once, the later piece's), with one interval paused for
    500 s and one slow by 12 % (kept): 21 intervals, 211.2 s, one replaced standing for
    490 s; a uniformly slower stretch is no disturbance."""
    def piece(first, n, paused=(), slow=()):
        cpu, rows = 0.0, [f"  {first} 0 0"]
        for k in range(n):
            cpu += 10.0 + (490.0 if k in paused else 0.0) + (1.2 if k in slow else 0.0)
            rows.append(f"  {first + 100 * (k + 1)} 0 {cpu}")
        return "LAMMPS\n   Step Time CPU\n" + "\n".join(rows) + "\n"
    (tmp_path / "log.track.1").write_text(piece(0, 12, paused=(5,)))
    (tmp_path / "log.track").write_text(piece(1100, 10, slow=(3,)))
    costs = powder_track.pieces_step_costs(tmp_path)
    assert [c[0] for c in costs] == list(range(0, 2100, 100))
    total, replaced, extra = powder_track.undisturbed_wall_time(costs)
    assert replaced == 1 and extra == pytest.approx(490.0)
    assert total == pytest.approx(21 * 10.0 + 1.2)
    slower = [(s, n, 10.0 if s < 1000 else 13.0) for s, n, _ in costs]
    assert powder_track.undisturbed_wall_time(slower)[1] == 0


def test_log_runs_last_step_and_thermo_of_a_constructed_log(tmp_path):
    """The one log parser: two finished runs and a third killed after two thermo rows.
    The second run was stopped by the timer 7 steps after its last thermo row (Loop
    time ... for 57 steps from step 100), so its last step is 157, not 150; fix halt's
    "met on step N" counts too; read_thermo gives the last run's rows so far; text
    lines between rows (a warning) are no rows."""
    from lammps_slm.run import last_step, log_runs, read_thermo
    log = tmp_path / "log.x"
    text = ("LAMMPS (22 Jul 2025)\n   Step Time CPU\n         0  0  0\n       100  1e-6  2.5\n"
            "Loop time of 2.6 on 2 procs for 100 steps with 10 atoms\n\n"
            "   Step Time CPU\n       100  1e-6  0\nWARNING: something (x.cpp:1)\n"
            "       150  1.5e-6  1.25\n"
            "Loop time of 1.5 on 2 procs for 57 steps with 10 atoms\n")
    log.write_text(text)
    runs = log_runs(text)
    assert [r["loop_time"] for r in runs] == [2.6, 1.5]
    assert [r["loop_steps"] for r in runs] == [100, 57]
    assert [len(r["rows"]) for r in runs] == [2, 2]
    th = read_thermo(log)
    assert list(th["Step"]) == [100, 150] and th["CPU"][-1] == 1.25
    assert last_step(log, th) == 157
    log.write_text(text + "   Step Time CPU\n       157  1.6e-6  0\n       160  1.7e-6  0.5\n")
    th = read_thermo(log)
    assert list(th["Step"]) == [157, 160] and log_runs(log.read_text())[-1]["loop_time"] is None
    assert last_step(log, th) == 160
    log.write_text(log.read_text() + "Fix halt condition for fix-id stop met on step 163 with value 1\n")
    assert last_step(log, th) == 163
