"""The two powders of SPEC 3.4 over several powder seeds: do their melt tracks differ?

Runs the powder-track case for seeds 1..N of both powders (uniform 25 um grains,
resolution "ci"; 17-25 um, "ci_range"), interleaved so that a partial sweep stays
balanced, at one dx on one rank per run; a run whose JSON exists is not repeated.
Then prints, per powder, the mean +- standard error over the seeds of the track
metrics and of the parts of the substrate melt extent (powder_track.extent_parts),
and the difference of the powders with its standard error and Welch's t.

Usage: python bench/powder_seeds.py [--seeds 8] [--dx 8e-6] [--out powder_seeds]
(about 3-5 min per run at dx = 8 um; doc/verification.md, powder track results).
"""

import argparse
import json
import time
from math import sqrt
from pathlib import Path

import numpy as np

from lammps_slm.cases import powder_track as pt

METRICS = [("track_width_mean_um", "track extent"), ("track_band_width_mean_um", "track band"),
           ("substrate_melt_width_mean_um", "substrate melt extent"),
           ("substrate_band_width_mean_um", "substrate band"),
           ("melt_depth_mean_um", "melt depth"), ("powder_melted_fraction", "powder melted")]
PARTS = [("core", "extent of the connected pool"), ("stray", "stray melted per slice"),
         ("q", "2-98 % width"), ("raised", "raised above z = 0"),
         ("layer_0", "layer 0 (0 to -dx)"), ("layer_1", "layer 1"), ("layer_2", "layer 2"),
         ("layer_3", "layer 3")]


def run_all(seeds, dx, out):
    for seed in range(1, seeds + 1):
        for res in ("ci", "ci_range"):
            tag = out / f"{res}_s{seed}"
            if tag.with_suffix(".json").is_file():
                continue
            t = time.time()
            r = pt.run(resolution=res, dx=dx, np_ranks=1, outdir=tag, seed=seed, plot=False)
            r["wall_s"] = time.time() - t
            tag.with_suffix(".json").write_text(json.dumps(r, indent=1, default=str))
            print(f"{tag.name}: {r['wall_s']:.0f} s", flush=True)


def parts(run_dir, m):
    """extent_parts of one finished run, from its melt record and its last snapshot."""
    _, ids, peak, _, end, x_beam = pt.end_state(run_dir)
    p = pt.extent_parts(end, ids, peak, m["dx"], x_beam)
    return {k: v * (1.0 if k in ("stray", "clusters") else 1e6) for k, v in p.items()}


def compare(rows, keys):
    a_all, b_all = rows["uniform"], rows["range"]
    for k, name in keys:
        a = np.array([r[k] for r in a_all])
        b = np.array([r[k] for r in b_all])
        sa, sb = a.std(ddof=1) / sqrt(len(a)), b.std(ddof=1) / sqrt(len(b))
        d, se = a.mean() - b.mean(), sqrt(sa * sa + sb * sb)
        t = d / se if se > 0 else float("nan")
        f = ".3f" if "fraction" in k else ".2f"
        print(f"| {name} | {a.mean():{f}} +- {sa:{f}} | {b.mean():{f}} +- {sb:{f}} | "
              f"{d:+{f}} +- {se:{f}} | {t:+.1f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--dx", type=float, default=8e-6)
    ap.add_argument("--out", default="powder_seeds")
    ap.add_argument("--analyse-only", action="store_true", help="only tabulate finished runs")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if not a.analyse_only:
        run_all(a.seeds, a.dx, out)
    rows = {"uniform": [], "range": []}
    for js in sorted(out.glob("ci*_s*.json")):
        m = json.loads(js.read_text())["metrics"]
        m.update(parts(out / js.stem, m))
        rows[m["powder"]].append(m)
    if not rows["uniform"] or not rows["range"]:
        raise SystemExit(f"no finished runs of both powders in {out}")
    print(f"{len(rows['uniform'])} + {len(rows['range'])} seeds; um unless stated; "
          "mean +- standard error over the seeds")
    print("| | uniform 25 um | 17-25 um | uniform - 17-25 um | t |\n|---|---|---|---|---|")
    compare(rows, METRICS + PARTS)


if __name__ == "__main__":
    main()
