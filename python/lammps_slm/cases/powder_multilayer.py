"""Multi-track and multi-layer build over powder (issue 6 item 3): two adjacent tracks
over a first powder layer (one scan-path file: track, laser-off jump, track), cooling,
a second powder layer poured onto the resolidified first one (lammps_slm.powder with a
floor), and a track over it. Two LAMMPS stages chained by a restart
(examples/powder_multilayer/in.layer1, in.layer2), so that one energy balance covers
the whole sequence."""

import json
import math
from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_dump, run_deck
from .powder_track import peak_liquid_fraction, track_metrics

NAME = "powder_multilayer"
DESCRIPTION = ("two adjacent tracks over a powder layer, a second layer poured on the "
               "resolidified first, a track over it: bonding, fusion, energy balance")
DECK_VARIABLES = False
DIR = EXAMPLES / "powder_multilayer"
# a shorter substrate than SPEC 3.4 (0.3 x 0.16 x 0.04 mm), the same layer (30 um),
# grains (25 um), laser (150 W, r_L = 30 um, 0.7 m/s) and material as powder_track
GEOMETRY = {"box": (0.3e-3, 0.16e-3), "layer": 30e-6, "substrate": 40e-6}
DIAMETER = 25e-6
RESOLUTIONS = {"ci": {"dx": 10e-6}, "medium": {"dx": 5e-6}}
R_LASER, SPEED, POWER = 0.03e-3, 0.7, 150.0
HATCH = 60e-6          # track spacing (m): 2 r_L, the tracks' melt bands overlap
JUMP_SPEED = 5.0       # laser-off jump from the end of track 1 to the start of track 2 (m/s)
# the tracks run from x = X_START to Lx - END_MARGIN: melt reaching an end face of this
# small block runs down it (a particle lost below the plate in a trial run ending at Lx)
X_START, END_MARGIN = 30e-6, 50e-6
COOL1_MAX = 0.5e-3     # cooling after the second track until no liquid is left, at most (s)
COOL2 = 0.03e-3        # after the layer-2 track (s)
BIN = 10e-6            # slices along x (m)
COLUMNS = ["time", "Tmax", "liquid_mass", "laser_power", "loss_power", "dH", "laser_energy",
           "loss_energy", "boundary_energy", "kinetic", "residual", "vmax", "beam_x", "beam_y"]


def schedule(box, speed=SPEED, hatch=HATCH, jump_speed=JUMP_SPEED, cool1_max=COOL1_MAX,
             cool2=COOL2, x_start=X_START, end_margin=END_MARGIN):
    """Track positions and times: track 1 along y1 = Ly/2 - hatch/2 from x_start to
    x_end = Lx - end_margin, a laser-off jump back to (x_start, y2 = y1 + hatch), track 2
    along y2 in the same direction, cooling (until no liquid is left, at most
    cool1_max); the layer-2 track along Ly/2 (over the overlap of the two), then
    cool2. t_end2 is relative to the end of stage 1 (which the cooling decides)."""
    lx, ly = box
    y1, y2, yc = 0.5 * ly - 0.5 * hatch, 0.5 * ly + 0.5 * hatch, 0.5 * ly
    xa, xb = x_start, lx - end_margin
    t_track = (xb - xa) / speed
    t_jump = math.hypot(xb - xa, hatch) / jump_speed
    t2 = t_track + t_jump
    t_scan = t2 + t_track
    path1 = (f"# layer 1: track 1, laser-off jump, track 2 (hatch {hatch:g} m)\n"
             f"line {xa!r} {y1!r} {xb!r} {y1!r} {speed!r} {POWER!r}\n"
             f"line {xb!r} {y1!r} {xa!r} {y2!r} {jump_speed!r} 0\n"
             f"line {xa!r} {y2!r} {xb!r} {y2!r} {speed!r} {POWER!r}\n")
    path2 = (f"# layer 2: one track between the two of layer 1\n"
             f"line {xa!r} {yc!r} {xb!r} {yc!r} {speed!r} {POWER!r}\n")
    return {"y1": y1, "y2": y2, "yc": yc, "x_start": xa, "x_end": xb, "t_track": t_track,
            "t_jump": t_jump, "t2": t2, "t_scan": t_scan, "t_cap1": t_scan + cool1_max,
            "t_stage2": t_track + cool2, "path1": path1, "path2": path2}


def _energy_line(log, tag):
    lines = [ln for ln in Path(log).read_text().splitlines() if ln.startswith(tag + " ")]
    return [float(v) for v in lines[-1].split()[1:]]


def _sorted(frame):
    o = np.argsort(frame["id"])
    return {k: (v[o] if isinstance(v, np.ndarray) else v) for k, v in frame.items()}


def hatch_bond(x, y, melted_a, melted_b, dx, y1, y2, lo, hi, bin_width=BIN):
    """Bonding of two adjacent tracks, in every slice [a, a + bin) along x between lo and
    hi: the particles melted by both tracks (track 2 re-melted track 1's material: the
    two melted regions overlap, one resolidified body; the criterion), and, reported,
    the largest gap in y between the particles melted by either track across the hatch
    (y1 to y2) and the fraction of the dx-wide y bins between the axes that hold a
    melted particle (both also count where the melt has moved away and left a
    depression with no material at all)."""
    edges = np.arange(lo, hi + 0.5 * bin_width, bin_width)
    ny = int(round((y2 - y1) / dx))
    ybins = y1 + dx * np.arange(ny + 1)
    either, both = melted_a | melted_b, melted_a & melted_b
    cover, nboth, gaps = [], [], []
    for a, b in zip(edges[:-1], edges[1:]):
        s = (x >= a) & (x < b)
        ys = y[s & either]
        k = np.digitize(ys, ybins) - 1
        k = k[(k >= 0) & (k < ny)]
        cover.append(len(np.unique(k)) / ny)
        nboth.append(int((s & both).sum()))
        inside = np.sort(ys[(ys > y1) & (ys < y2)])
        below, above = ys[ys <= y1], ys[ys >= y2]
        pts = np.concatenate([[below.max() if len(below) else -np.inf], inside,
                              [above.min() if len(above) else np.inf]])
        gaps.append(float(np.diff(pts).max()))
    cover, nboth, gaps = np.asarray(cover), np.asarray(nboth), np.asarray(gaps)
    return {"hatch_slices": len(cover), "hatch_gap_max_dx": float(gaps.max() / dx),
            "hatch_coverage_min": float(cover.min()),
            "hatch_coverage_mean": float(cover.mean()),
            "remelted_by_track2": int(both.sum()),
            "remelted_slices_min": int(nboth.min())}


def fusion(pos, is_new, melted2, is_old, dx, x_lo, x_hi, bin_width=BIN, reach=1.5):
    """Fusion of the second layer to the first: melted layer-2 particles with a layer-1
    particle that also melted in stage 2 within reach dx (the kernel's inner
    neighbours), counted in slices along x."""
    from scipy.spatial import cKDTree
    a = pos[is_new & melted2]
    b = pos[is_old & melted2]
    if len(a) == 0 or len(b) == 0:
        return {"fused_contacts": 0, "fused_slices": 0, "fused_slices_of": 0,
                "fused_particles": 0}
    d, _ = cKDTree(b).query(a, k=1)
    touching = a[d <= reach * dx]
    edges = np.arange(x_lo, x_hi + 0.5 * bin_width, bin_width)
    per = [int(((touching[:, 0] >= p) & (touching[:, 0] < q)).sum())
           for p, q in zip(edges[:-1], edges[1:])]
    return {"fused_particles": int(len(touching)),
            "fused_slices": int(sum(1 for c in per if c > 0)), "fused_slices_of": len(per)}


def section_png(png, end, cat, x_cut, dx, title):
    """Cross-section y-z across the tracks (the particles within dx/2 of x = x_cut),
    coloured by what melted them, and the top view."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    colours = {0: ("#4d4d4d", "build plate"), 1: ("#b0b0b0", "substrate, not melted"),
               2: ("#e3c99a", "powder 1, not melted"), 3: ("#3b6fd6", "melted by track 1"),
               4: ("#2aa84a", "melted by track 2"), 5: ("#11b5c2", "melted by both tracks"),
               6: ("#d62728", "layer 1 re-melted by the layer-2 track"),
               7: ("#ff9a1f", "powder 2, melted"), 8: ("#f5e15c", "powder 2, not melted")}
    x, y, z = end["x"], end["y"], end["z"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 8.2), constrained_layout=True,
                                 gridspec_kw={"height_ratios": [1.0, 1.45]})
    sec = np.abs(x - x_cut) <= 0.5 * dx + 1e-12
    s = 70.0 * (dx / 10e-6) ** 2
    a1.scatter(y[sec] * 1e3, z[sec] * 1e3, c=[colours[c][0] for c in cat[sec]], s=s,
               edgecolors="none")
    a1.set_aspect("equal")
    a1.set_xlabel("y (mm)")
    a1.set_ylabel("z (mm)")
    a1.set_title(f"{title}: section x = {x_cut * 1e3:.3f} mm (across the tracks)")
    o = np.argsort(z)
    a2.scatter(x[o] * 1e3, y[o] * 1e3, c=[colours[c][0] for c in cat[o]], s=0.5 * s,
               edgecolors="none")
    a2.axvline(x_cut * 1e3, color="k", lw=0.6, ls="--")
    a2.set_aspect("equal")
    a2.set_xlabel("x (mm)")
    a2.set_ylabel("y (mm)")
    a2.set_title("top view (highest particle on top)")
    a2.legend(handles=[Patch(color=c, label=l) for c, l in colours.values()],
              loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=3, fontsize=8)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def run(resolution="ci", np_ranks=1, outdir=".", plot=True, progress=None, seed=1):
    from .. import powder as pw
    dx = float(RESOLUTIONS[resolution]["dx"])
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    g = GEOMETRY
    # layer 1 on the substrate
    l1 = pw.generate(box=g["box"], layer=g["layer"], dx=dx, diameters=DIAMETER, seed=seed,
                     substrate=g["substrate"], headroom=g["layer"])
    l1.write_data(outdir / "layer1.data")
    l1.write_json(outdir / "layer1.json")
    sch = schedule(l1.box)
    (outdir / "layer1.path").write_text(sch["path1"])
    (outdir / "layer2.path").write_text(sch["path2"])
    common = {"styles": str(DIR / "in.styles"), "dx": repr(dx)}
    wall1, log1 = run_deck(DIR / "in.layer1",
                           dict(common, data="layer1.data", path="layer1.path",
                                tend=repr(sch["t_cap1"]), t2=repr(sch["t2"]),
                                tscan=repr(sch["t_scan"]), out="layer1"),
                           np=np_ranks, cwd=outdir, log="log.layer1", progress=progress)
    end1 = _sorted(read_dump(outdir / "layer1.end.dump")[-1][1])
    t_end1 = float(np.loadtxt(outdir / "layer1.hist")[-1, 0])
    # layer 2 poured onto the resolidified surface; the blade at two layer thicknesses
    # above the substrate's top (the platform lowered by one layer)
    floor = np.column_stack([end1["x"], end1["y"], end1["z"]])
    l2 = pw.generate(box=l1.box, layer=2 * g["layer"], dx=dx, diameters=DIAMETER,
                     seed=seed + 1, floor=floor, atom_type=4, headroom=g["layer"])
    l2.write_data(outdir / "layer2.data")
    l2.write_json(outdir / "layer2.json")
    wall2, log2 = run_deck(DIR / "in.layer2",
                           dict(common, restart="layer1.restart", data="layer2.data",
                                path="layer2.path", tend=repr(t_end1 + sch["t_stage2"]),
                                Lx=repr(l1.box[0]), ztop=repr(3 * g["layer"]), out="layer2"),
                           np=np_ranks, cwd=outdir, log="log.layer2", progress=progress)
    return analyse(outdir, dx, resolution=resolution, seed=seed, np_ranks=np_ranks,
                   walls=(wall1, wall2), plot=plot)


def analyse(outdir, dx, resolution="ci", seed=1, np_ranks=1, walls=(None, None), plot=True):
    """The metrics and criteria of a finished run in outdir (see run())."""
    outdir = Path(outdir)
    g = GEOMETRY
    wall1, wall2 = walls
    log1, log2 = outdir / "log.layer1", outdir / "log.layer2"
    r1 = json.loads((outdir / "layer1.json").read_text())
    r2 = json.loads((outdir / "layer2.json").read_text())
    box = tuple(r1["input"]["box"])
    sch = schedule(box)
    end1 = _sorted(read_dump(outdir / "layer1.end.dump")[-1][1])
    ids_a, peak_a, n_a = peak_liquid_fraction(outdir / "layer1.melt.a")
    ids_b, peak_b, n_b = peak_liquid_fraction(outdir / "layer1.melt.b")
    n1 = len(end1["id"])
    end2 = _sorted(read_dump(outdir / "layer2.end.dump")[-1][1])
    ids2, peak2, n_2 = peak_liquid_fraction(outdir / "layer2.melt")
    h1 = np.loadtxt(outdir / "layer1.hist")
    h2 = np.loadtxt(outdir / "layer2.hist")
    hist = {c: np.concatenate([h1[:, k], h2[:, k]]) for k, c in enumerate(COLUMNS)}
    e1 = _energy_line(log1, "ENERGY")              # dH laser loss boundary residual
    e2 = _energy_line(log2, "ENERGY")
    before = _energy_line(log2, "BEFORE")          # dH, atoms before the new layer
    after = _energy_line(log2, "AFTER")            # after it (the new atoms at 298 K)

    # --- layer 1: the two tracks, from the end state of stage 1
    lx, ly = box
    xa, xb = sch["x_start"], sch["x_end"]
    lo, hi = xa + 2 * R_LASER, xb - 2 * R_LASER
    ma, mb = peak_a > 0.5, peak_b > 0.5
    t1m, _ = track_metrics(end1, ids_a, peak_a, dx, xb, sch["y1"], x0=xa)
    t2m, _ = track_metrics(end1, ids_b, peak_b, dx, xb, sch["y2"], x0=xa)
    bond = hatch_bond(end1["x"], end1["y"], ma, mb, dx, sch["y1"], sch["y2"], lo, hi)
    liquid_after_cooling = float(h1[-1, COLUMNS.index("liquid_mass")])
    # --- layer 2: the new particles are the ids above stage 1's
    new = end2["id"] > n1
    old = (~new) & (end2["type"] != 3)
    m2 = peak2 > 0.5
    pos2 = np.column_stack([end2["x"], end2["y"], end2["z"]])
    fus = fusion(pos2, new, m2, old, dx, lo, hi)
    # the layer-2 track measured as over a substrate: layer-1 material as 'substrate'
    e2t = dict(end2)
    e2t["type"] = np.where(new, 2.0, 1.0)
    t3m, _ = track_metrics(e2t, ids2, peak2, dx, xb, sch["yc"], x0=xa)
    remelt_old = m2 & old
    m = {"np": np_ranks, "dx": dx, "seed": seed, "hatch_um": HATCH * 1e6,
         "particles_layer1": int(r1["n_particles"]), "particles_stage1": n1,
         "grains_layer1": int(r1["n_grains"]), "grains_layer2": int(r2["n_grains"]),
         "particles_layer2": int(r2["n_particles"]), "particles_stage2": int(len(end2["id"])),
         "layer2_skipped_near_floor": int(r2["n_skipped_near_floor"]),
         "layer2_floor_obstacles": int(r2["floor_obstacles"]),
         "layer2_min_spacing_new_dx": float(r2["min_spacing_new"] / dx),
         "layer2_min_spacing_to_layer1_dx": float(r2["min_spacing_floor"] / dx),
         "layer2_floor_surface_mean_um": r2["floor_surface"]["mean"] * 1e6,
         "layer2_floor_surface_max_um": r2["floor_surface"]["max"] * 1e6,
         "layer2_solid_fraction": float(r2["layer_fraction"]),
         "layer2_dem_settled": bool(r2["dem"]["settled"]),
         "layer2_dem_floor_overlap": float(r2["floor_overlap_max"]),
         "wall_time_stage1_s": wall1, "wall_time_stage2_s": wall2,
         "t_end1_s": float(h1[-1, 0]), "t_end2_s": float(h2[-1, 0]),
         "Tmax_peak_K": float(hist["Tmax"].max()),
         "liquid_mass_after_cooling_kg": liquid_after_cooling,
         "liquid_particles_after_cooling": int((end1["f_hub[3]"] > 0).sum()),
         "Tmax_at_deposit_K": float(h1[-1, COLUMNS.index("Tmax")]),
         "cooling_s": float(h1[-1, 0] - sch["t_scan"]),
         "laser_energy_J": e2[1], "loss_energy_J": e2[2], "boundary_energy_J": e2[3],
         "dH_J": e2[0], "energy_residual_rel": abs(e2[4]) / e2[1],
         "energy_residual_rel_stage1": abs(e1[4]) / e1[1],
         "dH_jump_at_deposit_rel": abs(after[0] - before[0]) / e2[1],
         "lost_particles_stage1": int(n_a - n1),
         "lost_particles_stage2": int(n1 + r2["n_particles"] - len(end2["id"])),
         "track1_width_mean_um": t1m["track_width_mean_um"],
         "track1_substrate_width_um": t1m["substrate_melt_width_mean_um"],
         "track1_depth_mean_um": t1m["melt_depth_mean_um"], "track1_gaps": t1m["track_gaps"],
         "track2_width_mean_um": t2m["track_width_mean_um"],
         "track2_substrate_width_um": t2m["substrate_melt_width_mean_um"],
         "track2_depth_mean_um": t2m["melt_depth_mean_um"], "track2_gaps": t2m["track_gaps"],
         "powder1_melted_fraction": float((ma | mb)[end1["type"] == 2].mean()),
         "powder2_melted_fraction": float(m2[new].mean()),
         "layer1_remelted_by_layer2_particles": int(remelt_old.sum()),
         "track3_width_mean_um": t3m["track_width_mean_um"],
         "track3_layer1_remelt_width_um": t3m["substrate_melt_width_mean_um"],
         "track3_gaps": t3m["track_gaps"]}
    m.update(bond)
    m.update(fus)
    crit = {
        "energy_residual_rel": {"value": m["energy_residual_rel"], "max": 0.01,
                                "passed": m["energy_residual_rel"] <= 0.01},
        "no_particle_lost": {"value": m["lost_particles_stage1"] + m["lost_particles_stage2"],
                             "max": 0, "passed": m["lost_particles_stage1"] == 0
                             and m["lost_particles_stage2"] == 0},
        "tracks_continuous": {"value": t1m["track_gaps"] + t2m["track_gaps"], "max": 0,
                              "passed": t1m["track_gaps"] == 0 and t2m["track_gaps"] == 0},
        "hatch_remelted_every_slice": {"value": m["remelted_slices_min"], "min": 1,
                                       "passed": m["remelted_slices_min"] >= 1},
        "layer2_melted": {"value": m["powder2_melted_fraction"], "min": 1e-12,
                          "passed": m["powder2_melted_fraction"] > 0},
        "layer2_fused": {"value": m["fused_slices"], "min": m["fused_slices_of"],
                         "passed": m["fused_slices"] == m["fused_slices_of"] > 0},
        "layer2_no_overlap": {"value": min(m["layer2_min_spacing_new_dx"],
                                           m["layer2_min_spacing_to_layer1_dx"]),
                              "min": 0.9, "passed": min(m["layer2_min_spacing_new_dx"],
                                                        m["layer2_min_spacing_to_layer1_dx"])
                              >= 0.9},
    }
    files = {"log1": str(log1), "log2": str(log2), "layer1": str(outdir / "layer1.json"),
             "layer2": str(outdir / "layer2.json")}
    if plot:
        # categories of the particles at the end (plotting order: the later the higher)
        pa = np.zeros(len(end2["id"]))
        pb = np.zeros(len(end2["id"]))
        pa[:n1], pb[:n1] = peak_a, peak_b          # stage-1 ids are 1..n1, sorted
        typ = end2["type"].astype(int)
        cat = np.where(typ == 3, 0, np.where(typ == 1, 1, 2))
        cat = np.where(pa > 0.5, 3, cat)
        cat = np.where(pb > 0.5, 4, cat)
        cat = np.where((pa > 0.5) & (pb > 0.5), 5, cat)
        cat = np.where(remelt_old, 6, cat)
        cat = np.where(new, np.where(m2, 7, 8), cat)
        png = outdir / "multilayer_section.png"
        section_png(png, end2, cat, 0.5 * (xa + xb), dx,
                    f"two tracks on layer 1, one on layer 2, dx = {dx * 1e6:g} um")
        files["section"] = str(png)
    res = {"case": NAME, "resolution": resolution, "metrics": m, "criteria": crit,
           "passed": all(c["passed"] for c in crit.values()), "files": files}
    (outdir / "multilayer.json").write_text(json.dumps(res, indent=1, default=float) + "\n")
    return res
