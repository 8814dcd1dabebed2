"""Scan paths (lammps_slm.scanpath, slm scanpath; doc/scanpath.md): hatch geometry,
files that read back exactly, and fix slm/laser following a generated path bit for bit."""

import math
from pathlib import Path

import numpy as np
import pytest

import lammps_slm
from conftest import deck_commands, doc_command_blocks
from lammps_slm import cli, scanpath
from lammps_slm.run import read_dump

REGION = (0.1e-3, 0.5e-3, 0.2e-3, 0.45e-3)


def on_edge(p, rect):
    """p lies on the boundary of rect (one coordinate exactly an edge, the other inside)."""
    x0, x1, y0, y1 = rect
    inside = x0 <= p[0] <= x1 and y0 <= p[1] <= y1
    return inside and (p[0] in (x0, x1) or p[1] in (y0, y1))


def test_serpentine_along_x():
    """Angle 0: n vectors centred across the height, a spacing apart, end to end across
    the width, alternating direction; length, duration and energy add up."""
    x0, x1, y0, y1 = REGION
    path = scanpath.hatch(REGION, spacing=60e-6, speed=0.8, power=150.0)
    v = path.vectors
    n = int(math.floor((y1 - y0) / 60e-6)) + 1
    assert len(v) == n == len(path.segments) == 5
    ys = [s.y0 for s in v]
    assert all(s.y1 == s.y0 for s in v)
    assert ys == sorted(ys)
    assert [b - a for a, b in zip(ys, ys[1:])] == pytest.approx([60e-6] * (n - 1), rel=1e-12)
    assert 0.5 * (ys[0] + ys[-1]) == pytest.approx(0.5 * (y0 + y1), rel=1e-14)
    for k, s in enumerate(v):
        assert (s.x0, s.x1) == ((x0, x1) if k % 2 == 0 else (x1, x0))
    assert path.scanned_length == pytest.approx(n * (x1 - x0), rel=1e-14)
    assert path.duration == pytest.approx(n * (x1 - x0) / 0.8, rel=1e-14)
    assert path.energy == pytest.approx(150.0 * path.duration, rel=1e-14)
    assert path.summary()["instant_jumps"] == n - 1


@pytest.mark.parametrize("angle", [0, 15, 30, 45, 67, 90, 120, 180, 247, -30])
@pytest.mark.parametrize("pattern", scanpath.PATTERNS)
def test_rotated_hatch_geometry(angle, pattern):
    """Every vector runs along the angle (serpentine: alternately against it), ends on
    the inset rectangle's edges, lies a spacing from the next along the normal, and the
    vectors' lengths times the spacing give the area to within one spacing times the
    longest chord."""
    inset, h = 15e-6, 40e-6
    path = scanpath.hatch(REGION, spacing=h, speed=1.0, power=100.0, angle=angle,
                          pattern=pattern, inset=inset)
    rect = (REGION[0] + inset, REGION[1] - inset, REGION[2] + inset, REGION[3] - inset)
    d = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
    offsets = []
    for k, s in enumerate(path.vectors):
        assert on_edge((s.x0, s.y0), rect) and on_edge((s.x1, s.y1), rect)
        u = ((s.x1 - s.x0) / s.length, (s.y1 - s.y0) / s.length)
        assert abs(u[0] * d[1] - u[1] * d[0]) < 1e-9
        sign = -1 if pattern == "serpentine" and k % 2 else 1
        assert u[0] * d[0] + u[1] * d[1] == pytest.approx(sign, abs=1e-9)
        offsets.append(-s.x0 * d[1] + s.y0 * d[0])
    steps = [b - a for a, b in zip(offsets, offsets[1:])]
    assert steps == pytest.approx([h] * len(steps), rel=1e-9)
    area = (rect[1] - rect[0]) * (rect[3] - rect[2])
    longest = max(s.length for s in path.vectors)
    assert abs(path.scanned_length * h - area) <= h * longest


def test_contour_jumps_and_delays():
    """The contour goes round first, jumps take length / jump speed with the laser off,
    each vector (and the contour) ends in a laser-off dwell of the delay."""
    x0, x1, y0, y1 = REGION
    path = scanpath.hatch(REGION, spacing=50e-6, speed=1.0, power=80.0, pattern="raster",
                          contour=10e-6, inset=30e-6, jump_speed=5.0, delay=2e-5)
    segs = path.segments
    corners = [(s.x0, s.y0) for s in segs[:4]]
    assert corners == [(x0 + 10e-6, y0 + 10e-6), (x1 - 10e-6, y0 + 10e-6),
                       (x1 - 10e-6, y1 - 10e-6), (x0 + 10e-6, y1 - 10e-6)]
    assert (segs[3].x1, segs[3].y1) == corners[0]
    assert path.summary()["instant_jumps"] == 0
    on = [s for s in segs if s.power > 0]
    jumps = [s for s in segs if s.kind == "line" and s.power == 0]
    dwells = [s for s in segs if s.kind == "dwell"]
    assert all(s.speed == 5.0 for s in jumps) and all(s.power == 0 for s in dwells)
    n_vec = len(on) - 4
    assert len(dwells) == n_vec + 1 and len(jumps) == n_vec
    assert path.on_time == pytest.approx(path.scanned_length / 1.0, rel=1e-14)
    expect = (path.scanned_length + sum(s.length for s in jumps) / 5.0
              + 2e-5 * len(dwells))
    assert path.duration == pytest.approx(expect, rel=1e-14)
    for a, b in zip(segs, segs[1:]):
        assert (a.x1, a.y1) == (b.x0, b.y0), "with a jump speed the path is continuous"


def test_min_length_drops_the_corner_slivers():
    full = scanpath.hatch(REGION, spacing=50e-6, speed=1.0, power=100.0, angle=30)
    short = min(s.length for s in full.vectors)
    cut = scanpath.hatch(REGION, spacing=50e-6, speed=1.0, power=100.0, angle=30,
                         min_length=short)
    kept = [s for s in full.vectors if s.length > short]
    assert 0 < len(cut.vectors) == len(kept) < len(full.vectors)
    assert sorted(s.length for s in cut.vectors) == pytest.approx(sorted(s.length for s in kept))


def test_write_read_round_trip(tmp_path):
    """A written path reads back as the same doubles, and writes the same text."""
    path = scanpath.hatch(REGION, spacing=37e-6, speed=1.3, power=95.5, angle=67,
                          contour=5e-6, jump_speed=7.0, delay=1e-5)
    f = path.write(tmp_path / "a.path")
    back = scanpath.read(f)
    assert back == path
    assert back.text() == path.text()
    assert back.comment == path.comment
    assert back.duration == path.duration


@pytest.mark.parametrize("kwargs,option", [
    (dict(region=(1e-3, 0, 0, 1e-3)), "region"),
    (dict(region=(0, 1e-3, 0)), "region"),
    (dict(spacing=0.0), "spacing"),
    (dict(speed=-1.0), "speed"),
    (dict(power=-5.0), "power"),
    (dict(pattern="zigzag"), "pattern"),
    (dict(inset=0.2e-3), "inset"),
    (dict(inset=-1e-6), "inset"),
    (dict(contour=0.2e-3), "contour"),
    (dict(jump_speed=0.0), "jump_speed"),
    (dict(delay=-1e-6), "delay"),
    (dict(angle=float("nan")), "angle"),
    (dict(min_length=1.0), "min_length"),
    (dict(spacing=1e-12), "spacing"),
])
def test_bad_hatch_input(kwargs, option):
    args = dict(region=REGION, spacing=50e-6, speed=1.0, power=100.0)
    args.update(kwargs)
    with pytest.raises(scanpath.ScanPathError) as err:
        scanpath.hatch(**args)
    assert err.value.option == option


@pytest.mark.parametrize("text,message", [
    ("line 0 0 1e-4 0 1\n", "needs x0 y0 x1 y1 speed power"),
    ("line 0 0 0 0 1 100\n", "distinct end points"),
    ("line 0 0 1e-4 0 0 100\n", "speed"),
    ("dwell 0 0 -1 100\n", "duration"),
    ("line 0 0 1e-4 0 1 -2\n", "power"),
    ("jump 0 0 1e-4 0 1 0\n", "unknown"),
    ("line 0 0 1e-4 x 1 100\n", "'x'"),
    ("# only a comment\n", "has no segments"),
])
def test_bad_path_files(tmp_path, capsys, text, message):
    """The module's reader rejects what fix slm/laser rejects; the command names the
    file and line, exit code 2."""
    f = tmp_path / "bad.path"
    f.write_text(text)
    with pytest.raises(scanpath.ScanPathError):
        scanpath.read(f)
    assert cli.main(["scanpath", "info", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("slm scanpath: ") and str(f) in err
    assert message.strip("'") in err


DECK = """
units         si
atom_style    sph
boundary      f f f
atom_modify   map array
lattice       sc 20e-6 origin 0.5 0.5 0.5
region        box block 0 30 0 30 0 4
create_box    1 box
create_atoms  1 box
mass          1 $(7200*(20e-6)^3)
neighbor      2e-6 bin
fix           hub all slm h 30e-6 temperature 300 &
              material 1 density 7200 law constant cp 711.6 k 19.3 state solid
pair_style    slm/conduction
pair_coeff    * *
fix           laser all slm/laser path {path} start {start} radius 25e-6 reflectance 0.7 &
              absorption 1e5
timestep      {dt}
"""


def beam_history(lmp, nsteps):
    rows = []
    for _ in range(nsteps):
        lmp.command("run 1 post no")
        n = lmp.extract_global("ntimestep")
        t = lmp.extract_global("atime") + (n - lmp.extract_global("atimestep")) * \
            lmp.extract_global("dt")
        rows.append((t, *(lmp.extract_fix("laser", 0, 1, k) for k in range(7))))
    return rows


@pytest.mark.parametrize("jump_speed", [12.0, None])
def test_fix_follows_the_generated_path(tmp_path, monkeypatch, jump_speed):
    """fix slm/laser with a generated path (rotated serpentine with contour, laser-off
    jumps or instantaneous ones, delays; start 1e-5 s): at every step its beam is ScanPath.at(t - start) bit for bit
    and its deposited power (1 - K) P while on (the beam is 3 r_L inside the plate), 0 off;
    the energy it has deposited is (1 - K) times the emitted energy within one step's
    worth per switch of the laser."""
    monkeypatch.chdir(tmp_path)
    path = scanpath.hatch((0.15e-3, 0.45e-3, 0.15e-3, 0.45e-3), spacing=60e-6, speed=4.0,
                          power=120.0, angle=30, contour=10e-6, jump_speed=jump_speed,
                          delay=6e-6)
    path.write("hatch.path")
    start, dt, K = 1e-5, 1.5e-6, 0.7
    nsteps = int((start + path.duration) / dt) + 10
    lmp = lammps_slm.lammps()
    try:
        for cmd in deck_commands(DECK.format(path="hatch.path", start=start, dt=dt)):
            lmp.command(cmd)
        rows = beam_history(lmp, nsteps)
    finally:
        lmp.close()
    on_steps = 0
    for t, dep, energy, bx, by, pb, frac, on in rows:
        x, y, p = path.at(t - start)
        assert (bx, by, pb) == (x, y, p), f"beam at t = {t!r}"
        assert on == (1.0 if p > 0 else 0.0)
        if p > 0:
            on_steps += 1
            assert dep == pytest.approx((1 - K) * p, rel=1e-7)
        else:
            assert dep == 0.0
    assert rows[-1][5] == 0.0 and rows[-1][3:5] == (path.segments[-1].x1, path.segments[-1].y1)
    assert 0 < on_steps < nsteps
    switches = sum(1 for a, b in zip(path.segments, path.segments[1:])
                   if (a.power > 0) != (b.power > 0)) + 2
    emitted = (1 - K) * path.energy
    assert abs(rows[-1][2] - emitted) <= switches * (1 - K) * 120.0 * dt
    assert rows[-1][2] == pytest.approx(emitted, rel=0.05)


# --- doc/scanpath.md ------------------------------------------------------------------

def doc_blocks():
    return doc_command_blocks("scanpath.md", "scanpath", "scanpath")


def test_doc_bad_input_example(tmp_path, monkeypatch, capsys):
    _, _, _, argv, message = doc_blocks()
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    assert capsys.readouterr().err == message


def test_doc_example_runs(tmp_path, monkeypatch, capsys):
    """doc/scanpath.md: the command, the deck that follows its file (the beam bit for
    bit, the deposit (1 - K) times the emitted energy), and the Python example, which
    writes the same bytes."""
    argv, deck, py, _, _ = doc_blocks()
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 0
    assert "vectors" in capsys.readouterr().out
    path = scanpath.read("hatch.path")
    lines = deck_commands(deck)
    run = next(k for k, c in enumerate(lines) if c.startswith("run"))
    nsteps = int(lines[run].split()[1])
    lmp = lammps_slm.lammps()
    try:
        for cmd in lines[:run]:
            lmp.command(cmd)
        rows = beam_history(lmp, nsteps)
    finally:
        lmp.close()
    for t, dep, energy, bx, by, pb, frac, on in rows:
        assert (bx, by, pb) == path.at(t)
    assert rows[-1][0] > path.duration, "the deck runs past the end of the path"
    switches = sum(1 for a, b in zip(path.segments, path.segments[1:])
                   if (a.power > 0) != (b.power > 0)) + 2
    dt = rows[1][0] - rows[0][0]
    assert abs(rows[-1][2] - 0.3 * path.energy) <= switches * 0.3 * 100.0 * dt
    exec(compile(py, "doc/scanpath.md", "exec"), {})
    assert Path("api.path").read_bytes() == Path("hatch.path").read_bytes()


def test_info_summarises_a_file(tmp_path, capsys):
    """'slm scanpath info' reports the file's figures (JSON = ScanPath.summary()) and
    draws it."""
    import json
    path = scanpath.hatch(REGION, spacing=50e-6, speed=1.0, power=100.0, angle=45,
                          jump_speed=5.0, delay=1e-5)
    f = path.write(tmp_path / "a.path")
    assert cli.main(["scanpath", "info", str(f), "--json", str(tmp_path / "a.json"),
                     "--plot", str(tmp_path / "a.png")]) == 0
    out = capsys.readouterr().out
    assert f"{len(path.vectors)} vectors in {len(path.segments)} segments" in out
    assert json.loads((tmp_path / "a.json").read_text()) == path.summary()
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_path_beam_continues_across_a_restart(tmp_path, monkeypatch):
    """A generated path (with jumps and delays) restarted in the middle of a vector:
    run 100 = run 50, write_restart, read_restart, run 50, with the same beam and laser
    energy bit for bit (the beam is a function of time; the energy total is in the
    restart file) and the same temperatures to round-off."""
    monkeypatch.chdir(tmp_path)
    path = scanpath.hatch((0.15e-3, 0.45e-3, 0.15e-3, 0.45e-3), spacing=60e-6, speed=8.0,
                          power=120.0, angle=15, jump_speed=20.0, delay=4e-6)
    path.write("hatch.path")
    cmds = deck_commands(DECK.format(path="hatch.path", start=0.0, dt=1.5e-6))
    out = ["write_dump all custom final.dump id x y z f_hub[2] modify sort id format float %.17g"]

    def finish(lmp):
        vals = [lmp.extract_fix("laser", 0, 1, k) for k in (1, 2, 3, 4)]
        for c in out:
            lmp.command(c)
        return vals, read_dump(Path("final.dump"))[-1][1]

    lmp = lammps_slm.lammps()
    try:
        for c in cmds + ["run 100"]:
            lmp.command(c)
        va, fa = finish(lmp)
        for c in ["clear"] + cmds + ["run 50", "write_restart half.rst", "clear",
                                     "read_restart half.rst", "neighbor 2e-6 bin"]:
            lmp.command(c)
        hub = next(i for i, c in enumerate(cmds) if c.split()[:2] == ["fix", "hub"])
        for c in cmds[hub:]:     # the styles and fixes again, with the same IDs
            lmp.command(c)
        lmp.command("run 50")
        vb, fb = finish(lmp)
    finally:
        lmp.close()
    assert path.at(50 * 1.5e-6)[2] > 0, "the restart falls inside a vector"
    assert path.at(100 * 1.5e-6)[:2] == (va[1], va[2])
    assert va == vb
    scale = np.max(np.abs(fa["f_hub[2]"]))
    assert np.max(np.abs(fa["f_hub[2]"] - fb["f_hub[2]"])) <= 1e-12 * scale
