"""Hydrostatic column in a solid container under gravity (3-D), from uniform density."""

from pathlib import Path

import numpy as np

from ..plot import pyplot, save
from ..run import EXAMPLES, read_dump, read_thermo, run_deck

NAME = "hydrostatic"
DESCRIPTION = "liquid column at rest in a solid container: P = rho g depth, decay of KE"
DECK = EXAMPLES / "hydrostatic" / "in.hydrostatic"
RHO0, G, C, DX = 1000.0, 9.81, 2.0, 1.0e-4
RESOLUTIONS = {"ci": {"nx": 8, "nz": 16, "tend": 0.2}, "paper": {"nx": 12, "nz": 24, "tend": 1.0}}


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, delta=0.0,
        tend=None, hfac=None, wtop=None):
    """hfac (h/dx) and wtop (wall layers above the liquid) override the deck's
    1.3 and 0, e.g. hfac=1.5, wtop=1 for the unstable earlier setup."""
    cfg = dict(RESOLUTIONS[resolution])
    if tend is not None:
        cfg["tend"] = tend
    extra = {k: v for k, v in (("hfac", hfac), ("wtop", wtop)) if v is not None}
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    wall, log = run_deck(DECK, {"nx": cfg["nx"], "nz": cfg["nz"], "tend": cfg["tend"],
                                "delta": delta, "out": "hydrostatic.dump", **extra}, np=np_ranks, cwd=outdir,
                         log="log.hydrostatic", progress=progress)
    th = read_thermo(log)
    step, fr = read_dump(outdir / "hydrostatic.dump")[-1]
    P = C * C * (fr["c_prho"] - RHO0)
    z = fr["z"]
    ztop = z.max() + 0.5 * DX    # the free surface lies half a spacing above the top layer
    Pex = RHO0 * G * (ztop - z)
    l2 = float(np.sqrt(np.sum((P - Pex) ** 2) / np.sum(Pex ** 2)))
    ke = th["c_ke"]
    metrics = {"np": np_ranks, "delta": delta, "liquid_particles": int(len(z)), "t_end": float(th["Time"][-1]),
               "wall_time_s": wall, "pressure_l2_rel_error": l2,
               "ke_final_over_peak": float(ke[-1] / ke.max()),
               "ke_peak_time": float(th["Time"][np.argmax(ke)]),
               "max_speed_final": float(np.sqrt(fr["vx"] ** 2 + fr["vy"] ** 2 + fr["vz"] ** 2).max())}
    criteria = {"pressure_l2_rel_error": {"value": l2, "max": 0.02, "passed": l2 <= 0.02},
                "ke_final_over_peak": {"value": metrics["ke_final_over_peak"], "max": 1e-6,
                                       "passed": metrics["ke_final_over_peak"] <= 1e-6}}
    files = {"dump": str(outdir / "hydrostatic.dump"), "log": str(log)}
    if plot:
        files["plot"] = str(make_plot(z, P, ztop, th, outdir / "hydrostatic.png"))
    return {"case": NAME, "resolution": resolution, "metrics": metrics,
            "reference": {"pressure": "rho0 g depth", "rho0": RHO0, "g": G},
            "criteria": criteria, "passed": all(c["passed"] for c in criteria.values()),
            "files": files}


def make_plot(z, P, ztop, th, path):
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 4))
    d = ztop - z
    a.plot(P, d * 1e3, ".", ms=2, label="SPH particles")
    dd = np.linspace(0, d.max(), 50)
    a.plot(RHO0 * G * dd, dd * 1e3, "-", label="rho g depth")
    a.invert_yaxis()
    a.set_xlabel("P (Pa)")
    a.set_ylabel("depth (mm)")
    a.legend(fontsize=8)
    ke = th["c_ke"]
    b.semilogy(th["Time"], ke / ke.max())
    b.set_xlabel("t (s)")
    b.set_ylabel("KE / peak")
    return save(fig, path)
