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

# extra deck variables (e.g. hfac, threshold) through run(**deck_vars) and slm verify --var
DECK_VARIABLES = True


def zero_crossings(t, s):
    """Times where the signal changes sign (linear interpolation), after its start at 0."""
    k = np.nonzero(np.diff(np.sign(s[1:])))[0] + 1
    return t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])


def fit_damped(t, s, omega0):
    """Least-squares fit s = exp(-g t)(a cos w t + b sin w t) + c + d t.

    Linear in a, b, c, d for given (w, g); (w, g) by a coarse then a fine grid search.
    The drift terms absorb the slow non-oscillatory change of sum x^2 - sum y^2
    (the lattice-cut drop relaxing), which shifts zero crossings.
    """
    def resid(w, g):
        e = np.exp(-g * t)
        A = np.column_stack([e * np.cos(w * t), e * np.sin(w * t), np.ones_like(t), t])
        coef, res, *_ = np.linalg.lstsq(A, s, rcond=None)
        return float(np.sum((A @ coef - s) ** 2)), coef

    best = (np.inf, omega0, 0.0)
    for ws, gs in ((np.linspace(0.5, 1.5, 201) * omega0, np.linspace(0.0, 1.0, 21) * omega0),):
        for w in ws:
            for g in gs:
                r, _ = resid(w, g)
                if r < best[0]:
                    best = (r, w, g)
    _, w0, g0 = best
    for w in np.linspace(w0 - 0.006 * omega0, w0 + 0.006 * omega0, 61):
        for g in np.linspace(max(0.0, g0 - 0.06 * omega0), g0 + 0.06 * omega0, 25):
            r, _ = resid(w, g)
            if r < best[0]:
                best = (r, w, g)
    r, w, g = best
    return w, g, float(np.sqrt(r / np.sum((s - s.mean()) ** 2)))


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"R": cfg["R"], "mu": cfg["mu"], "periods": cfg["periods"], **deck_vars},
                         np=np_ranks, cwd=outdir, log="log.oscillating_drop", progress=progress)
    th = read_thermo(log)
    omega0 = np.sqrt(6.0 * SIGMA / (RHO0 * RM ** 3))
    exact = 2.0 * np.pi / omega0
    w, g, misfit = fit_damped(th["Time"], th["v_s"], omega0)
    period = float(2.0 * np.pi / w)
    tz = zero_crossings(th["Time"], th["v_s"])
    err = abs(period / exact - 1.0)
    metrics = {"np": np_ranks, "R_over_dx": cfg["R"], "mu": cfg["mu"], "wall_time_s": wall,
               "period": period, "period_exact": float(exact),
               "period_rel_error": float(period / exact - 1.0),
               "damping_rate": float(g), "damping_rate_inviscid_estimate": float(
                   4.0 * cfg["mu"] / RHO0 / RM ** 2),
               "fit_rel_misfit": misfit,
               "period_zero_crossings": float(2.0 * np.mean(np.diff(tz))) if len(tz) >= 2
               else float("nan")}
    criteria = {"period_rel_error": {"value": err, "max": 0.05, "passed": bool(err <= 0.05)}}
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"period": "2 pi sqrt(rho R^3 / (6 sigma))", "sigma": SIGMA, "rho0": RHO0,
                          "R": RM},
            "deck_variables": deck_vars,
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": {"log": str(log)}}
