"""Melt-pool analysis of LAMMPS ``dump custom`` trajectories with MDAnalysis.

The metrics have the definitions of ``compute slm/meltpool`` (doc/compute_slm_meltpool.md),
so a dump of a state gives what the compute gave in the run:

* ``meltpool_frames(dump, ...)``: per frame the maximum temperature and its position,
  length, width, depth, radius, volume and mass of the pool, and the peaks over the
  frames so far.
* ``cross_section_png(dump, out_png, ...)``: the temperature on a thin slab through the
  beam axis with the outline of the pool.
* ``connected_pool(positions, liquid, ...)``: the pool as the largest connected body of
  liquid, without the droplets that spray lands outside it.

The dump needs the columns ``id type x y z mass``, the density (``compute property/atom
rho``) and the temperature and phase of fix slm (``f_hub[2]``, ``f_hub[4]``), written
with ``format float %.17g`` for results identical to the compute's, e.g.::

    compute rho all property/atom rho
    dump d all custom 100 melt.dump id type x y z mass c_rho f_hub[2] f_hub[4]
    dump_modify d sort id format float %.17g

MDAnalysis reads the frames (``Universe(..., topology_format="LAMMPSDUMP",
additional_columns=[...])``). Its positions are single precision, so the coordinates
are taken from the additional columns ``x y z`` (double precision); the neighbour
search of the isotherm criterion uses scipy's k-d tree in double precision for the same
reason (MDAnalysis' distance routines work in single precision).
"""

import math
import warnings
from pathlib import Path

import numpy as np

# the compute's global vector, in order (c_ID[1] .. c_ID[16])
COLUMNS = ("tmax", "x_tmax", "y_tmax", "z_tmax", "length", "width", "depth", "radius",
           "volume", "mass", "peak_tmax", "peak_length", "peak_width", "peak_depth",
           "peak_radius", "peak_volume")
PEAKED = ("tmax", "length", "width", "depth", "radius", "volume")


def _box_flags(path):
    """Boundary flags of the first frame's 'ITEM: BOX BOUNDS xx yy zz' line: periodic per axis."""
    with open(path) as f:
        for line in f:
            if line.startswith("ITEM: BOX BOUNDS"):
                flags = line.split()[3:6]
                if len(flags) < 3:    # very old dumps without flags
                    return (False, False, False)
                return tuple(fl == "pp" for fl in flags)
    raise ValueError(f"{path}: no 'ITEM: BOX BOUNDS' line, not a LAMMPS dump")


def _box_bounds(path):
    """(lo, hi) arrays of every frame's box, read with full precision from the dump text."""
    boxes = []
    with open(path) as f:
        for line in f:
            if line.startswith("ITEM: BOX BOUNDS"):
                rows = [f.readline().split() for _ in range(3)]
                boxes.append((np.array([float(r[0]) for r in rows]),
                              np.array([float(r[1]) for r in rows])))
    return boxes


def _universe(path, columns):
    try:
        import MDAnalysis as mda
    except ImportError as err:
        raise ImportError("lammps_slm.meltpool needs MDAnalysis >= 2.8 "
                          "(pip install 'MDAnalysis>=2.8')") from err
    if tuple(int(p) for p in mda.__version__.split(".")[:2]) < (2, 8):
        raise ImportError(f"lammps_slm.meltpool needs MDAnalysis >= 2.8 (additional dump "
                          f"columns), found {mda.__version__}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")    # mass/element guessing from the numeric types
        return mda.Universe(str(path), topology_format="LAMMPSDUMP", format="LAMMPSDUMP",
                            additional_columns=list(columns), dt=1.0)


def _quantized_sum(values):
    """The compute's order-independent sum (see quanta() in compute_slm_meltpool.cpp)."""
    n = len(values)
    if n == 0:
        return 0.0
    vmax = float(np.max(values))
    bits = 0
    while math.ldexp(1.0, bits) <= n:
        bits += 1
    scale = math.ldexp(1.0, 62 - bits) / vmax
    q = np.floor(values * scale + 0.5).astype(np.int64)
    return float(int(np.sum(q, dtype=np.int64))) / scale


class _Frame:
    """One frame's arrays, sorted by atom id."""

    def __init__(self, data, names, dim):
        self.step = int(data["step"])
        self.x = np.column_stack([data["x"], data["y"], data["z"]])
        self.type = data["type"].astype(int)
        self.T = np.asarray(data[names["temperature"]], dtype=float)
        self.phase = np.asarray(data[names["phase"]], dtype=float)
        self.vol = np.asarray(data[names["mass"]], dtype=float) / np.asarray(
            data[names["rho"]], dtype=float)
        self.m = np.asarray(data[names["mass"]], dtype=float)
        self.s = np.cbrt(self.vol) if dim == 3 else np.sqrt(self.vol)


def _liquidus_of(liquidus, types):
    if isinstance(liquidus, dict):
        return np.array([liquidus.get(int(t), np.inf) for t in types])
    return np.full(len(types), float(liquidus))


def _metrics(fr, criterion, melting, liquidus, h, top, axis, dim, periodic, box):
    vz = 2 if dim == 3 else 1
    out = dict.fromkeys(COLUMNS[:10], 0.0)
    out["step"] = fr.step
    n = len(fr.T)
    if n:
        i = int(np.argmax(fr.T))    # the first maximum: the lowest atom id
        out["tmax"] = float(fr.T[i])
        out["x_tmax"], out["y_tmax"], out["z_tmax"] = (float(v) for v in fr.x[i])
    melts = np.isin(fr.type, melting) if melting is not None else np.ones(n, bool)
    if criterion == "liquid":
        inside = melts & (fr.phase > 0.5)
    else:
        tl = _liquidus_of(liquidus, fr.type)
        inside = melts & (fr.T >= tl)
    idx = np.flatnonzero(inside)
    if len(idx) == 0:
        return out

    if criterion == "liquid":
        pts = fr.x[idx].copy()
        ext = 0.5 * fr.s[idx]
    else:
        pts = np.concatenate([fr.x[idx],
                              _crossings(fr, idx, melts, inside, tl, h, periodic, box)])
        ext = np.zeros(len(pts))
    # along periodic directions: the image nearest to the hottest particle
    prd = box[1] - box[0]
    for d in range(dim):
        if periodic[d]:
            pts[:, d] = pts[:, d] - prd[d] * np.rint((pts[:, d] - out[f"{'xyz'[d]}_tmax"]) / prd[d])
    lo = pts - ext[:, None]
    hi = pts + ext[:, None]
    if axis is not None:
        dx = pts[:, 0] - axis[0]
        dy = pts[:, 1] - axis[1] if dim == 3 else 0.0
        rad = np.sqrt(dx * dx + dy * dy) + ext

    out["length"] = float(hi[:, 0].max() + (-lo[:, 0]).max())
    out["width"] = float(hi[:, 1].max() + (-lo[:, 1]).max()) if dim == 3 else 0.0
    ztop = float((fr.x[:, vz] + 0.5 * fr.s).max()) if top == "auto" else float(top)
    out["depth"] = max(0.0, ztop + float((-lo[:, vz]).max()))
    if axis is not None:
        out["radius"] = float(rad.max())
    else:
        out["radius"] = 0.25 * (out["length"] + out["width"]) if dim == 3 else 0.5 * out["length"]
    out["volume"] = _quantized_sum(fr.vol[idx])
    out["mass"] = _quantized_sum(fr.m[idx])
    return out


def _crossings(fr, idx, melts, inside, tl, h, periodic, box):
    """Points where T crosses T_L on the segments from pool particles to neighbours outside
    within 2h, by linear interpolation (the compute's rule, with the same arithmetic)."""
    from scipy.spatial import cKDTree
    lo, hi = box
    prd = hi - lo
    cutsq = 4.0 * h * h * (1.0 - 1e-10)    # strictly inside the support, as the compute
    cut = 2.0 * h
    # the outside candidates and their periodic images near the faces (LAMMPS' ghosts)
    out_idx = np.flatnonzero(melts & ~inside)
    if len(out_idx) == 0:
        return np.empty((0, 3))
    xs, owner = [fr.x[out_idx]], [out_idx]
    for d in range(3):
        if not periodic[d]:
            continue
        cur_x, cur_o = np.concatenate(xs), np.concatenate(owner)
        for sign in (1.0, -1.0):
            sel = cur_x[:, d] < lo[d] + cut * 1.01 if sign > 0 else cur_x[:, d] >= hi[d] - cut * 1.01
            img = cur_x[sel].copy()
            img[:, d] = img[:, d] + sign * prd[d]
            xs.append(img)
            owner.append(cur_o[sel])
    xj_all, oj_all = np.concatenate(xs), np.concatenate(owner)
    tree = cKDTree(xj_all)
    pts = []
    for i in idx:
        xi = fr.x[i]
        Ti, Tli = fr.T[i], tl[i]
        for k in tree.query_ball_point(xi, cut * (1.0 + 1e-9)):
            d = xj_all[k] - xi
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= cutsq:
                continue
            Tj = fr.T[oj_all[k]]
            theta = min(1.0, (Ti - Tli) / (Ti - Tj)) if Ti > Tj else 0.0
            pts.append(xi + theta * d)
    return np.array(pts).reshape(-1, 3)


def meltpool_frames(dump_path, criterion="liquid", *, liquidus=None, h=None, top="auto",
                    axis=None, dimension=3, melting_types=None, temperature="f_hub[2]",
                    phase="f_hub[4]", rho="c_rho", mass="mass"):
    """Melt-pool metrics of every frame of a dump, with the definitions of compute slm/meltpool.

    criterion: "liquid" (particles with phase > 0.5) or "isotherm" (T >= liquidus, boundary
      interpolated between a pool particle and its neighbours outside within 2h).
    liquidus: T_L (K), a number or {type: T_L}; needed for "isotherm".
    h: the smoothing length of fix slm (m); needed for "isotherm".
    top: "auto" (highest material point: max z + half a spacing) or the height (m) from
      which the depth is measured (z; y in 2-D).
    axis: (X, Y) of the beam axis for the radius, or None for (length + width)/4
      (length/2 in 2-D).
    melting_types: atom types whose material melts (law mushy/smooth); None: all, or with a
      liquidus dict its keys. Other types are never part of the pool.
    temperature, phase, rho, mass: the dump's column names.

    Returns a list of dicts, one per frame: "step" and the keys of COLUMNS (the compute's
    vector order); the peaks are over the frames so far, as the compute's are over the
    steps it was invoked on (a frame repeating a step replaces that step's values).
    """
    if criterion not in ("liquid", "isotherm"):
        raise ValueError(f"criterion must be 'liquid' or 'isotherm', got {criterion!r}")
    if criterion == "isotherm" and (liquidus is None or h is None):
        raise ValueError("criterion 'isotherm' needs liquidus (K) and h (m)")
    if not (top == "auto" or isinstance(top, (int, float))):
        raise ValueError(f"top must be 'auto' or a number, got {top!r}")
    if dimension not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {dimension!r}")
    if melting_types is None and isinstance(liquidus, dict):
        melting_types = sorted(liquidus)
    melting = None if melting_types is None else np.array(list(melting_types), dtype=int)

    names = dict(temperature=temperature, phase=phase, rho=rho, mass=mass)
    columns = ["x", "y", "z", "type", temperature, phase, rho, mass]
    u = _universe(dump_path, columns)
    periodic = _box_flags(dump_path)
    boxes = _box_bounds(dump_path)
    frames, committed, current, last_step = [], None, None, None
    for k, ts in enumerate(u.trajectory):
        missing = [c for c in columns if c not in ts.data]
        if missing:
            raise KeyError(f"{dump_path}: frame {k} lacks the columns {missing}")
        fr = _Frame(ts.data, names, dimension)
        box = boxes[k]
        m = _metrics(fr, criterion, melting, liquidus, h, top, axis, dimension, periodic, box)
        now = np.array([m[c] for c in PEAKED])
        if committed is None:
            committed, current = np.zeros(len(PEAKED)), np.zeros(len(PEAKED))
        if m["step"] != last_step:
            committed = np.maximum(committed, current)
            last_step = m["step"]
        current = now
        for c, v in zip(PEAKED, np.maximum(committed, current)):
            m["peak_" + c] = float(v)
        frames.append(m)
    return frames


def cross_section_png(dump_path, out_png, frame=-1, plane="y", value=None, *, thickness=None,
                      criterion="isotherm", liquidus=None, h=None, dimension=3,
                      temperature="f_hub[2]", phase="f_hub[4]", rho="c_rho", mass="mass",
                      title=None, tmax=None, reference=None, top="auto", axis=None):
    """Temperature map of a thin slab of one frame, with the melt-pool outline.

    plane: "y" (the x-z plane at y = value), "x" (y-z at x = value) or "z" (x-y at
      z = value); in 2-D only "z" is meaningless and the slab is the whole frame.
    value: the slab's position; None: through the hottest particle (the beam axis of a
      spot or the centre of a track).
    thickness: slab thickness (m); None: one particle spacing (median (m/rho)^(1/dim)).
    criterion: the outline: "isotherm" draws the T = T_L contour (needs liquidus),
      "liquid" the boundary of the liquid particles (phase contour at 0.5). The contour
      is drawn on the slab's triangulation without triangles longer than two particle
      spacings, so it does not bridge the void between the surface and droplets.
    tmax: upper end of the colour scale (K); hotter particles (lone droplets heated in
      the beam) are drawn in its colour. None: the slab's maximum.
    reference: a measured pool to draw as a dashed half-ellipse, a dict with "radius",
      "depth", "centre" (on the section's horizontal axis) and "top" (m), and "label".
    top, axis: the depth's reference height and the radius' beam axis, as
      meltpool_frames' (with droplets above the surface, top "auto" measures from the
      highest droplet).
    Returns the metrics of that frame (meltpool_frames' dict) with "png" added.
    """
    plt = _pyplot()
    if plane not in ("x", "y", "z"):
        raise ValueError(f"plane must be 'x', 'y' or 'z', got {plane!r}")
    if criterion == "isotherm" and liquidus is None:
        raise ValueError("the isotherm outline needs liquidus (K)")
    names = dict(temperature=temperature, phase=phase, rho=rho, mass=mass)
    columns = ["x", "y", "z", "type", temperature, phase, rho, mass]
    u = _universe(dump_path, columns)
    nframes = len(u.trajectory)
    k = frame if frame >= 0 else nframes + frame
    if not 0 <= k < nframes:
        raise IndexError(f"{dump_path} has {nframes} frames, no frame {frame}")
    u.trajectory[k]
    fr = _Frame(u.trajectory.ts.data, names, dimension)
    # metrics of the frame for the title (the peaks need the frames before)
    allm = meltpool_frames(dump_path, criterion, liquidus=liquidus, h=h, top=top,
                           axis=axis, dimension=dimension,
                           temperature=temperature, phase=phase, rho=rho, mass=mass) \
        if (criterion == "liquid" or h is not None) else [None] * nframes
    m = dict(allm[k]) if allm[k] is not None else {"step": fr.step}

    axes = {"y": (0, 2, 1), "x": (1, 2, 0), "z": (0, 1, 2)}[plane]
    if dimension == 2:
        axes = (0, 1, 2)
    a, b, c = axes
    sel = np.ones(len(fr.T), bool)
    if dimension == 3:
        if value is None:
            value = float(fr.x[int(np.argmax(fr.T)), c])
        dz = thickness if thickness is not None else float(np.median(fr.s))
        sel = np.abs(fr.x[:, c] - value) <= 0.5 * dz * (1 + 1e-9)
    if not sel.any():
        raise ValueError(f"no particles within the slab {plane} = {value}")
    xs, ys, T = fr.x[sel, a] * 1e3, fr.x[sel, b] * 1e3, fr.T[sel]

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    msize = max(2.0, 2.0e4 / max(len(T), 1))
    clipped = tmax is not None and T.max() > tmax
    sc = ax.scatter(xs, ys, c=T, s=msize, marker="s", cmap="inferno", linewidths=0,
                    vmax=tmax)
    fig.colorbar(sc, ax=ax, label=f"T (K), clipped at {tmax:g}" if clipped else "T (K)")
    if len(T) >= 3:
        if criterion == "isotherm":
            tl = _liquidus_of(liquidus, fr.type[sel])
            level, field = 0.0, T - tl
        else:
            level, field = 0.5, fr.phase[sel]
        if field.min() < level < field.max():
            tri = slab_triangulation(xs, ys, 2.0e3 * float(np.median(fr.s)))
            ax.tricontour(tri, field, levels=[level], colors="cyan", linewidths=1.2)
    if reference is not None:
        u = np.linspace(0.0, np.pi, 91)
        ax.plot(1e3 * (reference["centre"] + reference["radius"] * np.cos(u)),
                1e3 * (reference["top"] - reference["depth"] * np.sin(u)), "--",
                color="limegreen", linewidth=1.0, label=reference.get("label"))
        if reference.get("label"):
            ax.legend(loc="lower right", fontsize=8)
    labels = "xyz"
    ax.set_xlabel(f"{labels[a]} (mm)")
    ax.set_ylabel(f"{labels[b]} (mm)")
    ax.set_aspect("equal")
    where = f", {labels[c]} = {value * 1e3:.4g} mm" if dimension == 3 else ""
    if title is None:
        title = f"step {fr.step}{where}; outline: " + (
            "T = T_L" if criterion == "isotherm" else "liquid particles")
        if "length" in m:
            title += "\nlength {:.3g}, width {:.3g}, depth {:.3g} mm".format(
                m["length"] * 1e3, m["width"] * 1e3, m["depth"] * 1e3)
    ax.set_title(title, fontsize=10)
    Path(out_png).parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
    m["png"] = str(out_png)
    return m


def slab_triangulation(xs, ys, max_edge):
    """Delaunay triangulation of a slab's particles without the triangles that have an
    edge longer than max_edge: across the void above a free surface, or between the
    surface and a droplet, there is no field to interpolate a contour through."""
    import matplotlib.tri as mtri
    tri = mtri.Triangulation(xs, ys)
    p = np.c_[xs, ys][tri.triangles]
    edge = np.max([np.hypot(*(p[:, i] - p[:, (i + 1) % 3]).T) for i in range(3)], axis=0)
    tri.set_mask(edge > max_edge)
    return tri


def connected_pool(positions, liquid, link, axis, top, spacing, radius_below=None):
    """The melt pool as the largest cluster of liquid particles, two of them linked when
    closer than ``link``: droplets thrown out of the pool, which the compute's
    ``criterion liquid`` counts wherever they land, are left out. Extents as the compute
    measures the liquid: radius = largest distance of a cluster particle from the
    vertical beam axis ``axis`` = (X, Y) plus spacing/2, depth = ``top`` - (lowest
    cluster particle - spacing/2). With ``radius_below`` = Z the radius takes only the
    cluster particles below z = Z (a weld section's width at the original surface,
    without the rim piled up above it; 0 if none). Returns radius, depth, the cluster's
    particle count and the count of liquid particles outside it (all 0 without liquid)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree
    p = np.asarray(positions, float)[np.asarray(liquid, bool)]
    if len(p) == 0:
        return {"radius": 0.0, "depth": 0.0, "particles": 0, "outside": 0}
    pairs = cKDTree(p).query_pairs(link, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(p),) * 2)
    _, label = connected_components(graph, directed=False)
    counts = np.bincount(label)
    pool = p[label == counts.argmax()]
    r = np.hypot(pool[:, 0] - axis[0], pool[:, 1] - axis[1])
    if radius_below is not None:
        r = r[pool[:, 2] < radius_below]
    return {"radius": float(r.max() + 0.5 * spacing) if len(r) else 0.0,
            "depth": float(max(0.0, top - (pool[:, 2].min() - 0.5 * spacing))),
            "particles": int(counts.max()), "outside": int(len(p) - counts.max())}


def _pyplot():
    from .plot import pyplot
    return pyplot()
