"""Laser deposit: the power fix slm/laser gives the particles (SPEC 2.5, 3.5)."""

from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "laser_deposit"
DESCRIPTION = "deposited power = (1-K)P on flat, tilted, rough surfaces; point sampling reported"
DECK = EXAMPLES / "laser_deposit" / "in.laser_deposit"
P, K, RL = 100.0, 0.73, 0.1e-3
RESOLUTIONS = {"ci": {"dx": 10e-6}, "paper": {"dx": 5e-6}}


def _one(outdir, np_ranks, progress, **var):
    tag = "_".join(f"{v}" for v in var.values() if not isinstance(v, float))
    dump = f"deposit_{tag}.dump"
    wall, log = run_deck(DECK, dict(var, out=dump), np=np_ranks, cwd=outdir,
                         log=f"log.{tag}", progress=progress)
    th = read_thermo(log)
    fr = read_dump(Path(outdir) / dump)[-1][1]
    return float(th["f_laser[1]"][-1]), float(th["f_laser[6]"][-1]), fr


def run(resolution="ci", np_ranks=2, outdir=".", plot=False, progress=None):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    target = (1.0 - K) * P
    m = {"np": np_ranks, "dx": cfg["dx"], "absorbed_power_target_W": target}
    crit = {}
    for surf in ("flat", "tilted", "rough"):
        for dep in ("exact", "point"):
            for depth in ("surface", "plane"):
                if surf != "flat" and depth == "plane":
                    continue
                pw, foot, fr = _one(outdir, np_ranks, progress, surface=surf, deposit=dep,
                                    depth=depth, dx=cfg["dx"])
                key = f"{surf}_{dep}_{depth}"
                m[f"power_ratio_{key}"] = pw / target
                if dep == "exact":
                    # with the beam inside the block the footprint is erf(3 sqrt 2)^2
                    m[f"footprint_{key}"] = foot
                    err = abs(pw / target - 1.0)
                    crit[f"exact_power_error_{surf}_{depth}"] = {"value": err, "max": 1e-3,
                                                                 "passed": err <= 1e-3}
                if surf == "flat" and dep == "exact" and depth == "surface":
                    # the lateral distribution: the share within r_L is 1 - e^-2
                    r = np.hypot(fr["x"] - 0.3e-3, fr["y"] - 0.3e-3)
                    share = fr["f_laser[1]"][r < RL].sum() / fr["f_laser[1]"].sum()
                    m["share_within_rL"] = float(share)
                    m["share_within_rL_exact"] = float(1 - np.exp(-2))
                    e = abs(share / (1 - np.exp(-2)) - 1)
                    crit["share_within_rL_error"] = {"value": float(e), "max": 0.01,
                                                     "passed": bool(e <= 0.01)}
    # the beam on the block's edge: half its power falls on the block
    pw, foot, _ = _one(outdir, np_ranks, progress, surface="flat", deposit="exact",
                       depth="surface", bx=0.0, dx=cfg["dx"])
    m["edge_power_ratio"] = pw / (0.5 * target)
    e = abs(pw / (0.5 * target) - 1)
    crit["edge_power_error"] = {"value": e, "max": 1e-3, "passed": e <= 1e-3}
    return {"case": NAME, "resolution": resolution, "metrics": m,
            "reference": {"power": "(1-K)P", "P": P, "K": K,
                          "point_sampling": "alpha dx/(1-exp(-alpha dx)) for depth surface"},
            "criteria": crit, "passed": all(c["passed"] for c in crit.values()), "files": {}}
