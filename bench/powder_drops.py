"""Drops thrown off the powder track (doc/verification.md, "What throws the drops").

Snapshots (the deck's write_dump at 0.2/0.4/0.7 ms): the pool and the detached drops,
their speeds and compression rho/rho0(T) - 1 (lammps_slm.cases.powder_track.drop_stats),
and the pool's flow: the mean velocity of 10 um cubes against the particles' deviation
from it (powder_track.pool_flow); with --surface, the surface temperature along the
track's centre line near the beam (powder_track.surface_profile); with --drift, the
melt's mean vx along the centre line near the beam, at its surface and below
(powder_track.pool_drift):

    python bench/powder_drops.py --dx 5e-6 RUN/track.dump.200us RUN/track.dump.400us

A dump of the fast particles (add to the deck
    dump fast all custom 10 ${out}.fast id type x y z vx vy vz fx fy fz f_hub[2] f_hub[3] f_hub[6] c_rho
    dump_modify fast thresh v_speed > 4
): per frame, the clusters of fast particles (1.5 dx) with their size, mean speed and
net acceleration sum f / sum m. A detached drop has internal pair forces that cancel:
its net acceleration is gravity plus whatever surface force does not sum to zero.

    python bench/powder_drops.py --dx 5e-6 --fast RUN/track.dump.fast [--every 20]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from lammps_slm.cases import powder_track    # noqa: E402
from lammps_slm.run import read_dump    # noqa: E402


def fast_clusters(path, dx, every=20, rho0=8020.0, top=3):
    m = rho0 * dx ** 3
    for k, (step, fr) in enumerate(read_dump(path)):
        if k % every or len(fr["id"]) == 0:
            continue
        x = np.c_[fr["x"], fr["y"], fr["z"]]
        v = np.c_[fr["vx"], fr["vy"], fr["vz"]]
        f = np.c_[fr["fx"], fr["fy"], fr["fz"]]
        nc, lab = powder_track._clusters(x, dx)
        rows = []
        for c in range(nc):
            s = lab == c
            acc = f[s].sum(0) / (m * s.sum())
            rows.append((np.linalg.norm(v[s].mean(0)), int(s.sum()), np.linalg.norm(acc),
                         float(fr["f_hub[6]"][s].mean())))
        rows.sort(reverse=True)
        yield step, len(x), rows[:top]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("snapshots", nargs="*")
    ap.add_argument("--dx", type=float, required=True)
    ap.add_argument("--fast", help="a dump of the fast particles")
    ap.add_argument("--every", type=int, default=20)
    ap.add_argument("--surface", action="store_true",
                    help="the surface temperature along the centre line near the beam")
    ap.add_argument("--drift", action="store_true",
                    help="the melt's mean vx along the centre line near the beam")
    a = ap.parse_args(argv)
    for p in a.snapshots:
        _, fr = read_dump(p)[-1]
        xb = powder_track.beam_x(fr["time"])
        box_y = powder_track.GEOMETRY["box"][1]
        if a.drift:
            print(f"{p}: melt within 15 um of the centre line, x - x_beam (um): particles, "
                  "mean vx of all / surface / below (m/s)")
            for u, n, v, vt, vb in powder_track.pool_drift(fr, a.dx, xb, 0.5 * box_y):
                print(f"  {round(u * 1e6):+5d}: {n:5d}  {v:+.3f} / {vt:+.3f} / {vb:+.3f}")
        if a.surface:
            xr, tb, zb, g = powder_track.surface_profile(fr, a.dx, xb, 0.5 * box_y)
            near = np.abs(xr) < 40e-6
            print(f"{p}: surface on the centre line, x - x_beam (um): T (K) / z (um)\n  " +
                  "  ".join(f"{u * 1e6:+.0f}:{t:.0f}/{w * 1e6:.0f}" for u, t, w in zip(xr, tb, zb)))
            print(f"  |dT/dx| within 40 um of the beam: median {np.median(g[near]):.2e}, "
                  f"max {g[near].max():.2e} K/m")
        s = powder_track.drop_stats(fr, a.dx)
        print(f"{p}: {s['drops']} drops ({s['drop_particles']} particles), pool "
              f"{s['pool_particles']}")
        for w in ("pool", "drop"):
            if s[f"{w}_compression_median"] is None:
                continue
            print(f"  {w}: rho/rho0-1 median {s[f'{w}_compression_median']:+.4f} p90 "
                  f"{s[f'{w}_compression_p90']:+.4f} max {s[f'{w}_compression_max']:+.4f};"
                  f" speed median {s[f'{w}_speed_median']:.2f} max {s[f'{w}_speed_max']:.2f} m/s")
        f = powder_track.pool_flow(fr, a.dx)
        if f["cells"]:
            print(f"  pool flow in {f['cells']} cubes of 10 um: mean velocity median "
                  f"{f['coherent_median']:.2f} p90 {f['coherent_p90']:.2f}, fluctuation about it "
                  f"median {f['fluctuation_median']:.2f} p90 {f['fluctuation_p90']:.2f} m/s")
    if a.fast:
        for step, n, rows in fast_clusters(a.fast, a.dx, a.every):
            print(f"step {step} fast {n}: " + "; ".join(
                f"v {r[0]:.1f} n {r[1]} |a| {r[2]:.2e} C {r[3]:.2f}" for r in rows))


if __name__ == "__main__":
    main()
