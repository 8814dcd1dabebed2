"""Gaussian conduction: a stationary Gaussian Beer-Lambert laser on a solid
block (no melting, no flow) against the analytic semi-infinite solution."""

from pathlib import Path

import numpy as np

from ..analytic import gaussian_beer_lambert_rise
from ..run import EXAMPLES, read_dump, run_deck

NAME = "gaussian_conduction"
DESCRIPTION = "spot-centre temperature rise under a Gaussian source vs the semi-infinite solution"
DECK = EXAMPLES / "gaussian_conduction" / "in.gaussian_conduction"
P, K, RL, ALPHA = 200.0, 0.73, 0.428e-3, 1e5
RHO, CP, KS, T0, LZ = 7200.0, 711.6, 19.3, 300.0, 0.4e-3
RESOLUTIONS = {"ci": {"dx": 25e-6, "tend": 3e-3}, "paper": {"dx": 12.5e-6, "tend": 3e-3}}


def analytic(t, depth, r):
    """The rise at depth below the top face (the particles' cell faces, z = L_z)."""
    return gaussian_beer_lambert_rise(t, depth, r, (1 - K) * P, RL, ALPHA, KS, RHO, CP)


# extra deck variables (e.g. csurf=none) through run(**deck_vars) and slm verify --var
DECK_VARIABLES = True


def run(resolution="ci", np_ranks=2, outdir=".", plot=False, progress=None, **deck_vars):
    cfg = RESOLUTIONS[resolution]
    dx = cfg["dx"]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"dx": dx, "P": P, "tend": cfg["tend"], "out": "gaussian.dump",
                                **deck_vars},
                         np=np_ranks, cwd=outdir, log="log.gaussian", progress=progress)
    hist = np.loadtxt(outdir / "gaussian.dump.hist")
    t, Tc = hist[:, 0], hist[:, 1]
    # the four top-layer particles around the axis: depth dx/2, distance dx/sqrt 2
    sel = t >= 0.1e-3
    ts = t[sel][:: max(1, sel.sum() // 40)]
    Tcs = np.interp(ts, t, Tc)
    A = analytic(ts, 0.5 * dx, dx / np.sqrt(2))
    err_top = np.abs((Tcs - T0) / A - 1.0)
    # depth profile on the axis at the end
    fr = read_dump(outdir / "gaussian.dump")[-1][1]
    axis = (np.abs(fr["x"] - 0.6e-3) < dx) & (np.abs(fr["y"] - 0.6e-3) < dx)
    layers = []
    for k in range(8):
        z = LZ - (k + 0.5) * dx
        s = axis & (np.abs(fr["z"] - z) < 0.25 * dx)
        sph = float(fr["f_hub[2]"][s].mean() - T0)
        ref = float(analytic(t[-1], (k + 0.5) * dx, dx / np.sqrt(2)))
        layers.append({"depth_m": (k + 0.5) * dx, "sph_K": sph, "analytic_K": ref,
                       "rel_error": sph / ref - 1})
    e2 = max(abs(l["rel_error"]) for l in layers[1:])
    energy_res = float(abs(hist[-1, 3] - hist[-1, 4]) / hist[-1, 4])
    m = {"np": np_ranks, "dx": dx, "particles": int(len(fr["x"])), "wall_time_s": wall,
         "t_end_s": float(t[-1]), "rise_centre_end_K": float(Tc[-1] - T0),
         "rise_centre_end_analytic_K": float(analytic(t[-1], 0.5 * dx, dx / np.sqrt(2))),
         "max_rel_error_top_layer": float(err_top.max()),
         "rel_error_top_layer_end": float(layers[0]["rel_error"]),
         "max_rel_error_layers_2_to_8_end": float(e2),
         "energy_balance_rel": energy_res}
    crit = {"max_rel_error_top_layer": {"value": float(err_top.max()), "max": 0.02,
                                        "passed": bool(err_top.max() <= 0.02)},
            "max_rel_error_layers_2_to_8_end": {"value": e2, "max": 0.02, "passed": bool(e2 <= 0.02)},
            "energy_balance_rel": {"value": energy_res, "max": 1e-9, "passed": energy_res <= 1e-9}}
    files = {"history": str(outdir / "gaussian.dump.hist")}
    if plot:
        from ..plot import pyplot, save
        plt = pyplot()
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        tt = np.linspace(t[1], t[-1], 60)
        ax[0].plot(t * 1e3, Tc - T0, label="SPH, top layer on the axis")
        ax[0].plot(tt * 1e3, analytic(tt, 0.5 * dx, dx / np.sqrt(2)), "k--",
                   label="analytic at the same point")
        ax[0].set_xlabel("t (ms)"), ax[0].set_ylabel("temperature rise (K)"), ax[0].legend()
        d = [l["depth_m"] * 1e6 for l in layers]
        ax[1].plot(d, [l["sph_K"] for l in layers], "o", label="SPH")
        ax[1].plot(d, [l["analytic_K"] for l in layers], "k--", label="analytic")
        ax[1].set_xlabel("depth (um)"), ax[1].set_ylabel(f"rise at t = {t[-1]*1e3:.2f} ms (K)")
        ax[1].legend()
        files["plot"] = str(save(fig, outdir / "gaussian_conduction.png"))
    return {"case": NAME, "resolution": resolution, "metrics": m, "layers": layers,
            "deck_variables": deck_vars,
            "reference": {"solution": "Beer-Lambert Gaussian source, semi-infinite solid, "
                          "adiabatic surface (lammps_slm.analytic)", "P_abs_W": (1 - K) * P},
            "criteria": crit, "passed": all(c["passed"] for c in crit.values()), "files": files}
