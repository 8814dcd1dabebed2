"""Oscillating 2-D drop: the mode-2 period against Rayleigh-Lamb, omega^2 = 6 sigma/(rho R^3)."""

from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_thermo, run_deck

NAME = "oscillating_drop"
DESCRIPTION = "2-D drop given a mode-2 flow: oscillation period vs 2 pi/omega, omega^2 = 6 sigma/(rho R^3)"
DECK = EXAMPLES / "oscillating_drop" / "in.oscillating_drop"
RHO0, SIGMA, RM = 1000.0, 1.0, 1e-3
RESOLUTIONS = {"ci": {"R": 20, "mu": 0.03, "periods": 3.5},
               "paper": {"R": 40, "mu": 0.03, "periods": 3.5}}


def zero_crossings(t, s):
    """Times where the signal changes sign (linear interpolation), after its start at 0."""
    k = np.nonzero(np.diff(np.sign(s[1:])))[0] + 1
    return t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"R": cfg["R"], "mu": cfg["mu"], "periods": cfg["periods"]},
                         np=np_ranks, cwd=outdir, log="log.oscillating_drop", progress=progress)
    th = read_thermo(log)
    tz = zero_crossings(th["Time"], th["v_s"])
    period = float(2.0 * np.mean(np.diff(tz))) if len(tz) >= 2 else float("nan")
    exact = 2.0 * np.pi / np.sqrt(6.0 * SIGMA / (RHO0 * RM ** 3))
    err = abs(period / exact - 1.0)
    metrics = {"np": np_ranks, "R_over_dx": cfg["R"], "mu": cfg["mu"], "wall_time_s": wall,
               "half_periods": int(len(tz) - 1), "period": period, "period_exact": float(exact),
               "period_rel_error": float(period / exact - 1.0)}
    criteria = {"period_rel_error": {"value": err, "max": 0.05, "passed": bool(err <= 0.05)}}
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"period": "2 pi sqrt(rho R^3 / (6 sigma))", "sigma": SIGMA, "rho0": RHO0,
                          "R": RM},
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": {"log": str(log)}}
