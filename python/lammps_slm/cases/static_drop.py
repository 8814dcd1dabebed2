"""Static 2-D and 3-D drops: Laplace pressure and curvature of the surface particles."""

from pathlib import Path

import numpy as np

from ..plot import pyplot, save
from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "static_drop"
DESCRIPTION = "circular (2-D) and spherical (3-D) drops at rest: P = (d-1) sigma/R, kappa = (d-1)/R"
DECK = EXAMPLES / "static_drop" / "in.static_drop"
RHO0, C, DX, SIGMA, MU = 1000.0, 10.0, 5.0e-5, 1.0, 1.0
# drop radii in lattice spacings and run time per dimension (several visco-capillary
# times mu R/sigma: 0.75-1.25 ms in 2d, 0.3-0.4 ms for the ci drops in 3d)
RESOLUTIONS = {"ci": {"2": (15, 25), "3": (6, 8), "tend2": 2.5e-3, "tend3": 1.5e-3},
               "paper": {"2": (20, 40), "3": (12, 20), "tend2": 6e-3, "tend3": 4e-3}}
TOL = 0.05
# extra deck variables (e.g. hfac, threshold) through run(**deck_vars) and slm verify --var
DECK_VARIABLES = True


def measure(frame, dim):
    """Interior pressure and surface curvature of one dump frame, against the drop's radius.

    R is the radius of a drop of the particles' actual volume sum(m/rho) (it is
    compressed by P/(rho c^2), about 1 %); the interior is r < R/2.
    """
    rho = frame["c_prho"]
    P = C * C * (rho - RHO0)
    vol = (RHO0 * DX ** dim / rho).sum()
    R = np.sqrt(vol / np.pi) if dim == 2 else (3.0 * vol / (4.0 * np.pi)) ** (1.0 / 3.0)
    X = np.column_stack([frame["x"], frame["y"], frame["z"]])[:, :dim]
    centre = X.mean(axis=0)
    r = np.linalg.norm(X - centre, axis=1)
    surf = frame["f_hub[11]"] > 0.5
    kappa = frame["f_hub[10]"][surf]
    speed = np.sqrt(frame["vx"] ** 2 + frame["vy"] ** 2 + frame["vz"] ** 2)
    laplace = (dim - 1) * SIGMA / R
    return {"particles": int(len(r)), "R_over_dx": float(R / DX),
            "pressure_interior": float(P[r < 0.5 * R].mean()), "laplace_pressure": float(laplace),
            "pressure_ratio": float(P[r < 0.5 * R].mean() / laplace),
            "kappa_ratio": float(kappa.mean() * R / (dim - 1)),
            "kappa_rel_std": float(kappa.std() * R / (dim - 1)),
            "surface_particles": int(surf.sum()),
            "max_speed": float(speed.max()), "capillary_number": float(MU * speed.max() / SIGMA)}


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    metrics, criteria, files, frames = {"np": np_ranks}, {}, {}, {}
    for dim in (2, 3):
        for R in cfg[str(dim)]:
            tag = f"{dim}d_R{R}"
            wall, log = run_deck(DECK, {"dim": dim, "R": R, "dx": DX, "tend": cfg[f"tend{dim}"],
                                        "sigma": SIGMA, "mu": MU, "c": C,
                                        "out": f"drop_{tag}.dump", **deck_vars},
                                 np=np_ranks, cwd=outdir, log=f"log.drop_{tag}", progress=progress)
            frame = read_dump(outdir / f"drop_{tag}.dump")[-1][1]
            m = measure(frame, dim)
            m["wall_time_s"] = wall
            m["ke_final_over_peak"] = float(read_thermo(log)["c_ke"][-1] / read_thermo(log)["c_ke"].max())
            for k, v in m.items():
                metrics[f"{tag}_{k}"] = v
            for q in ("pressure_ratio", "kappa_ratio"):
                err = abs(m[q] - 1.0)
                criteria[f"{tag}_{q.split('_')[0]}_rel_error"] = {"value": err, "max": TOL,
                                                                "passed": err <= TOL}
            files[f"log_{tag}"] = str(log)
            frames[tag] = (frame, dim)
    if plot:
        files["plot"] = str(make_plot(frames, outdir / "static_drop.png"))
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"pressure": "(d-1) sigma / R", "curvature": "(d-1) / R",
                          "sigma": SIGMA, "mu": MU, "rho0": RHO0, "c": C, "dx": DX},
            "deck_variables": deck_vars,
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": files}


def make_plot(frames, path):
    plt = pyplot()
    fig, axes = plt.subplots(1, len(frames), figsize=(3.2 * len(frames), 3.2))
    for ax, (tag, (fr, dim)) in zip(axes, frames.items()):
        P = C * C * (fr["c_prho"] - RHO0)
        sel = np.abs(fr["z"]) < 0.6 * DX if dim == 3 else np.ones(len(P), bool)
        sc = ax.scatter(fr["x"][sel] * 1e3, fr["y"][sel] * 1e3, c=P[sel], s=4, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"{tag}: P (Pa)", fontsize=9)
        fig.colorbar(sc, ax=ax, shrink=0.8)
    return save(fig, path)
