#!/usr/bin/env python3
"""Compare the verification metrics of two CI lanes (wheel + MPICH vs Debian LAMMPS + Open MPI).

    python3 .ci/compare_lanes.py out/ci/stefan_wheel.json out/ci/stefan_openmpi.json

Every metric of the first file must be in the second. Integer and configuration metrics
(dx, h, particles) must be equal; floating-point metrics must agree to RTOL relative:

    |a - b| <= RTOL * max(|a|, |b|) + ATOL

ATOL (1e-12) is there only for metrics that are themselves round-off, such as
energy_balance_rel_error (about 1e-13: its relative difference between two builds is
meaningless). For every metric above 1e-4 it is below 1e-8 relative, so it changes nothing.
Ignored: wall_time_s (a timing) and np (both lanes use 2 ranks anyway; printed).
Prints a table of the differences; exit 1 if any metric disagrees or a verdict differs.
"""

import argparse
import json
import math
import sys

IGNORE = {"wall_time_s", "np"}
RTOL = 1e-8
ATOL = 1e-12


def compare(a, b, rtol=RTOL, atol=ATOL):
    """Rows (key, a, b, abs diff, rel diff, ok) and the max relative difference of the
    metrics above the round-off floor."""
    rows, worst = [], 0.0
    for key in sorted(a):
        if key in IGNORE:
            continue
        if key not in b:
            rows.append((key, a[key], None, math.inf, math.inf, False))
            continue
        x, y = a[key], b[key]
        if isinstance(x, float) or isinstance(y, float):
            d = abs(x - y)
            scale = max(abs(x), abs(y))
            rel = d / scale if scale > 0 else 0.0
            ok = d <= rtol * scale + atol
            if scale > 100 * atol:
                worst = max(worst, rel)
        else:
            d = rel = 0.0 if x == y else math.inf
            ok = x == y
        rows.append((key, x, y, d, rel, ok))
    return rows, worst


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("first")
    p.add_argument("second")
    p.add_argument("--rtol", type=float, default=RTOL)
    p.add_argument("--atol", type=float, default=ATOL)
    a = p.parse_args(argv)
    ra, rb = (json.load(open(f)) for f in (a.first, a.second))
    print(f"compare {ra['case']} ({ra['resolution']}): {a.first} (np {ra['metrics'].get('np')}) "
          f"vs {a.second} (np {rb['metrics'].get('np')}), rtol {a.rtol:g}, atol {a.atol:g}")
    rows, worst = compare(ra["metrics"], rb["metrics"], a.rtol, a.atol)
    print(f"  {'metric':30s} {'first':>22s} {'second':>22s} {'abs diff':>10s} {'rel diff':>10s}")
    for key, x, y, d, rel, ok in rows:
        print(f"  {key:30s} {x!r:>22} {y!r:>22} {d:10.3g} {rel:10.3g}  {'ok' if ok else 'DIFFERS'}")
    bad = [r[0] for r in rows if not r[5]]
    if ra["case"] != rb["case"] or ra["resolution"] != rb["resolution"]:
        bad.append("case/resolution")
    if ra["passed"] != rb["passed"]:
        bad.append("verdict")
    print(f"  max relative difference (metrics above the round-off floor): {worst:.3g}")
    if bad:
        print(f"LANES DISAGREE: {', '.join(bad)}")
        return 1
    print("lanes agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
