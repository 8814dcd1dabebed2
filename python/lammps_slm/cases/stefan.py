"""Two-phase Stefan problem (SPEC 3.1): exact travelling wave vs SPH enthalpy model."""

import time
from pathlib import Path

import numpy as np

from ..plot import pyplot, save
from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "stefan"
DESCRIPTION = "two-phase Stefan problem, travelling-wave exact solution (paper 3.1)"
DECK = EXAMPLES / "stefan" / "in.stefan"
T_MELT = 10.0
LENGTH = 10.0

# ny: particles across the periodic cross-section. The lattice and its
# periodic images are the same for every ny, so the result does not depend on
# it (tests/test_stefan.py checks this); small ny only saves time.
RESOLUTIONS = {
    "ci": {"dx": 0.05, "ny": 1, "max_rel_error": 5e-3},
    "paper": {"dx": 0.01, "ny": 1, "max_rel_error": 3e-4},    # the paper's claim, 0.03 %
}
REFERENCE = {
    "paper_claim_max_rel_error": 3e-4,
    "independent_rerun_max_rel_error_dx0.01": {"t1": 5.4e-4, "t4": 6.3e-4},
    "independent_rerun_max_rel_error_dx0.05": 4e-3,
}


def exact(x, t):
    """Exact temperature (K) at position x (m) and time t (s)."""
    s = 1.0 + t
    return np.where(x <= s, 8.0 + 2.0 * np.exp((s - x) / 5.0), 9.0 + np.exp(s - x))


def front(x, T):
    """Position where the cross-section-averaged T(x) falls through T_m (linear interpolation)."""
    xs = np.unique(np.round(x, 12))
    Tm = np.array([T[np.isclose(x, v, atol=1e-9)].mean() for v in xs])
    k = np.nonzero(Tm < T_MELT)[0][0]
    x0, x1, T0, T1 = xs[k - 1], xs[k], Tm[k - 1], Tm[k]
    return x0 + (T0 - T_MELT) * (x1 - x0) / (T0 - T1)


def profile_errors(frame, t):
    x, T = frame["x"], frame["f_hub[2]"]
    inside = (x > 0.0) & (x < LENGTH)
    Te = exact(x[inside], t)
    rel = np.abs(T[inside] - Te) / Te
    s_num = front(x[inside], T[inside])
    return {
        "max_rel_error": float(rel.max()),
        "l2_rel_error": float(np.sqrt(np.sum((T[inside] - Te) ** 2) / np.sum(Te ** 2))),
        "front_position": float(s_num),
        "front_error": float(abs(s_num - (1.0 + t))),
    }


def run(resolution="ci", np_ranks=2, outdir=".", dx=None, tend=4.0, ny=None, plot=True,
        progress=None):
    cfg = dict(RESOLUTIONS[resolution])
    if dx is not None:
        cfg["dx"] = dx
    if ny is not None:
        cfg["ny"] = ny
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    dump = outdir / "stefan.dump"
    wall, log = run_deck(DECK, {"dx": cfg["dx"], "ny": cfg["ny"], "tend": tend, "out": dump.name},
                         np=np_ranks, cwd=outdir, log="log.stefan", progress=progress)
    thermo = read_thermo(log)
    frames = read_dump(dump)
    dt = thermo["Time"][1] / thermo["Step"][1]
    metrics = {"dx": cfg["dx"], "h": 1.5 * cfg["dx"], "np": np_ranks, "wall_time_s": wall,
               "particles": int(len(frames[0][1]["id"]))}
    times = []
    for step, fr in frames:
        t = round(step * dt, 9)
        if t in (1.0, 4.0) or (t == tend and t not in (1.0, 4.0) and t > 0):
            tag = f"t{t:g}"
            for k, v in profile_errors(fr, t).items():
                metrics[f"{k}_{tag}"] = v
            times.append((t, fr))
    # energy balance: enthalpy change = heat injected through the held ends
    dE = thermo["f_hub[1]"][-1] - thermo["f_hub[1]"][0]
    Eb = thermo["v_Eb"][-1]
    metrics["energy_balance_rel_error"] = float(abs(dE - Eb) / abs(Eb))

    limit = cfg["max_rel_error"]
    criteria = {}
    for tag in ("t1", "t4"):
        key = f"max_rel_error_{tag}"
        if key in metrics:
            criteria[key] = {"value": metrics[key], "max": limit,
                             "passed": metrics[key] <= limit}
    criteria["energy_balance_rel_error"] = {"value": metrics["energy_balance_rel_error"],
                                            "max": 1e-9,
                                            "passed": metrics["energy_balance_rel_error"] <= 1e-9}
    files = {"dump": str(dump), "log": str(log)}
    if plot:
        files["plot"] = str(make_plot(times, outdir / "stefan.png", cfg["dx"]))
    return {"case": NAME, "resolution": resolution, "metrics": metrics, "reference": REFERENCE,
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": files}


def make_plot(times, path, dx):
    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    xx = np.linspace(0, LENGTH, 2001)
    for t, fr in times:
        x, T = fr["x"], fr["f_hub[2]"]
        m = (x > 0) & (x < LENGTH)
        order = np.argsort(x[m])
        ax.plot(x[m][order], T[m][order], "o", ms=3, mfc="none", label=f"SPH, t = {t:g} s")
        ax.plot(xx, exact(xx, t), "k--", lw=1, zorder=5, label=f"exact, t = {t:g} s")
        ax2.plot(x[m][order], 100 * (T[m] - exact(x[m], t))[order] / exact(x[m], t)[order], ".",
                 ms=3, label=f"t = {t:g} s")
    ax.axhline(T_MELT, color="grey", lw=0.5)
    ax.set_ylabel("T (K)")
    ax.set_title(f"Stefan problem, dx = {dx:g} m, h = 1.5 dx")
    ax.legend(fontsize=8)
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("rel. error (%)")
    ax2.legend(fontsize=8)
    return save(fig, path)
