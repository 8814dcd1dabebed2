"""Thermal expansion of a free liquid block heated uniformly (no walls, no gravity)."""

from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_dump, run_deck

NAME = "thermal_expansion"
DESCRIPTION = "free liquid block heated by dT grows by beta dT (interior geometry)"
DECK = EXAMPLES / "thermal_expansion" / "in.thermal_expansion"
DX, RHO0 = 1.0e-4, 1000.0
RESOLUTIONS = {"ci": {"n": 12, "beta": 1e-5, "dT": 100.0, "tend": 0.06},
               "paper": {"n": 20, "beta": 1e-5, "dT": 100.0, "tend": 0.1}}


def _w(r, h):
    q = r / h
    s = 1.0 / (np.pi * h ** 3)
    return s * np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q ** 3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0))


def summation_density(X, sel, h, m):
    """Geometric density sum_j m W_ij at the selected particles (full kernel support)."""
    out = np.empty(int(sel.sum()))
    for k, i in enumerate(np.nonzero(sel)[0]):
        out[k] = m * _w(np.linalg.norm(X - X[i], axis=1), h).sum()
    return out


def run(resolution="ci", np_ranks=2, outdir=".", plot=False, progress=None):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"n": cfg["n"], "beta": cfg["beta"], "dT": cfg["dT"],
                                "tend": cfg["tend"], "out": "expansion.dump"},
                         np=np_ranks, cwd=outdir, log="log.expansion", progress=progress)
    _, c = read_dump(outdir / "cold.expansion.dump")[-1]
    _, hfr = read_dump(outdir / "expansion.dump")[-1]
    X0 = np.c_[c["x"], c["y"], c["z"]]
    X1 = np.c_[hfr["x"], hfr["y"], hfr["z"]]
    # the interior: particles more than 2h (3 spacings) inside the block, whose
    # kernel is complete; the free surface makes the outer layers' geometry
    # depend on the path, not only on the equation of state
    n = cfg["n"]
    idx = np.round(X0 / DX - 0.5).astype(int)
    inner = np.all((idx >= 3) & (idx <= n - 4), axis=1)
    h, m = 1.5 * DX, RHO0 * DX ** 3
    ratio = summation_density(X0, inner, h, m) / summation_density(X1, inner, h, m)
    dv = float(ratio.mean() - 1.0)
    bdt = cfg["beta"] * cfg["dT"]
    exact = 1.0 / (1.0 - bdt) - 1.0    # rho0(T) linear in T
    rel = abs(dv - bdt) / bdt
    metrics = {"np": np_ranks, "particles": int(len(X0)), "interior_particles": int(inner.sum()),
               "wall_time_s": wall, "beta_dT": bdt, "volume_change": dv,
               "volume_change_exact_eos": exact, "rel_error_vs_beta_dT": float(rel),
               "rel_error_vs_exact_eos": float(abs(dv - exact) / exact),
               "interior_strain_spread": float(ratio.std()),
               "max_speed_final": float(np.sqrt(hfr["vx"] ** 2 + hfr["vy"] ** 2 + hfr["vz"] ** 2).max())}
    criteria = {"rel_error_vs_beta_dT": {"value": rel, "max": 0.05, "passed": rel <= 0.05}}
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"volume_change": "beta dT", "beta": cfg["beta"], "dT": cfg["dT"]},
            "criteria": criteria, "passed": all(v["passed"] for v in criteria.values()),
            "files": {"dump": str(outdir / "expansion.dump")}}
