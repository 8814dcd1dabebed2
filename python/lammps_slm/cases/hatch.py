"""A hatch over a bare plate: the scan path of one layer (lammps_slm.scanpath.hatch:
serpentine vectors with instantaneous jumps) over the SPEC 3.4 substrate steel, with
the powder deck's model (examples/hatch). The tracks fuse into one melted layer across
the hatch, the energy balance closes, no particle is lost."""

from pathlib import Path

import numpy as np

from .. import scanpath
from ..run import EXAMPLES, read_dump, run_deck
from .powder_multilayer import hatch_bond

NAME = "hatch"
DESCRIPTION = "a serpentine hatch over a bare plate: the tracks fuse across the hatch; energy balance"
DECK = EXAMPLES / "hatch" / "in.hatch"
DECK_VARIABLES = True
# the plate (m) and the hatch: SPEC 3.4's laser (150 W, r_L = 30 um, K = 0.73) at
# 1.5 m/s, three vectors 50 um apart (one track melts a band about 70 um wide at
# dx = 10 um), 3 r_L and more inside the plate's faces. (At 1 m/s on an 80 um plate a
# particle thrown out at 1500 m/s set the velocity limit of the time step to 2.4e-9 s.)
PLATE = {"Lx": 0.4e-3, "Ly": 0.24e-3, "Lz": 0.08e-3}
POWER, SPEED, R_LASER, K = 150.0, 1.5, 0.03e-3, 0.73
SPACING, N_VECTORS, X0, X1 = 50e-6, 3, 0.1e-3, 0.3e-3
COOL = 0.1e-3           # after the last vector (s)
RESOLUTIONS = {"ci": {"dx": 10e-6}, "medium": {"dx": 5e-6}}
BIN = 10e-6             # slices along x (m)


def path():
    """The hatch's scan path, centred on the plate in y."""
    yc = 0.5 * PLATE["Ly"]
    half = 0.5 * SPACING * (N_VECTORS - 1)
    return scanpath.hatch((X0, X1, yc - half, yc + half), spacing=SPACING, speed=SPEED,
                          power=POWER)


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    dx = float(RESOLUTIONS[resolution]["dx"])
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    p = path()
    p.write(outdir / "hatch.path")
    tend = p.duration + COOL
    wall, log = run_deck(DECK, {"dx": dx, "path": "hatch.path", "tend": repr(tend),
                                "out": "hatch.dump", **PLATE, **deck_vars},
                         np=np_ranks, cwd=outdir, log="log.hatch", progress=progress)
    return analyse(outdir, dx, p, resolution=resolution, np_ranks=np_ranks, wall=wall,
                   plot=plot)


def analyse(outdir, dx, p, resolution="ci", np_ranks=None, wall=None, plot=True):
    outdir = Path(outdir)
    hist = np.loadtxt(outdir / "hatch.dump.hist")
    cols = ["time", "Tmax", "liquid_mass", "laser_power", "beam_x", "beam_y", "loss_power",
            "dH", "laser_energy", "loss_energy", "boundary_heat", "residual", "length",
            "width", "depth"]
    h = {c: hist[:, k] for k, c in enumerate(cols)}
    start = read_dump(outdir / "hatch.dump.start")[-1][1]
    end = read_dump(outdir / "hatch.dump.end")[-1][1]
    o0, o1 = np.argsort(start["id"]), np.argsort(end["id"])
    n_start, n_end = len(o0), len(o1)
    x0, y0, z0 = (np.asarray(start[c])[o0] for c in ("x", "y", "z"))
    x, y, z = (np.asarray(end[c])[o1] for c in ("x", "y", "z"))
    typ = np.asarray(end["type"])[o1].astype(int)
    melted = (np.asarray(end["f_hub[13]"])[o1] > 0.5) & (typ == 1)
    lz = PLATE["Lz"]
    vec = p.vectors
    ys = sorted(v.y0 for v in vec)
    lo, hi = X0 + 2 * R_LASER, X1 - 2 * R_LASER
    # fused across the hatch: the dx-wide y bins between the outer vectors' axes that
    # hold a melted particle, in every slice of the vectors' middle (their ends 2 r_L
    # away); judged on the particles where they are now and where they were at t = 0
    # (the site whose particle melted), which also counts a site whose melt moved away
    now = hatch_bond(x, y, melted, melted, dx, ys[0], ys[-1], lo, hi, bin_width=BIN)
    sites = hatch_bond(x0, y0, melted, melted, dx, ys[0], ys[-1], lo, hi, bin_width=BIN)
    # the melted layer: y extent of the melted sites of the plate's top layer per slice,
    # and the depth of the deepest melted site below the top face
    top = np.abs(z0 - (lz - 0.5 * dx)) < 0.25 * dx
    widths = []
    for a in np.arange(lo, hi - 0.5 * BIN, BIN):
        s = top & melted & (x0 >= a) & (x0 < a + BIN)
        widths.append(np.ptp(y0[s]) + dx if s.any() else 0.0)
    widths = np.asarray(widths)
    depth = float(lz - z0[melted].min() + 0.5 * dx) if melted.any() else 0.0
    e_laser = float(h["laser_energy"][-1])
    residual = float(h["residual"][-1] / e_laser) if e_laser > 0 else float("nan")
    expect = (1 - K) * p.energy
    dt_max = float(np.diff(h["time"]).max()) if len(h["time"]) > 1 else 0.0
    m = {"np": np_ranks, "dx": dx, "particles": n_start, "particles_lost": n_start - n_end,
         "wall_time_s": wall, "t_end_s": float(h["time"][-1]), "vectors": len(vec),
         "spacing_m": SPACING, "scanned_length_m": p.scanned_length,
         "laser_energy_J": e_laser, "laser_energy_expected_J": expect,
         "laser_energy_rel_error": e_laser / expect - 1,
         "energy_residual_rel": residual, "Tmax_peak_K": float(h["Tmax"].max()),
         "melted_particles": int(melted.sum()),
         "layer_width_um_mean": float(widths.mean() * 1e6),
         "layer_width_um_std": float(widths.std() * 1e6),
         "layer_width_expected_um": ((N_VECTORS - 1) * SPACING) * 1e6,
         "melt_depth_um": depth * 1e6,
         "hatch_coverage_min_now": now["hatch_coverage_min"],
         "hatch_coverage_min_sites": sites["hatch_coverage_min"],
         "hatch_gap_max_dx_now": now["hatch_gap_max_dx"],
         "hatch_slices": now["hatch_slices"]}
    # the laser's energy: the path's (1 - K) P t, within one step's worth at each of the
    # two switches (the history rows are 10 steps apart)
    tol = 2 * (1 - K) * POWER * (dt_max / 10) / expect
    crit = {"energy_residual_rel": {"value": abs(residual), "max": 0.01,
                                    "passed": bool(abs(residual) <= 0.01)},
            "particles_lost": {"value": m["particles_lost"], "max": 0,
                               "passed": m["particles_lost"] == 0},
            "hatch_coverage_min_sites": {"value": sites["hatch_coverage_min"], "min": 1.0,
                                         "passed": bool(sites["hatch_coverage_min"] >= 1.0)},
            "laser_energy_rel_error": {"value": abs(m["laser_energy_rel_error"]), "max": tol,
                                       "passed": bool(abs(m["laser_energy_rel_error"]) <= tol)}}
    files = {"history": str(outdir / "hatch.dump.hist"), "end": str(outdir / "hatch.dump.end"),
             "path": str(outdir / "hatch.path")}
    if plot:
        files["png"] = str(section_png(outdir / "hatch_melted.png", x0, y0, z0, x, y, z,
                                       melted, typ, dx, 0.5 * (X0 + X1), lz, p))
    return {"case": NAME, "resolution": resolution, "metrics": m, "criteria": crit,
            "passed": all(c["passed"] for c in crit.values()), "files": files}


def section_png(png, x0, y0, z0, x, y, z, melted, typ, dx, x_cut, lz, p):
    """Top view of the sites that melted (where each particle was at t = 0) with the
    scan vectors, and the section across the hatch at x = x_cut (where they are now)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7.5), constrained_layout=True)
    top = np.abs(z0 - (lz - 0.5 * dx)) < 0.25 * dx
    a1.scatter(x0[top] * 1e3, y0[top] * 1e3, c=np.where(melted[top], "#d62728", "#c8c8c8"),
               s=12 * (10e-6 / dx) ** 2, marker="s", edgecolors="none")
    for v in p.vectors:
        a1.annotate("", xy=(v.x1 * 1e3, v.y1 * 1e3), xytext=(v.x0 * 1e3, v.y0 * 1e3),
                    arrowprops=dict(arrowstyle="->", color="k", lw=0.8))
    a1.set_aspect("equal")
    a1.set_xlabel("x (mm)")
    a1.set_ylabel("y (mm)")
    a1.set_title("top layer at t = 0: the sites whose particle melted (red), the scan vectors")
    sec = np.abs(x - x_cut) <= 0.5 * dx + 1e-12
    colour = np.where(typ[sec] == 2, "#4d4d4d", np.where(melted[sec], "#d62728", "#b0b0b0"))
    a2.scatter(y[sec] * 1e3, z[sec] * 1e3, c=colour, s=40 * (10e-6 / dx) ** 2,
               edgecolors="none")
    a2.set_aspect("equal")
    a2.set_xlim(0, PLATE["Ly"] * 1e3)      # spatter thrown off the plate is left out
    a2.set_ylim(-3.5 * dx * 1e3, (lz + 40e-6) * 1e3)
    a2.set_xlabel("y (mm)")
    a2.set_ylabel("z (mm)")
    a2.set_title(f"section x = {x_cut * 1e3:.3f} mm at the end: melted (red), not melted "
                 f"(grey), build plate (dark)")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
