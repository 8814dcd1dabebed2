"""Laser spot melting of 304 stainless steel (SPEC 3.3) against the experiment of
He, Fuerschbach & DebRoy (2003) and three SPH results."""

from pathlib import Path

import numpy as np

from ..run import EXAMPLES, continuation, last_step, read_history, read_thermo, run_deck

NAME = "spot_melting"
DESCRIPTION = "melt-pool radius and depth of a 3 ms, 1967 W spot on 304 steel vs experiment"
# deck variables may be overridden (slm verify --var NAME=VALUE)
DECK_VARIABLES = True
DECK = EXAMPLES / "spot_melting" / "in.spot_melting"
# "short": the CI variant's first 1.2 ms (the coarse run reaches the end of the pulse
# with particle shifting but loses particles through the block's faces from 2.24 ms,
# see doc/verification.md); the demo and the fast tier use it
RESOLUTIONS = {"ci": {"dx": 25e-6}, "paper": {"dx": 12.5e-6},
               "short": {"dx": 25e-6, "tend": 1.2e-3}}
# SPEC 3.3: melt-zone radius and depth (mm)
REFERENCE = {"experiment, He et al. 2003": (0.48, 0.26),
             "Russell et al. 2018 (SPH)": (0.46, 0.25),
             "Afrasiabi et al. 2021 (SPH)": (0.43, 0.27),
             "Bykov et al. 2022 (SPH, the paper)": (0.44, 0.27)}
EXP_RADIUS, EXP_DEPTH, PAPER_TMAX = 0.48e-3, 0.26e-3, 3128.0
LXY, LZ = 1.2e-3, 0.4e-3    # the block of the deck (m)
HIST_COLUMNS = ["time", "Tmax", "liquid_mass", "laser_power", "loss_power", "dH",
                "laser_energy", "loss_energy", "kinetic", "residual", "radius", "depth",
                "peak_radius", "peak_depth", "volume", "radius_TL", "depth_TL", "vmax",
                "radius_pool", "depth_pool"]


def table(m):
    def row(name, r, d):
        return (f"{name:38s} {r:10.3f} {r / 0.48 - 1:+7.1%} "
                f"{d:9.3f} {d / 0.26 - 1:+7.1%}")
    rows = [f"{'source':38s} {'radius mm':>10} {'dev':>7} {'depth mm':>9} {'dev':>7}"]
    rows += [row(name, r, d) for name, (r, d) in REFERENCE.items()]
    rows.append(row("USER-SLM, dx = %g um" % (m["dx"] * 1e6), m["radius_mm"], m["depth_mm"]))
    if "pool_radius_mm" in m:
        outside = (" (%d outside)" % m["liquid_outside_pool"]
                   if "liquid_outside_pool" in m else "")
        rows.append(row("  pool without droplets" + outside, m["pool_radius_mm"],
                        m["pool_depth_mm"]))
    if "fusion_radius_mm" in m:
        rows.append(row("  fusion line (to t = %.2f ms)" % (m["t_run_end_s"] * 1e3),
                        m["fusion_radius_mm"], m["fusion_depth_mm"]))
    if "melted_radius_mm" in m:
        rows.append(row("  melted zone at t = %.2f ms (section)" % (m["t_run_end_s"] * 1e3),
                        m["melted_radius_mm"], m["melted_depth_mm"]))
    return "\n".join(rows)


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, **deck_vars):
    cfg = dict(RESOLUTIONS[resolution], **deck_vars)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    # a piece of a long run: --var restart=latest continues from the newest restart file that reads (.a, .b or .c)
    cfg = continuation(outdir, "spot.dump", "log.spot", cfg)
    wall, log = run_deck(DECK, dict(cfg, out="spot.dump"), np=np_ranks, cwd=outdir,
                         log="log.spot", progress=progress)
    return evaluate(outdir, log, cfg, resolution, np_ranks, wall, plot)


def measure_files(outdir, resolution="ci", np_ranks=None, plot=True, **deck_vars):
    """evaluate() of a run already in outdir (slm verify --measure): finished, or the
    pieces of a long one so far; the deck variables as they were given to run() (dx and
    tpulse enter the measurement)."""
    cfg = dict(RESOLUTIONS[resolution], **deck_vars)
    return evaluate(outdir, Path(outdir) / "log.spot", cfg, resolution, np_ranks, None, plot)


def evaluate(outdir, log, cfg, resolution, np_ranks, wall, plot=True):
    """The metrics, criteria and table of a finished run of the deck whose output
    (out=spot.dump) is in OUTDIR, e.g. one started by hand with 'slm run'."""
    outdir = Path(outdir)
    # (--var dx=... comes as a string)
    cfg = dict(cfg, dx=float(cfg["dx"]))
    h = read_history(outdir / "spot.dump.hist")
    hist = {c: h[:, k] for k, c in enumerate(HIST_COLUMNS)}
    th = read_thermo(log)
    # the melt pool at the end of the pulse: the first history row at or after the
    # laser stops (the last row of a run to tend = tpulse, whose last step passes it;
    # the connected pool's radius changes by up to 0.04 mm between rows, so a row
    # before it would not be the same figure); a run that goes on cooling
    # (tend > tpulse) also gives the fusion line
    tpulse = float(cfg.get("tpulse", 3e-3))
    after = np.nonzero(hist["time"] >= tpulse * (1 - 1e-9))[0]
    end = int(after[0]) if len(after) else len(hist["time"]) - 1
    m = {"np": np_ranks, "dx": cfg["dx"], "deposit": str(cfg.get("deposit", "exact")), "particles": int(th["Atoms"][-1]) if "Atoms" in th else None,
         "wall_time_s": wall, "steps": last_step(log, th), "t_end_s": float(hist["time"][end]),
         "radius_mm": float(hist["radius"][end] * 1e3), "depth_mm": float(hist["depth"][end] * 1e3),
         "peak_radius_mm": float(hist["peak_radius"][end] * 1e3),
         "peak_depth_mm": float(hist["peak_depth"][end] * 1e3),
         "pool_volume_mm3": float(hist["volume"][end] * 1e9),
         "radius_TL_mm": float(hist["radius_TL"][end] * 1e3),
         "depth_TL_mm": float(hist["depth_TL"][end] * 1e3),
         # compute slm/meltpool pool connected: the liquid without the droplets
         "pool_radius_mm": float(hist["radius_pool"][end] * 1e3),
         "pool_depth_mm": float(hist["depth_pool"][end] * 1e3),
         "max_speed_m_s": float(hist["vmax"].max()),
         "Tmax_end_K": float(hist["Tmax"][end]), "Tmax_peak_K": float(hist["Tmax"].max()),
         "laser_energy_J": float(hist["laser_energy"][end]),
         "loss_energy_J": float(hist["loss_energy"][-1]),
         "kinetic_energy_end_J": float(hist["kinetic"][end]),
         "t_run_end_s": float(hist["time"][-1]),
         "energy_residual_rel": float(abs(hist["residual"][-1]) / hist["laser_energy"][-1])}
    if end < len(hist["time"]) - 1:
        # the fusion line that a section after the pulse shows (the experiment's
        # measure) bounds every pool of the run: its radius and depth are the largest
        # of the connected pool's over the history (pulse and cooling)
        m["fusion_radius_mm"] = float(hist["radius_pool"].max() * 1e3)
        m["fusion_depth_mm"] = float(hist["depth_pool"].max() * 1e3)
        m["fusion_depth_time_s"] = float(hist["time"][np.argmax(hist["depth_pool"])])
    if m["particles"] is None:
        m.pop("particles")
    else:
        # the deck fills the block with a simple cubic lattice: that many at the start
        m["particles_lost"] = round(LXY / cfg["dx"]) ** 2 * round(LZ / cfg["dx"]) - m["particles"]
    end_dump = outdir / "spot.dump.end"
    if end_dump.is_file():
        from ..meltpool import connected_pool
        from ..run import read_dump
        f = read_dump(end_dump)[-1][1]
        xyz = np.c_[f["x"], f["y"], f["z"]]
        # clusters linked within h, measured from the beam axis and the block's top
        geom = dict(link=float(cfg.get("hfac", 1.5)) * cfg["dx"], axis=(0.5 * LXY, 0.5 * LXY),
                    top=LZ, spacing=cfg["dx"])
        # the liquid particles outside the pool at the end: droplets
        m["liquid_outside_pool"] = connected_pool(xyz, f["f_hub[4]"] > 0.5, **geom)["outside"]
        if "f_hub[13]" in f:
            # what has melted so far (peak f_L > 0.5; solidified or still liquid) as a
            # section of the spot shows it: the cluster under the beam, its radius at
            # and below the original top face (the rim piled up above it and droplets
            # landed on it are not the fusion line)
            mz = connected_pool(xyz, f["f_hub[13]"] > 0.5, radius_below=LZ, **geom)
            m["melted_radius_mm"] = mz["radius"] * 1e3
            m["melted_depth_mm"] = mz["depth"] * 1e3
            m["melted_particles"] = mz["particles"]
    # against the experiment: all liquid, the connected pool, the fusion line, the
    # melted zone
    for pre in ("", "pool_", "fusion_", "melted_"):
        if pre + "radius_mm" in m:
            m[pre + "radius_deviation"] = m[pre + "radius_mm"] / (EXP_RADIUS * 1e3) - 1
            m[pre + "depth_deviation"] = m[pre + "depth_mm"] / (EXP_DEPTH * 1e3) - 1
    m["Tmax_deviation_vs_paper"] = m["Tmax_peak_K"] / PAPER_TMAX - 1
    crit = {"energy_residual_rel": {"value": m["energy_residual_rel"], "max": 5e-3,
                                    "passed": m["energy_residual_rel"] <= 5e-3},
            "melt_pool_exists": {"value": m["depth_mm"], "min": 1e-9,
                                 "passed": m["depth_mm"] > 0.0}}
    if resolution == "paper":
        # the experiment's pool is the fusion line of a section: droplets thrown out of
        # the pool are not part of it, so the goal applies to the connected pool
        for k in ("pool_radius_deviation", "pool_depth_deviation"):
            crit[k] = {"value": abs(m[k]), "max": 0.05, "passed": abs(m[k]) <= 0.05}
    files = {"history": str(outdir / "spot.dump.hist"), "log": str(log)}
    # (a run that crashed, measured with --measure, has no end dump: no section then)
    if plot and end_dump.is_file():
        from ..meltpool import cross_section_png
        # the x-z section through the beam axis: the particle row just beside it (the
        # axis lies between two rows); T clipped above the hottest pool the paper reports,
        # since lone droplets in the beam, which absorb and cannot conduct, run hotter
        rexp, dexp = REFERENCE["experiment, He et al. 2003"]
        sections = [("cross_section", "spot_cross_section.png", "isotherm", "f_hub[4]",
                     "outline T = T_L")]
        if "melted_radius_mm" in m:
            # the same section with the outline of what has melted: the fusion line
            sections.append(("melted_section", "spot_melted_section.png", "liquid",
                             "f_hub[13]", "outline: has melted"))
        for key, png, criterion, phase, outline in sections:
            cs = cross_section_png(outdir / "spot.dump.end", outdir / png, plane="y",
                                   value=0.5 * (LXY + cfg["dx"]), criterion=criterion,
                                   phase=phase, liquidus=1727.0, h=1.5 * cfg["dx"],
                                   tmax=3500.0, top=LZ, axis=(0.5 * LXY, 0.5 * LXY),
                                   reference={"radius": rexp * 1e-3, "depth": dexp * 1e-3,
                                              "centre": 0.5 * LXY, "top": LZ,
                                              "label": f"experiment {rexp} x {dexp} mm"},
                                   title=f"spot melting, t = {m['t_run_end_s']*1e3:.2f} ms, "
                                   f"dx = {cfg['dx']*1e6:g} um; {outline}")
            files[key] = str(cs["png"])
    res = {"case": NAME, "resolution": resolution, "metrics": m,
           "reference": {k: {"radius_mm": r, "depth_mm": d} for k, (r, d) in REFERENCE.items()},
           "criteria": crit, "passed": all(c["passed"] for c in crit.values()), "files": files}
    res["table"] = table(m)
    return res
