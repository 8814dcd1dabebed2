"""Transient plane Poiseuille flow between solid plates (Morris et al. 1997), 2-D."""

from pathlib import Path

import numpy as np

from ..plot import pyplot, save
from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "poiseuille"
DESCRIPTION = "transient plane Poiseuille flow, exact series solution (Morris et al. 1997)"
DECK = EXAMPLES / "poiseuille" / "in.poiseuille"
L, NU, F = 1.0e-3, 1.0e-6, 2.0e-4
TIMES = (0.05, 0.2, 2.0)    # two during spin-up (L^2/(pi^2 nu) = 0.1 s), one steady
RESOLUTIONS = {"ci": {"ny": 20, "ladder": (10, 20, 40)}, "paper": {"ny": 40, "ladder": (10, 20, 40, 80)}}
LIMIT = 0.02


def exact(y, t, nterms=400):
    """Velocity (m/s) at height y (m) and time t (s), plates at rest at y = 0, L."""
    v = F / (2 * NU) * y * (L - y)
    for n in range(nterms):
        k = 2 * n + 1
        v -= (4 * F * L * L / (NU * np.pi ** 3 * k ** 3) * np.sin(np.pi * y * k / L)
              * np.exp(-k * k * np.pi ** 2 * NU * t / L ** 2))
    return v


def errors(ny, np_ranks, outdir, progress=None):
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"ny": ny, "out": "poiseuille.dump"}, np=np_ranks, cwd=outdir,
                         log="log.poiseuille", progress=progress)
    th = read_thermo(log)
    dt = th["Dt"][0]
    out = {}
    for step, fr in read_dump(outdir / "poiseuille.dump"):
        t = step * dt
        for tt in TIMES:
            if abs(t - tt) < 1e-6 * tt:
                ve = exact(fr["y"], tt)
                out[tt] = float(np.sqrt(np.sum((fr["vx"] - ve) ** 2) / np.sum(ve ** 2)))
    return out, wall


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    ladder = {}
    walls = {}
    for ny in cfg["ladder"]:
        ladder[ny], walls[ny] = errors(ny, np_ranks, outdir / f"ny{ny}", progress)
    main = ladder[cfg["ny"]]
    metrics = {"ny": cfg["ny"], "dx": L / cfg["ny"], "np": np_ranks,
               "wall_time_s": walls[cfg["ny"]]}
    for tt in TIMES:
        metrics[f"l2_rel_error_t{tt:g}"] = main[tt]
    ns = np.array(cfg["ladder"], dtype=float)
    for tt in TIMES:
        e = np.array([ladder[n][tt] for n in cfg["ladder"]])
        metrics[f"convergence_order_t{tt:g}"] = float(-np.polyfit(np.log(ns), np.log(e), 1)[0])
        for n in cfg["ladder"]:
            metrics[f"l2_rel_error_ny{n}_t{tt:g}"] = ladder[n][tt]
    criteria = {f"l2_rel_error_t{tt:g}": {"value": main[tt], "max": LIMIT,
                                          "passed": main[tt] <= LIMIT} for tt in TIMES}
    files = {}
    if plot:
        files["plot"] = str(make_plot(outdir / f"ny{cfg['ny']}", outdir / "poiseuille.png"))
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"exact": "series solution, Morris et al. 1997 eq. 18", "L": L,
                          "nu": NU, "F": F},
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": files}


def make_plot(rundir, path):
    plt = pyplot()
    frames = read_dump(rundir / "poiseuille.dump")
    dt = read_thermo(rundir / "log.poiseuille")["Dt"][0]
    fig, ax = plt.subplots(figsize=(6, 4))
    yy = np.linspace(0, L, 200)
    for step, fr in frames:
        t = step * dt
        if any(abs(t - tt) < 1e-6 * tt for tt in TIMES):
            ax.plot(exact(yy, t) * 1e6, yy * 1e3, "-", lw=1)
            ax.plot(fr["vx"] * 1e6, fr["y"] * 1e3, ".", ms=3, label=f"t = {t:.3g} s")
    ax.set_xlabel("v_x (µm/s)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Poiseuille flow: SPH (dots) vs series solution")
    ax.legend(fontsize=8)
    return save(fig, path)
