"""Square droplet (SPEC 3.2): a 2-D liquid square relaxes to a circle under surface tension."""

from pathlib import Path

import numpy as np

from ..plot import pyplot, save
from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "square_droplet"
DESCRIPTION = "2-D square drop relaxes to a circle: R = a/sqrt(pi), P = sigma/R, shapes at 0.1/0.4 ms"
DECK = EXAMPLES / "square_droplet" / "in.square_droplet"
A, RHO0, C, SIGMA, MU = 2e-4, 1000.0, 3.0, 0.0028, 0.185
# n: particles per side (paper: 50); tend: long enough for equilibrium
# extra deck variables (e.g. hfac, threshold) through run(**deck_vars) and slm verify --var
DECK_VARIABLES = True
RESOLUTIONS = {"ci": {"n": 25, "tend": 0.015, "dtout": 1e-4},
               "paper": {"n": 50, "tend": 0.04, "dtout": 1e-4}}
SNAPSHOTS = (1e-4, 4e-4)    # the paper's shapes (s)


def hull(points):
    """Convex hull (counter-clockwise) of 2-D points, Andrew's monotone chain."""
    p = points[np.lexsort((points[:, 1], points[:, 0]))]

    def chain(pts):
        out = []
        for q in pts:
            while len(out) >= 2 and np.cross(out[-1] - out[-2], q - out[-2]) <= 0:
                out.pop()
            out.append(q)
        return out
    lower, upper = chain(p), chain(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def shape(frame, dx):
    """Circularity 4 pi A / L^2 and aspect ratio (max/min caliper width) of the drop.

    A is the particles' volume sum(m/rho); L the perimeter of the convex hull of the
    particle centres grown by dx/2 (a Minkowski sum with a disk adds pi dx), so a
    lattice square of side a gives L = 4a - (4 - pi) dx and a circle 2 pi R.
    """
    X = np.column_stack([frame["x"], frame["y"]])
    area = (RHO0 * dx * dx / frame["c_prho"]).sum()
    H = hull(X)
    L = np.linalg.norm(np.roll(H, -1, axis=0) - H, axis=1).sum() + np.pi * dx
    ang = np.linspace(0.0, np.pi, 180, endpoint=False)
    proj = H @ np.vstack([np.cos(ang), np.sin(ang)])
    width = proj.max(axis=0) - proj.min(axis=0) + dx
    return {"circularity": float(4.0 * np.pi * area / L ** 2),
            "aspect_ratio": float(width.max() / width.min()),
            "radius_perimeter": float(L / (2.0 * np.pi)),
            "radius_area": float(np.sqrt(area / np.pi))}


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    cfg = RESOLUTIONS[resolution]
    n = cfg["n"]
    dx = A / n
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"n": n, "tend": cfg["tend"], "dtout": cfg["dtout"],
                                "out": "square.dump", **deck_vars}, np=np_ranks, cwd=outdir,
                         log="log.square_droplet", progress=progress)
    th = read_thermo(log)
    frames = read_dump(outdir / "square.dump")
    times = np.array([fr["time"] for _, fr in frames])    # dump_modify time yes
    shapes = [shape(fr, dx) for _, fr in frames]
    circ = np.array([s["circularity"] for s in shapes])
    above = np.nonzero(circ >= 0.99)[0]
    t99 = float(np.interp(0.99, circ[above[0] - 1:above[0] + 1], times[above[0] - 1:above[0] + 1])) \
        if len(above) and above[0] > 0 else float("nan")

    final = frames[-1][1]
    fin = shapes[-1]
    R_exact = A / np.sqrt(np.pi)
    X = np.column_stack([final["x"], final["y"]])
    r = np.linalg.norm(X - X.mean(axis=0), axis=1)
    P = C * C * (final["c_prho"] - RHO0)
    P_in = float(P[r < 0.5 * R_exact].mean())
    metrics = {"np": np_ranks, "particles_per_side": n, "particles": int(len(r)),
               "t_end": float(times[-1]), "wall_time_s": wall}
    for t in SNAPSHOTS:
        k = int(np.argmin(np.abs(times - t)))
        metrics[f"circularity_t{t * 1e3:g}ms"] = shapes[k]["circularity"]
        metrics[f"aspect_ratio_t{t * 1e3:g}ms"] = shapes[k]["aspect_ratio"]
    metrics.update({"circularity_initial": shapes[0]["circularity"],
                    "circularity_final": fin["circularity"],
                    "aspect_ratio_final": fin["aspect_ratio"],
                    "time_to_circularity_0.99_s": t99,
                    "radius_final": fin["radius_perimeter"], "radius_exact": float(R_exact),
                    "radius_rel_error": float(fin["radius_perimeter"] / R_exact - 1.0),
                    "pressure_interior": P_in, "laplace_pressure": float(SIGMA / R_exact),
                    "pressure_rel_error": float(P_in / (SIGMA / R_exact) - 1.0),
                    "ke_final_over_peak": float(th["c_ke"][-1] / th["c_ke"].max())})
    er, ep = abs(metrics["radius_rel_error"]), abs(metrics["pressure_rel_error"])
    criteria = {"radius_rel_error": {"value": er, "max": 0.01, "passed": er <= 0.01},
                "pressure_rel_error": {"value": ep, "max": 0.05, "passed": ep <= 0.05},
                "circularity_final": {"value": fin["circularity"], "min": 0.99,
                                      "passed": fin["circularity"] >= 0.99}}
    history = {"time": times.tolist(), "circularity": circ.tolist(),
               "aspect_ratio": [s["aspect_ratio"] for s in shapes]}
    files = {"dump": str(outdir / "square.dump"), "log": str(log)}
    if plot:
        files["plot"] = str(make_plot(frames, times, circ, dx, outdir / "square_droplet.png"))
    return {"case": NAME, "resolution": resolution, "metrics": metrics, "history": history,
            "reference": {"radius": "a/sqrt(pi)", "pressure": "sigma/R", "a": A, "sigma": SIGMA,
                          "mu": MU, "rho0": RHO0, "c": C},
            "deck_variables": deck_vars,
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": files}


def make_plot(frames, times, circ, dx, path):
    plt = pyplot()
    picks = [0] + [int(np.argmin(np.abs(times - t))) for t in SNAPSHOTS] + [len(frames) - 1]
    fig, axes = plt.subplots(1, len(picks) + 1, figsize=(3.0 * (len(picks) + 1), 3.0))
    for ax, k in zip(axes, picks):
        fr = frames[k][1]
        ax.scatter(fr["x"] * 1e3, fr["y"] * 1e3, s=2, c=fr["f_hub[11]"], cmap="coolwarm")
        ax.set_aspect("equal")
        ax.set_title(f"t = {times[k] * 1e3:.2f} ms", fontsize=9)
        ax.set_xlim(-0.15, 0.15)
        ax.set_ylim(-0.15, 0.15)
    axes[-1].plot(times * 1e3, circ)
    axes[-1].axhline(0.99, ls=":", c="k")
    axes[-1].set_xlabel("t (ms)")
    axes[-1].set_ylabel("circularity")
    return save(fig, path)
