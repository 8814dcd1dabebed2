"""Laser track over a powder layer on a substrate (SPEC 3.4): the melt-track width,
depth and the fraction of powder melted at 0.7 ms, for uniform 25 um grains and for
grains of 17-25 um."""

import re
from pathlib import Path

import numpy as np

from ..run import EXAMPLES, continuation, last_step, log_runs, read_dump, read_history, read_thermo, run_deck

NAME = "powder_track"
DESCRIPTION = "laser track (150 W, 0.7 m/s) over a powder layer: track width, depth, melted powder"
# deck variables may be overridden (slm verify --var NAME=VALUE)
DECK_VARIABLES = True
DECK = EXAMPLES / "powder_track" / "in.powder_track"
# SPEC 3.4: substrate 0.5 x 0.16 x 0.04 mm; the layer thickness is our decision (30 um:
# one 25 um grain with the recoater's clearance); dx = 2 um gives the paper's ~525 000
# particles, 10 um is the CI variant (a 25 um grain is then about 8 particles; the
# 17-25 um powder needs dx <= 8.5 um, half its smallest grain)
GEOMETRY = {"box": (0.5e-3, 0.16e-3), "layer": 30e-6, "substrate": 40e-6}
POWDERS = {"uniform": 25e-6, "range": (17e-6, 25e-6)}
# the CI variant keeps c_s = 20 m/s: at dx = 10 um c_s = 60 m/s changed neither the
# substrate's melt nor the melt speed (doc/verification.md) and takes three times the steps
RESOLUTIONS = {"ci": {"dx": 10e-6, "powder": "uniform", "cs": 20},
               "ci_range": {"dx": 8e-6, "powder": "range"},
               "medium": {"dx": 5e-6, "powder": "uniform"},
               "medium_range": {"dx": 5e-6, "powder": "range"},
               "paper": {"dx": 2e-6, "powder": "uniform", "skin": 0.5},
               "paper_range": {"dx": 2e-6, "powder": "range", "skin": 0.5}}
R_LASER, SPEED, X0 = 0.03e-3, 0.7, 0.0
SNAPSHOTS_US = (200, 400, 700)
HIST_COLUMNS = ["time", "Tmax", "liquid_mass", "laser_power", "loss_power", "dH",
                "laser_energy", "loss_energy", "kinetic", "residual", "length", "width",
                "depth", "vmax", "vmax_bulk", "mach", "compression"]
BIN = 10e-6    # width of the slices along the track in which the width is measured (m)


def peak_liquid_fraction(path):
    """Largest liquid fraction of every particle over the frames of the melt record
    (dump of id f_hub[3]): sorted ids, their peak f_L, and the particle count of the
    first frame."""
    text = Path(path).read_text()
    ids, peak = None, None
    for frame in text.split("ITEM: TIMESTEP")[1:]:
        body = frame.split("ITEM: ATOMS", 1)[1].split("\n", 1)[1]
        a = np.array(body.split(), float).reshape(-1, 2)
        order = np.argsort(a[:, 0], kind="stable")
        fid, fl = a[order, 0].astype(np.int64), a[order, 1]
        if ids is None:
            ids, peak, n0 = fid, fl, len(fid)
            continue
        if fid.shape != ids.shape or np.any(fid != ids):
            # particles are never created or deleted here (thermo lost error)
            raise RuntimeError(f"{path}: the set of particles changed between frames")
        peak = np.maximum(peak, fl)
    return ids, peak, n0


def band_width(y, z, melted, dx, box_y, top=3):
    """Total width of the y columns (width about dx, periodic over box_y) whose surface
    melted (at least 2 of the column's ``top`` = 3 highest particles), and whether every
    column did (the melt has then reached the box's sides). Unlike the extent of the
    melted particles it ignores a few melted particles beside the track (spatter that
    landed, a melted grain at the side: one particle cannot turn a column), and it
    follows the surface wherever the melt has moved it: where the melt was pushed away
    down to solid that never melted, that column does not count."""
    nb = max(1, int(round(box_y / dx)))
    col = np.floor(np.mod(y, box_y) / box_y * nb).astype(int) % nb
    order = np.lexsort((-z, col))    # by column, highest first
    col, hot = col[order], melted[order]
    first = np.searchsorted(col, np.arange(nb))
    rank = np.arange(len(col)) - first[col]    # 0 for the highest of its column
    surface = rank < top
    total = np.bincount(col[surface], minlength=nb)
    on = (total > 0) & (2 * np.bincount(col[surface & hot], minlength=nb) > total)
    return on.sum() * box_y / nb, bool(on.all())


def _by_id(end, ids):
    """x, y, z and type of a dump frame in the order of the melt record's ids."""
    order = np.argsort(end["id"])
    fid = end["id"][order].astype(np.int64)
    if fid.shape != ids.shape or np.any(fid != ids):
        raise RuntimeError("the end state and the melt record hold different particles")
    x, y, z = (np.asarray(end[c])[order] for c in ("x", "y", "z"))
    return x, y, z, np.asarray(end["type"])[order].astype(int)


PEAK = "f_hub[13]"    # fix slm's peak liquid fraction (doc/fix_slm.md)


def beam_x(t):
    """The beam's x at time t (the scan starts at X0 at t = 0)."""
    return X0 + SPEED * float(t)


def end_state(outdir):
    """What the measurements of a finished run read from its folder: the snapshots
    (by time), the sorted ids, their peak f_L and the particle count at the start, the
    last snapshot's frame and the beam's x at its time. The peak is the last
    snapshot's column of fix slm; runs of earlier versions have a melt record of f_L
    every few steps instead (meltevery), whose count is its first frame's."""
    outdir = Path(outdir)
    snaps = sorted(outdir.glob("track.dump.*us"), key=lambda p: int(re.findall(r"(\d+)us$", p.name)[0]))
    if not snaps:
        raise FileNotFoundError(f"no snapshot track.dump.<t>us in {outdir} (the deck writes them "
                                "at 0.2, 0.4 and 0.7 ms and where a piece stops at its walltime)")
    end = read_dump(snaps[-1])[-1][1]
    if PEAK in end:
        order = np.argsort(end["id"], kind="stable")
        ids, peak = end["id"][order].astype(np.int64), np.asarray(end[PEAK])[order]
        n_start = len(read_dump(outdir / "track.dump")[0][1]["id"])
    else:
        ids, peak, n_start = peak_liquid_fraction(outdir / "track.dump.melt")
    return snaps, ids, peak, n_start, end, beam_x(end["time"])


def _extent(y, sel, dx):
    """y extent of the selected particles + dx (0 when none)."""
    return np.ptp(y[sel]) + dx if sel.any() else 0.0


def _slices(x0, r_laser, x_beam, bin_width):
    """The measured stretch of the track, x0 + 2 r_L to x_beam - 2 r_L, and its slices."""
    lo, hi = x0 + 2 * r_laser, x_beam - 2 * r_laser
    return lo, hi, np.arange(lo, hi + 0.5 * bin_width, bin_width)


PLATE_TYPE = 3    # the build plate's particles (examples/powder_track: held solid, never melt)


def column_tops(x, y, z, dx):
    """Indices of the highest particle of each dx column (x, y)."""
    col = np.c_[np.floor(x / dx), np.floor(y / dx)].astype(np.int64)
    order = np.lexsort((-z, col[:, 1], col[:, 0]))
    if not len(order):
        return order
    c = col[order]
    return order[np.r_[True, np.any(c[1:] != c[:-1], axis=1)]]


def centre_heights(x, y, z, typ, dx, yc, edges, half_width):
    """The solidified track's top along its centre line, per slice (edges along x): the
    median over the dx columns (x, y) with |y - yc| < half_width of each column's highest
    particle, as height above the substrate's top face z = 0 (NaN for a slice without
    columns), and the number of those columns whose highest particle is the build
    plate's: the melt has left nothing of the substrate or the powder above it. A few
    spatter particles above a column do not move the median."""
    top = column_tops(x, y, z, dx)
    top = top[np.abs(y[top] - yc) < half_width]
    heights, bare = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        t = top[(x[top] >= a) & (x[top] < b)]
        heights.append(float(np.median(z[t])) if t.size else float("nan"))
        bare.append(int(np.count_nonzero(typ[t] == PLATE_TYPE)))
    return np.asarray(heights), np.asarray(bare)


def track_metrics(end, ids, peak, dx, x_beam, yc, x0=X0, r_laser=R_LASER, bin_width=BIN,
                  box_y=GEOMETRY["box"][1]):
    """Melt-track metrics from the end state (a dump frame) and the peak f_L.

    Slices of width bin_width along x between x0 + 2 r_L and x_beam - 2 r_L (the
    start and the pool under the beam left out). A particle has melted when its
    peak liquid fraction exceeded 1/2 (the model's phase switch). Per slice: the
    widths (y extent of the melted particles + dx, of all and of the substrate's), the
    band widths (band_width of the surface of all particles and of the substrate's;
    band_saturated counts the bands in which every column melted), the
    depth below the substrate's top, and the track's height on its centre line
    (centre_heights within r_L/2 of it; plate_exposed_columns counts the columns
    there whose top is the bare build plate)."""
    x, y, z, typ = _by_id(end, ids)
    melted = peak > 0.5
    powder = typ == 2
    substrate = ~powder
    lo, hi, edges = _slices(x0, r_laser, x_beam, bin_width)
    widths, sub_widths, depths, gaps = [], [], [], 0
    bands, sub_bands, saturated = [], [], 0
    for a, b in zip(edges[:-1], edges[1:]):
        inside = (x >= a) & (x < b)
        s = melted & inside
        ss = s & substrate
        for out, sel in ((bands, inside), (sub_bands, inside & substrate)):
            w, full = band_width(y[sel], z[sel], melted[sel], dx, box_y)
            out.append(w)
            saturated += int(full)
        if not ss.any():
            gaps += 1          # nothing of the substrate melted here: the track is broken
        widths.append(_extent(y, s, dx))
        sub_widths.append(_extent(y, ss, dx))
        # depth of the melted substrate below its top face z = 0
        depths.append(max(0.0, -(z[ss].min() - 0.5 * dx)) if ss.any() else 0.0)
    widths, sub_widths, depths, bands, sub_bands = map(
        np.asarray, (widths, sub_widths, depths, bands, sub_bands))
    swath = powder & (np.abs(y - yc) <= r_laser) & (x >= lo) & (x < hi)
    heights, bare = centre_heights(x, y, z, typ, dx, yc, edges, 0.5 * r_laser)

    def um(f, a):
        # NaN before the beam has left a measured slice behind it (an early tend)
        return float(f(a) * 1e6) if a.size else float("nan")
    return {
        "slices": len(widths), "slice_width_m": bin_width,
        "track_width_mean_um": um(np.mean, widths),
        "track_width_std_um": um(np.std, widths),
        "substrate_melt_width_mean_um": um(np.mean, sub_widths),
        "substrate_melt_width_std_um": um(np.std, sub_widths),
        "track_band_width_mean_um": um(np.mean, bands),
        "track_band_width_std_um": um(np.std, bands),
        "substrate_band_width_mean_um": um(np.mean, sub_bands),
        "substrate_band_width_std_um": um(np.std, sub_bands),
        "band_saturated": int(saturated),
        "melt_depth_mean_um": um(np.mean, depths),
        "melt_depth_max_um": um(np.max, depths),
        "track_gaps": int(gaps),
        "track_height_mean_um": um(np.mean, heights),
        "track_height_std_um": um(np.std, heights),
        "track_height_min_um": um(np.min, heights),
        "plate_exposed_columns": int(bare.sum()),
        "powder_melted_fraction": float(melted[powder].sum() / max(1, powder.sum())),
        "powder_melted_fraction_in_beam_swath": float(melted[swath].sum() / max(1, swath.sum())),
    }, {"widths": widths, "edges": edges}


def _clusters(points, dx):
    """Connected clusters of points closer than 1.5 dx: (number, label per point)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree
    pairs = cKDTree(points).query_pairs(1.5 * dx, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                       shape=(len(points), len(points)))
    return connected_components(graph, directed=False)


def _pool_and_drops(frame, dx):
    """Masks of a snapshot's liquid (f_L > 1/2) in clusters (1.5 dx) that hold a solid
    particle, the pool, and in liquid-only clusters, the detached drops; the cluster
    label of every particle."""
    x = np.c_[frame["x"], frame["y"], frame["z"]]
    liquid = frame["f_hub[3]"] > 0.5
    _, lab = _clusters(x, dx)
    drop = liquid & ~np.isin(lab, np.unique(lab[~liquid]))
    return liquid & ~drop, drop, lab


def pool_flow(frame, dx, cell=10e-6, min_count=8):
    """The pool's coherent flow against its particle noise (snapshot as in drop_stats):
    the pool's particles binned in cubes of side ``cell``; in cubes of at least
    ``min_count`` of them, the speed of the cube's mean velocity and each particle's
    deviation from it. Medians and 90th percentiles over those particles (m/s), and the
    number of cubes."""
    pool = _pool_and_drops(frame, dx)[0]
    x = np.c_[frame["x"], frame["y"], frame["z"]][pool]
    v = np.c_[frame["vx"], frame["vy"], frame["vz"]][pool]
    _, inv, cnt = np.unique(np.floor(x / cell).astype(np.int64), axis=0,
                            return_inverse=True, return_counts=True)
    inv = inv.ravel()
    mean = np.stack([np.bincount(inv, v[:, c]) / cnt for c in range(3)], axis=1)
    ok = cnt[inv] >= min_count
    coherent = np.linalg.norm(mean[inv][ok], axis=1)
    noise = np.linalg.norm(v[ok] - mean[inv][ok], axis=1)
    out = {"cells": int((cnt >= min_count).sum())}
    for name, a in (("coherent", coherent), ("fluctuation", noise)):
        out[f"{name}_median"] = float(np.median(a)) if a.size else None
        out[f"{name}_p90"] = float(np.percentile(a, 90)) if a.size else None
    return out


def surface_profile(frame, dx, x_beam, yc, half_width=10e-6, bin_width=5e-6,
                    behind=100e-6, ahead=50e-6):
    """The top surface along the track's centre line: the highest particle of each dx
    column (x, y) with |y - yc| < half_width, averaged in bins of bin_width from
    x_beam - behind to x_beam + ahead. Arrays, over the bins that hold columns: the
    bin's mean x - x_beam, T and z of the surface, and |dT/dx| (finite differences
    between the bins)."""
    x, y, z, T = frame["x"], frame["y"], frame["z"], frame["f_hub[2]"]
    top = column_tops(x, y, z, dx)
    top = top[np.abs(y[top] - yc) < half_width]
    edges = np.arange(x_beam - behind, x_beam + ahead + 0.5 * bin_width, bin_width)
    k = np.digitize(x[top], edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    n = np.bincount(k[ok], minlength=len(edges) - 1)
    has = n > 0
    tb = np.bincount(k[ok], T[top][ok], minlength=len(n))[has] / n[has]
    zb = np.bincount(k[ok], z[top][ok], minlength=len(n))[has] / n[has]
    xr = np.bincount(k[ok], x[top][ok], minlength=len(n))[has] / n[has] - x_beam
    grad = np.abs(np.gradient(tb, xr)) if len(xr) > 1 else np.zeros(len(xr))
    return xr, tb, zb, grad


def pool_drift(frame, dx, x_beam, yc, half_width=15e-6, bin_width=20e-6, behind=120e-6,
               ahead=40e-6):
    """How the melt moves along the track near the beam: the liquid (f_L > 1/2) within
    half_width of the centre line, in bins of bin_width from x_beam - behind to x_beam +
    ahead. Rows (x - x_beam at the bin's start, liquid particles, their mean vx, the
    mean vx of those at the top of their dx column, of the others). The Marangoni stress
    of d sigma/dT < 0 drives the surface from the beam backwards (vx < 0 behind it); a
    bulk that moves forward at about the scan speed is a mass of melt carried along
    with the beam."""
    x, y, z, vx, fl = (np.asarray(frame[c]) for c in ("x", "y", "z", "vx", "f_hub[3]"))
    top = np.zeros(len(x), bool)
    top[column_tops(x, y, z, dx)] = True
    liq = (fl > 0.5) & (np.abs(y - yc) < half_width)
    def mean(sel):
        return float(vx[sel].mean()) if sel.any() else float("nan")
    rows = []
    for a in np.arange(x_beam - behind, x_beam + ahead - 0.5 * bin_width, bin_width):
        s = liq & (x >= a) & (x < a + bin_width)
        if s.any():
            rows.append((float(a - x_beam), int(s.sum()), mean(s), mean(s & top), mean(s & ~top)))
    return rows


def drift_metrics(frame, dx, x_beam, yc, behind=100e-6):
    """The range of the melt's bulk vx (pool_drift, below the surface) over the 20 um
    bins from x_beam - behind to the beam: near the scan speed, the melt is carried
    along with the beam. None for a frame without velocities or melt there."""
    if "vx" not in frame or "f_hub[3]" not in frame:
        return {"melt_bulk_vx_min_m_s": None, "melt_bulk_vx_max_m_s": None}
    v = [vb for _, _, _, _, vb in pool_drift(frame, dx, x_beam, yc, behind=behind, ahead=0.0)
         if np.isfinite(vb)]
    return {"melt_bulk_vx_min_m_s": float(min(v)) if v else None,
            "melt_bulk_vx_max_m_s": float(max(v)) if v else None}


def drop_stats(frame, dx, rho0=8020.0, beta=1.06e-5, t_ref=298.0):
    """The liquid of a snapshot (write_dump of the deck: c_rho, f_hub[2] = T,
    f_hub[3] = f_L), split into the pool (clusters of particles closer than 1.5 dx
    that hold a solid particle) and detached drops (liquid-only clusters): their count
    and size, speeds and compression rho/rho0(T) - 1, rho0(T) = rho0 [1 - beta (T - T_ref)]
    as in the deck's equation of state."""
    pool, drop, lab = _pool_and_drops(frame, dx)
    comp = frame["c_rho"] / (rho0 * (1.0 - beta * (frame["f_hub[2]"] - t_ref))) - 1.0
    speed = np.sqrt(frame["vx"] ** 2 + frame["vy"] ** 2 + frame["vz"] ** 2)
    out = {"drops": int(np.unique(lab[drop]).size), "drop_particles": int(drop.sum()),
           "pool_particles": int(pool.sum())}
    for name, sel in (("drop", drop), ("pool", pool)):
        some = sel.any()
        for q, f in (("median", np.median), ("p90", lambda a: np.percentile(a, 90)),
                     ("max", np.max)):
            out[f"{name}_compression_{q}"] = float(f(comp[sel])) if some else None
            out[f"{name}_speed_{q}"] = float(f(speed[sel])) if some else None
    return out


def extent_parts(end, ids, peak, dx, x_beam, x0=X0, r_laser=R_LASER, bin_width=BIN, layers=4):
    """Where the substrate melt extent of track_metrics comes from (means over its slices,
    in m; stray per slice). ``core``: the extent of the largest connected cluster of
    melted substrate particles (neighbours closer than 1.5 dx) over the measured
    stretch, that is without melted particles detached from the pool; ``stray``: melted
    substrate particles outside that cluster; ``q``: the width between the 2nd and 98th
    percentiles of y, + dx; ``raised``: the extent of those now above the substrate's top
    face z = 0 (pushed up by the melt); ``layer_k``: of those in the end state's depth
    layer -(k+1) dx <= z < -k dx. ``clusters``: the number of connected clusters."""
    x, y, z, typ = _by_id(end, ids)
    lo, hi, edges = _slices(x0, r_laser, x_beam, bin_width)
    ms = (peak > 0.5) & (typ != 2) & (x >= lo) & (x < hi)
    idx = np.flatnonzero(ms)
    core = np.zeros(len(x), bool)
    ncl = 0
    if idx.size:
        ncl, lab = _clusters(np.c_[x[idx], y[idx], z[idx]], dx)
        core[idx[lab == np.bincount(lab).argmax()]] = True
    ext = lambda m: _extent(y, m, dx)
    keys = ["core", "stray", "q", "raised"] + [f"layer_{k}" for k in range(layers)]
    rows = {k: [] for k in keys}
    for a, b in zip(edges[:-1], edges[1:]):
        inside = (x >= a) & (x < b)
        s = ms & inside
        rows["core"].append(ext(core & inside))
        rows["stray"].append(float(s.sum() - (core & inside).sum()))
        rows["q"].append(np.percentile(y[s], 98) - np.percentile(y[s], 2) + dx if s.any() else 0.0)
        rows["raised"].append(ext(s & (z >= 0)))
        for k in range(layers):
            rows[f"layer_{k}"].append(ext(s & (z < -k * dx) & (z >= -(k + 1) * dx)))
    out = {k: float(np.mean(v)) for k, v in rows.items()}
    out["clusters"] = int(ncl)
    return out


def field_png(path, png, yc, dx, title):
    """Temperature field: top view (the highest particle of each column on top) and
    the section through the track axis, framed on the bed (the substrate's footprint,
    from below the plate to three layer thicknesses above the substrate): spatter
    thrown millimetres away would otherwise shrink the bed to a few pixels; the title
    counts the particles outside the frame."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    f = read_dump(path)[-1][1]
    x, y, z, T = f["x"] * 1e3, f["y"] * 1e3, f["z"] * 1e3, f["f_hub[2]"]
    (lx, ly), pad = (v * 1e3 for v in GEOMETRY["box"]), 2 * dx * 1e3
    xlim, ylim = (-pad, lx + pad), (-pad, ly + pad)
    # the substrate's top is z = 0; the build plate is three layers of particles below it
    zlim = (-(GEOMETRY["substrate"] + 4 * dx) * 1e3, 3 * GEOMETRY["layer"] * 1e3)
    out = int(np.sum((x < xlim[0]) | (x > xlim[1]) | (y < ylim[0]) | (y > ylim[1])
                     | (z < zlim[0]) | (z > zlim[1])))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6.5), constrained_layout=True)
    o = np.argsort(z)
    kw = dict(cmap="inferno", vmin=298, vmax=max(2000.0, float(np.percentile(T, 99.9))))
    s = 2.0 * (dx / 5e-6) ** 2
    sc = a1.scatter(x[o], y[o], c=T[o], s=s, **kw)
    a1.set(xlim=xlim, ylim=ylim, aspect="equal", ylabel="y (mm)")
    a1.set_title(title + f": top view ({out} spatter particles outside the frame)")
    sec = np.abs(f["y"] - yc) <= 0.5 * dx + 1e-12
    a2.scatter(x[sec], z[sec], c=T[sec], s=4 * s, **kw)
    a2.set(xlim=xlim, ylim=zlim, aspect="equal", xlabel="x (mm)", ylabel="z (mm)")
    a2.set_title("section through the track axis")
    fig.colorbar(sc, ax=(a1, a2), label="T (K)", shrink=0.8)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def run(resolution="ci", np_ranks=2, outdir=".", plot=True, progress=None, seed=1, **deck_vars):
    from .. import powder as pw
    cfg = dict(RESOLUTIONS[resolution])
    kind = cfg.pop("powder")
    cfg.update(deck_vars)
    dx = float(cfg["dx"])
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    layer = pw.generate(box=GEOMETRY["box"], layer=GEOMETRY["layer"], dx=dx,
                        diameters=POWDERS[kind], seed=seed, substrate=GEOMETRY["substrate"],
                        headroom=GEOMETRY["layer"])
    layer.write_data(outdir / "powder.data")
    layer.write_json(outdir / "powder.json")
    # a piece of a long run: --var restart=latest continues from the newest restart file that reads (.a, .b or .c)
    cfg = continuation(outdir, "track.dump", "log.track", cfg)
    wall, log = run_deck(DECK, dict(cfg, data="powder.data", out="track.dump"), np=np_ranks,
                         cwd=outdir, log="log.track", progress=progress)
    return measure(outdir, resolution=resolution, np_ranks=np_ranks, wall=wall, plot=plot)


def pieces_wall_time(outdir):
    """Sum of the wall times of all pieces of a run (log.track and the kept
    log.track.1, .2, ...): LAMMPS's "Total wall time" of each log; for a killed piece,
    which wrote no total, its runs' loop times plus the last elapsed time (thermo
    `cpu`) of the run it was killed in, so setup times are missing then (a lower
    bound; None without any log that gives a time)."""
    total, found = 0.0, False
    for p in Path(outdir).glob("log.track*"):
        text = p.read_text(errors="replace")
        hms = re.findall(r"^Total wall time: (\d+):(\d+):(\d+)", text, re.M)
        if hms:
            total += sum(3600 * int(h) + 60 * int(mi) + int(se) for h, mi, se in hms)
            found = True
            continue
        # the finished runs' loop times, and the CPU column of the run it was killed in
        runs = log_runs(text)
        loops = [r["loop_time"] for r in runs if r["loop_time"] is not None]
        cpu = None
        if runs and runs[-1]["loop_time"] is None and runs[-1]["rows"] and "CPU" in runs[-1]["header"]:
            cpu = runs[-1]["rows"][-1][runs[-1]["header"].index("CPU")]
        if loops or cpu is not None:
            total += sum(loops) + (cpu or 0.0)
            found = True
    return total if found else None


def pieces_step_costs(outdir):
    """Every thermo interval of every piece (log.track*): (first step, steps, seconds
    of wall time), from the thermo `cpu` column within each run, sorted by step. A step
    range that two pieces both ran (a continuation from an older restart file) keeps
    the later piece's interval."""
    rows = {}
    logs = sorted(Path(outdir).glob("log.track*"),
                  key=lambda p: (p.name == "log.track", int(p.suffix[1:]) if p.suffix[1:].isdigit() else 0))
    for p in logs:
        for r in log_runs(p.read_text(errors="replace")):
            if not r["header"] or "CPU" not in r["header"] or "Step" not in r["header"]:
                continue
            k, c = r["header"].index("Step"), r["header"].index("CPU")
            for a, b in zip(r["rows"], r["rows"][1:]):
                if b[k] > a[k]:
                    rows[int(a[k])] = (int(b[k] - a[k]), float(b[c] - a[c]))
    return [(s, n, w) for s, (n, w) in sorted(rows.items())]


def undisturbed_wall_time(costs, window=10, factor=1.5):
    """The loop's wall time of a run in pieces without the time other jobs took from
    it: each interval's seconds per step against the median of the 2 window
    neighbouring intervals (by step); an interval slower than factor times that median
    (the run paused or starved by another job) counts at the median. Returns the sum,
    the number of intervals replaced and the time they stood for (setup, the snapshots'
    writes and each piece's partial last interval are not in the intervals)."""
    if not costs:
        return None, 0, 0.0
    per = np.array([w / n for _, n, w in costs])
    steps = np.array([n for _, n, _ in costs])
    total, replaced, extra = 0.0, 0, 0.0
    for i in range(len(per)):
        lo, hi = max(0, i - window), min(len(per), i + window + 1)
        ref = float(np.median(np.r_[per[lo:i], per[i + 1:hi]])) if hi - lo > 1 else per[i]
        if per[i] > factor * ref:
            total += ref * steps[i]
            replaced += 1
            extra += (per[i] - ref) * steps[i]
        else:
            total += per[i] * steps[i]
    return float(total), replaced, float(extra)


def measure_files(outdir, resolution="ci", np_ranks=None, plot=True, **deck_vars):
    """measure() of a run already in outdir (slm verify --measure), finished or the
    pieces of a long one so far. Everything it needs is in the folder (dx and the powder
    in powder.json), so deck variables change nothing here."""
    return measure(outdir, resolution=resolution, np_ranks=np_ranks, plot=plot)


def measure(outdir, resolution=None, np_ranks=None, wall=None, plot=True):
    """The metrics and criteria of a run in outdir from its files (powder.json, the
    history, the log and the snapshots): what run() returns, also for a run finished
    in pieces or one whose deck stopped after its last snapshot."""
    import json
    outdir = Path(outdir)
    rep = json.loads((outdir / "powder.json").read_text())
    dx, seed = float(rep["input"]["dx"]), int(rep["input"]["seed"])
    kind = "uniform" if rep["input"]["sizes"]["kind"] == "single" else "range"
    log = outdir / "log.track"
    h = read_history(outdir / "track.dump.hist")
    hist = {c: h[:, k] for k, c in enumerate(HIST_COLUMNS)}
    th = read_thermo(log)
    snaps, ids, peak, n_start, end, x_beam = end_state(outdir)
    t_end = float(end["time"])    # the end state's time (the history has every 10th step)
    yc = 0.5 * (rep["box"]["y"][1] - rep["box"]["y"][0])
    tm, _ = track_metrics(end, ids, peak, dx, x_beam, yc)
    undisturbed = undisturbed_wall_time(pieces_step_costs(outdir))
    m = {"np": np_ranks, "dx": dx, "powder": kind, "seed": seed,
         "particles": int(rep["n_particles"]), "grains": int(rep["n_grains"]),
         "layer_solid_fraction": float(rep["layer_fraction"]),
         "bed_packing_fraction": (None if rep["bed_packing_fraction"] is None
                                  else float(rep["bed_packing_fraction"])),
         "wall_time_s": wall, "wall_time_pieces_s": pieces_wall_time(outdir),
         "wall_time_undisturbed_s": undisturbed[0], "intervals_disturbed": undisturbed[1],
         "wall_time_disturbed_extra_s": undisturbed[2],
         "steps": last_step(log, th), "t_end_s": t_end,
         "Tmax_peak_K": float(hist["Tmax"].max()), "max_speed_m_s": float(hist["vmax"].max()),
         "max_melt_speed_m_s": float(hist["vmax_bulk"].max()),
         "melt_speed_median_m_s": float(np.median(hist["vmax_bulk"])),
         # the liquid's largest |rho/rho0(T) - 1| (fix slm/dt): median over time, peak
         "compression_median": float(np.median(hist["compression"])),
         "compression_max": float(hist["compression"].max()),
         "laser_energy_J": float(hist["laser_energy"][-1]),
         "loss_energy_J": float(hist["loss_energy"][-1]),
         "energy_residual_rel": float(abs(hist["residual"][-1]) / hist["laser_energy"][-1]),
         "lost_particles": int(n_start - len(end["id"]))}
    m.update(tm)
    m.update(drift_metrics(end, dx, x_beam, yc))
    crit = {"energy_residual_rel": {"value": m["energy_residual_rel"], "max": 0.01,
                                    "passed": m["energy_residual_rel"] <= 0.01},
            "no_particle_lost": {"value": m["lost_particles"], "max": 0,
                                 "passed": m["lost_particles"] == 0},
            "powder_melted": {"value": m["powder_melted_fraction"], "min": 1e-12,
                              "passed": m["powder_melted_fraction"] > 0.0},
            "track_continuous": {"value": m["track_gaps"], "max": 0,
                                 "passed": m["track_gaps"] == 0 and m["slices"] > 0}}
    files = {"history": str(outdir / "track.dump.hist"), "log": str(log),
             "powder": str(outdir / "powder.json")}
    if plot:
        for p in snaps:
            us = int(re.findall(r"(\d+)us$", p.name)[0])
            png = outdir / f"track_T_{us}us.png"
            field_png(p, png, yc, dx, f"powder track ({kind}), t = {us / 1e3:g} ms, dx = {dx * 1e6:g} um")
            files[f"field_{us}us"] = str(png)
    m["build_plate_particles"] = int(n_start - rep["n_particles"])
    return {"case": NAME, "resolution": resolution, "metrics": m, "criteria": crit,
            "passed": all(c["passed"] for c in crit.values()), "files": files}
