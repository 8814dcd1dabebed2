"""slm bench's method (no timing is asserted): the timed runs of a log are paired by
round, and the reported ratio is the median of the ratios within the rounds."""

import pytest

from lammps_slm import bench

LOG = """LAMMPS (22 Jul 2025 - Update 4)
Loop time of 9.0 on 1 procs for 10 steps with 256 atoms
Pair    | 8.0        | 8.0        | 8.0        |   0.0 | 88.00
BENCH builtin
Loop time of {b1} on 1 procs for 10 steps with 256 atoms
Pair    | {b1p}      | {b1p}      | {b1p}      |   0.0 | 88.00
Loop time of 7.0 on 1 procs for 10 steps with 256 atoms
Pair    | 6.0        | 6.0        | 6.0        |   0.0 | 88.00
BENCH slm
Loop time of {s1} on 1 procs for 10 steps with 256 atoms
Pair    | {s1p}      | {s1p}      | {s1p}      |   0.0 | 88.00
BENCH builtin
Loop time of {b2} on 1 procs for 10 steps with 256 atoms
Pair    | {b2p}      | {b2p}      | {b2p}      |   0.0 | 88.00
BENCH slm
Loop time of {s2} on 1 procs for 10 steps with 256 atoms
Pair    | {s2p}      | {s2p}      | {s2p}      |   0.0 | 88.00
BENCH builtin
Loop time of 3.0 on 1 procs for 10 steps with 256 atoms
Pair    | 2.0        | 2.0        | 2.0        |   0.0 | 88.00
"""


def test_timed_runs_pairs_the_rounds(tmp_path):
    """Only the run after each marker is timed (not the warm-up runs); a round closes
    when a style comes again; the last round here has the built-in run only."""
    log = tmp_path / "log.full"
    log.write_text(LOG.format(b1=2.0, b1p=1.5, s1=4.0, s1p=3.5, b2=3.0, b2p=2.5, s2=5.0, s2p=4.5))
    rounds = bench._timed_runs(log)
    assert [sorted(r) for r in rounds] == [["builtin", "slm"], ["builtin", "slm"], ["builtin"]]
    assert rounds[0]["builtin"] == {"loop": 2.0, "pair": 1.5, "atoms": 256}
    assert rounds[1]["slm"] == {"loop": 5.0, "pair": 4.5, "atoms": 256}
    assert rounds[2]["builtin"]["loop"] == 3.0


def test_median():
    assert bench._median([3.0, 1.0, 2.0]) == 2.0
    assert bench._median([4.0, 1.0, 2.0, 3.0]) == 2.5


@pytest.mark.mpi
def test_bench_full_reports_the_median_of_the_round_ratios(tmp_path):
    """A tiny `slm bench full` (8 x 8 x 4 lattice, 5 steps, 3 rounds in one process):
    three complete rounds, and every reported ratio is the median of the ratios of the
    timed runs of one round, read back from the log."""
    res = bench.full(n=8, steps=5, ranks=(1,), reps=1, rounds=3, outdir=tmp_path, progress=None)
    row = res["results"][0]
    assert row["particles"] == 8 * 8 * 4 and row["rounds"] == 3
    rounds = bench._timed_runs(tmp_path / "log.full.np1.0")
    assert len(rounds) == 3
    for t in ("pair", "loop"):
        ratios = [r["builtin"][t] / r["slm"][t] for r in rounds]
        assert row[f"throughput_ratio_{t}_rounds"] == ratios
        assert row[f"throughput_ratio_{t}"] == sorted(ratios)[1]
    assert row["slm_loop_particle_steps_per_s"] == sorted(
        256 * 5 / r["slm"]["loop"] for r in rounds)[1]
