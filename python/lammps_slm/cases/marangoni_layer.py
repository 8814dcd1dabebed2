"""Marangoni layer: surface speed of a closed liquid layer with an imposed temperature gradient."""

from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "marangoni_layer"
DESCRIPTION = "2-D layer on a solid floor, linear T: surface speed vs tau d/(4 mu) (return flow)"
DECK = EXAMPLES / "marangoni_layer" / "in.marangoni_layer"
D, MU, G_T, DSDT = 1e-3, 1.0, 1e4, -3e-4
# extra deck variables (e.g. hfac, threshold) through run(**deck_vars) and slm verify --var
DECK_VARIABLES = True
RESOLUTIONS = {"ci": {"nd": 12, "aspect": 6, "tend": 0.03},
               "paper": {"nd": 24, "aspect": 6, "tend": 0.03}}


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    cfg = dict(RESOLUTIONS[resolution])
    for k in ("nd", "aspect"):    # geometry given as deck variables enters the metrics too
        if k in deck_vars:
            cfg[k] = int(deck_vars.pop(k))
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"nd": cfg["nd"], "aspect": cfg["aspect"], "tend": cfg["tend"],
                                "out": "marangoni.dump", **deck_vars}, np=np_ranks, cwd=outdir,
                         log="log.marangoni_layer", progress=progress)
    fr = read_dump(outdir / "marangoni.dump")[-1][1]
    dx = D / cfg["nd"]
    L = cfg["aspect"] * D
    tau = DSDT * G_T
    us = tau * D / (4.0 * MU)
    mid = (fr["x"] > 0.3 * L) & (fr["x"] < 0.7 * L)
    top = mid & (fr["y"] > fr["y"].max() - 0.5 * dx)
    # the top layer sits dx/2 below the surface: compare with the profile there,
    # u(z) = (tau d / mu)(3/4 z^2 - 1/2 z), z = y/d
    z = fr["y"][top] / D
    expect = tau * D / MU * (0.75 * z * z - 0.5 * z)
    ratio = float(fr["vx"][top].mean() / expect.mean())
    ke = read_thermo(log)["c_ke"]
    metrics = {"np": np_ranks, "depth_over_dx": cfg["nd"], "wall_time_s": wall,
               "ke_last_over_midrun": float(ke[-1] / ke[len(ke) // 2]),
               "surface_speed_analytic": float(us), "top_layer_speed": float(fr["vx"][top].mean()),
               "top_layer_speed_analytic": float(expect.mean()), "speed_ratio": ratio,
               "top_layer_speed_rel_std": float(fr["vx"][top].std() / abs(expect.mean()))}
    err = abs(ratio - 1.0)
    criteria = {"speed_rel_error": {"value": err, "max": 0.1, "passed": bool(err <= 0.1)}}
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"surface_speed": "tau d / (4 mu), tau = dsigma/dT dT/dx"},
            "deck_variables": deck_vars,
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": {"dump": str(outdir / "marangoni.dump"), "log": str(log)}}
