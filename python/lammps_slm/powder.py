"""Powder-layer generation: a seeded random layer of spherical grains, poured and settled
onto the substrate plane with LAMMPS's GRANULAR package (DEM), cut by a recoater at the
layer thickness, and filled with SPH particles on the substrate's cubic lattice.

    from lammps_slm import powder
    layer = powder.generate(box=(0.5e-3, 0.16e-3), layer=30e-6, dx=2.5e-6,
                            diameters=(17e-6, 25e-6), seed=1, substrate=40e-6)
    layer.write_data("powder.data"); layer.write_json("powder.json")
    print(layer.packing_fraction, layer.n_grains)

Everything is in SI metres except inside the DEM, which runs in units of the largest
diameter (doc/powder.md gives every decision and its reason).
"""

import hashlib
import json
import math
import time

import numpy as np

# Powder of SPEC 3.4 (paper Table 3.4)
DENSITY = 8020.0


class PowderError(ValueError):
    """Bad input; ``option`` names the offending option (for the command line)."""

    def __init__(self, option, value, why):
        self.option, self.value, self.why = option, value, why
        super().__init__(f"{option} = {value}: {why}")


# --------------------------------------------------------------------------------------
# size distributions

class Sizes:
    """A grain-size distribution by number (diameters in m)."""

    kind = None

    def sample(self, rng, n):
        raise NotImplementedError

    @property
    def dmin(self):
        raise NotImplementedError

    @property
    def dmax(self):
        raise NotImplementedError

    def mean_volume(self):
        """Mean grain volume (pi/6 <d^3>), from the exact moments."""
        raise NotImplementedError

    def spec(self):
        raise NotImplementedError


class Single(Sizes):
    kind = "single"

    def __init__(self, d):
        _positive("diameter", d)
        self.d = float(d)

    def sample(self, rng, n):
        return np.full(n, self.d)

    dmin = property(lambda self: self.d)
    dmax = property(lambda self: self.d)

    def mean_volume(self):
        return math.pi / 6 * self.d ** 3

    def spec(self):
        return {"kind": "single", "diameter": self.d}


class Range(Sizes):
    """Diameters in [lo, hi]. law 'diameter': uniform in diameter (by number, the default);
    law 'volume': every diameter interval holds the same powder volume (number density
    proportional to d^-3), as a sieve fraction reported by mass would be read."""

    kind = "range"
    LAWS = ("diameter", "volume")

    def __init__(self, lo, hi, law="diameter"):
        _positive("range low", lo)
        _positive("range high", hi)
        if not hi > lo:
            raise PowderError("range", f"{lo} {hi}", "the high diameter must exceed the low one")
        if law not in self.LAWS:
            raise PowderError("law", law, f"must be one of {', '.join(self.LAWS)}")
        self.lo, self.hi, self.law = float(lo), float(hi), law

    dmin = property(lambda self: self.lo)
    dmax = property(lambda self: self.hi)

    def ppf(self, u):
        """Inverse cumulative distribution (by number)."""
        u = np.asarray(u, dtype=float)
        if self.law == "diameter":
            return self.lo + u * (self.hi - self.lo)
        # pdf ~ d^-3: F(d) = (lo^-2 - d^-2) / (lo^-2 - hi^-2)
        a, b = self.lo ** -2, self.hi ** -2
        return (a - u * (a - b)) ** -0.5

    def sample(self, rng, n):
        return self.ppf(rng.random(n))

    def mean_volume(self):
        lo, hi = self.lo, self.hi
        if self.law == "diameter":
            m3 = (hi ** 4 - lo ** 4) / (4 * (hi - lo))
        else:
            m3 = (hi - lo) / (0.5 * (lo ** -2 - hi ** -2))      # pdf d^-3 / C
        return math.pi / 6 * m3

    def spec(self):
        return {"kind": "range", "low": self.lo, "high": self.hi, "law": self.law}


class Discrete(Sizes):
    """A list of diameters with weights by number (normalised)."""

    kind = "sizes"

    def __init__(self, pairs):
        pairs = list(pairs)
        if not pairs:
            raise PowderError("sizes", "[]", "give at least one diameter:weight pair")
        d = np.array([float(p[0]) for p in pairs])
        w = np.array([float(p[1]) for p in pairs])
        for di in d:
            _positive("sizes diameter", di)
        if np.any(~np.isfinite(w)) or np.any(w < 0) or not w.sum() > 0:
            raise PowderError("sizes", ",".join(f"{a}:{b}" for a, b in zip(d, w)),
                              "weights must be >= 0, finite and not all zero")
        if len(set(d.tolist())) != len(d):
            raise PowderError("sizes", ",".join(f"{a}:{b}" for a, b in zip(d, w)),
                              "a diameter is listed twice")
        order = np.argsort(d)
        self.d, self.w = d[order], w[order] / w.sum()

    dmin = property(lambda self: float(self.d[self.w > 0].min()))
    dmax = property(lambda self: float(self.d[self.w > 0].max()))

    def sample(self, rng, n):
        cdf = np.cumsum(self.w)
        cdf[-1] = 1.0
        idx = np.searchsorted(cdf, rng.random(n), side="right")
        return self.d[np.minimum(idx, len(self.d) - 1)]

    def mean_volume(self):
        return math.pi / 6 * float(np.sum(self.w * self.d ** 3))

    def spec(self):
        return {"kind": "sizes", "diameters": self.d.tolist(), "weights": self.w.tolist()}


def sizes(spec, law="diameter"):
    """A Sizes from: a number (one size), a pair (lo, hi) (a range, law 'diameter' or
    'volume'), a list of (diameter, weight) pairs, or a Sizes."""
    if isinstance(spec, Sizes):
        return spec
    if isinstance(spec, (int, float, np.floating)):
        return Single(spec)
    spec = list(spec)
    if len(spec) > 0 and all(isinstance(p, (tuple, list)) for p in spec):
        return Discrete(spec)
    if len(spec) == 2:
        return Range(spec[0], spec[1], law)
    raise PowderError("diameters", spec, "give a number, a (low, high) pair or a list of "
                      "(diameter, weight) pairs")


def _positive(option, v):
    try:
        ok = math.isfinite(float(v)) and float(v) > 0
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise PowderError(option, v, "must be a positive finite number")


# --------------------------------------------------------------------------------------
# geometry helpers

def slab_volume(z, r, z0, z1):
    """Exact volume of each sphere (centre height z, radius r) between the planes z0 < z1."""
    z, r = np.asarray(z, float), np.asarray(r, float)

    def F(u):                       # integral of pi (r^2 - u^2) du from 0 to u
        u = np.clip(u, -r, r)
        return np.pi * (r * r * u - u ** 3 / 3.0)
    return F(z1 - z) - F(z0 - z)


def solid_fraction(centres, diameters, area, z0, z1):
    """Solid fraction of the slab z0 <= z <= z1 of a bed periodic in x and y (area Lx Ly):
    the exact sphere-slab intersection volumes (overlaps between grains counted twice:
    they are the DEM overlaps, reported separately)."""
    if not z1 > z0:
        return float("nan")
    v = slab_volume(np.asarray(centres)[:, 2], 0.5 * np.asarray(diameters), z0, z1)
    return float(v.sum() / (area * (z1 - z0)))


def _wrap(x, L):
    """x into [0, L) (np.mod gives L itself for a tiny negative x)."""
    x = np.mod(x, L)
    x[x >= L] -= L
    return x


def overlaps(centres, diameters, box):
    """Largest overlap between grains (periodic in x, y), as a fraction of the pair's mean
    diameter, and the number of overlapping pairs."""
    from scipy.spatial import cKDTree
    c = np.asarray(centres, float)
    d = np.asarray(diameters, float)
    if len(c) < 2:
        return 0.0, 0
    zs = c[:, 2] - c[:, 2].min()
    pts = np.column_stack([_wrap(c[:, 0], box[0]), _wrap(c[:, 1], box[1]), zs])
    tree = cKDTree(pts, boxsize=[box[0], box[1], zs.max() + 2 * d.max() + 1.0])
    pairs = tree.query_pairs(d.max(), output_type="ndarray")
    if len(pairs) == 0:
        return 0.0, 0
    i, j = pairs[:, 0], pairs[:, 1]
    delta = pts[i] - pts[j]
    delta[:, 0] -= box[0] * np.round(delta[:, 0] / box[0])
    delta[:, 1] -= box[1] * np.round(delta[:, 1] / box[1])
    dist = np.sqrt((delta ** 2).sum(1))
    ov = (0.5 * (d[i] + d[j]) - dist) / (0.5 * (d[i] + d[j]))
    return float(max(ov.max(), 0.0)), int((ov > 0).sum())


def insert_random(rng, diameters, box, zlo, gap=0.02):
    """Seeded random sequential addition of the grains (largest first) without overlap
    (centres at least (1 + gap) times the sum of the radii apart) in the column above zlo,
    periodic in x and y; the column grows upwards as needed. A trial is checked against
    the grains in its 3 x 3 x 3 cells of side >= (1 + gap) d_max. Returns the centres (in
    the order of diameters)."""
    d = np.asarray(diameters, float)
    n = len(d)
    order = np.argsort(-d, kind="stable")
    lx, ly = box
    area = lx * ly
    # the column of an insertion solid fraction of about 0.3 (room for random placement)
    vol = np.pi / 6 * np.sum(d ** 3)
    height = vol / (0.3 * area) + d.max()
    cs = (1 + gap) * d.max()
    ncx, ncy = max(1, int(lx // cs)), max(1, int(ly // cs))
    wx, wy = lx / ncx, ly / ncy
    cells = {}
    placed = np.empty((n, 3))
    prad = np.empty(n)
    out = np.empty((n, 3))
    for m, k in enumerate(order):
        r = 0.5 * d[k]
        for attempt in range(100000):
            h = height + attempt * 1e-3 * d.max()      # slowly taller if crowded
            px, py = rng.random() * lx, rng.random() * ly          # this order: x, y, z
            p = np.array([px, py, zlo + r + rng.random() * (h - d[k])])
            ix, iy, iz = int(px // wx) % ncx, int(py // wy) % ncy, int((p[2] - zlo) // cs)
            near = [j for key in {((ix + a) % ncx, (iy + b) % ncy, iz + c)
                                  for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)}
                    for j in cells.get(key, ())]
            if near:
                near = np.sort(np.array(near))
                dl = placed[near] - p
                dl[:, 0] -= lx * np.round(dl[:, 0] / lx)
                dl[:, 1] -= ly * np.round(dl[:, 1] / ly)
                if np.any((dl ** 2).sum(1) < ((prad[near] + r) * (1 + gap)) ** 2):
                    continue
            break
        else:
            raise RuntimeError("random insertion failed")
        out[k] = p
        placed[m], prad[m] = p, r
        cells.setdefault((ix, iy, iz), []).append(m)
    return out


# --------------------------------------------------------------------------------------
# DEM pour and settle (LAMMPS GRANULAR, one rank)

def has_granular():
    """(True, '') if this LAMMPS has the GRANULAR package, else (False, reason)."""
    try:
        lmp = _plain_lammps()
    except Exception as err:           # no LAMMPS at all
        return False, f"LAMMPS not loadable: {err}"
    try:
        pk = lmp.installed_packages
    finally:
        lmp.close()
    if "GRANULAR" not in pk:
        return False, "this LAMMPS lacks the GRANULAR package (DEM pour and settle)"
    return True, ""


def _f(v):
    """Exact text of a float (shortest repr round-trips)."""
    return repr(float(v))


def _command(lmp, cmd):
    try:
        lmp.command(cmd)
    except Exception as err:                  # the lammps module raises plain Exception
        raise RuntimeError(f"DEM: LAMMPS failed on '{cmd}': {err}") from None


def _plain_lammps():
    from . import _lammps_class, preload_mpi
    preload_mpi()
    return _lammps_class()(cmdargs=["-log", "none", "-screen", "none", "-nocite"])


# DEM parameters in the DEM's units: length = the largest diameter, grain density 1,
# gravity 1 (time unit sqrt(d_max/g)).
DEM = {
    "youngs_modulus": 1e5,     # E / (rho g d_max): static overlap ~ (p/E)^(2/3) ~ 1e-3 d
    "poisson": 0.3,
    "restitution": 0.3,        # Tsuji damping for this coefficient of restitution
    "friction": 0.5,           # Coulomb (Mindlin) sliding friction, grain-grain and wall
    "dt_factor": 8e-4,         # dt = dt_factor * d_min: 1/25 of the Hertz contact time at v = 6
    "check_every": 2000,       # steps between kinetic-energy checks
    "ke_tol": 1e-6,            # settled: KE per grain < ke_tol * m g d_max (rms speed ~1e-3)
    "max_time": 400.0,         # give up (and say so) after this many time units
}


def settle(diameters, box, centres, dem=None, obstacles=None, obstacle_diameter=None):
    """Pour and settle the grains (diameters, box and centres in any length unit; the
    substrate plane is z = 0) with LAMMPS's GRANULAR package on one rank. Returns
    (centres after settling, info dict).

    obstacles: positions (N x 3, the same unit, x and y in the box) of frozen spheres of
    diameter obstacle_diameter (the existing material's particles: a layer poured on
    an uneven surface); they take part in the contacts but never move, and the wall
    plane then lies half an obstacle diameter below the lowest of them."""
    par = dict(DEM)
    unknown = sorted(set(dem or {}) - set(DEM))
    if unknown:
        raise PowderError("dem", unknown, f"unknown DEM parameters (have: {', '.join(DEM)})")
    par.update(dem or {})
    d = np.asarray(diameters, float)
    L = float(d.max())                                 # the DEM's length unit
    ds, c = d / L, np.asarray(centres, float) / L
    lx, ly = box[0] / L, box[1] / L
    zhi = c[:, 2].max() + 2.0
    zlo, zwall = -0.5, 0.0
    if obstacles is not None:
        ob = np.asarray(obstacles, float) / L
        dob = float(obstacle_diameter) / L
        zwall = float(ob[:, 2].min()) - 0.5 * dob
        zlo = zwall - 0.5
    lmp = _plain_lammps()
    try:
        if "GRANULAR" not in lmp.installed_packages:
            raise RuntimeError("this LAMMPS lacks the GRANULAR package: no DEM pour")
        E, nu, e, mu = (par["youngs_modulus"], par["poisson"], par["restitution"], par["friction"])
        model = f"hertz/material {E} {e} {nu} tangential mindlin NULL 1.0 {mu} damping tsuji"
        dt = par["dt_factor"] * ds.min()
        n = len(ds)
        cmds = [
            # z shrink-wraps above a minimum: no grain is lost if one bounces high
            "units lj", "atom_style sphere", "dimension 3", "boundary p p fm",
            "atom_modify map array", "comm_modify vel yes", "newton off",
            f"region box block 0 {_f(lx)} 0 {_f(ly)} {_f(zlo)} {_f(zhi)}",
            "create_box 1 box" if obstacles is None else "create_box 2 box",
            f"neighbor {_f(0.3 * ds.min())} bin", "neigh_modify every 1 delay 0 check yes",
            "pair_style granular", f"pair_coeff * * {model}",
            f"fix wall all wall/gran granular {model} zplane {_f(zwall)} NULL",
        ]
        if obstacles is None:
            cmds += ["fix grav all gravity 1.0 vector 0 0 -1", "fix nve all nve/sphere"]
        cmds += [f"timestep {_f(dt)}", "thermo_modify lost error"]
        for cmd in cmds:
            _command(lmp, cmd)
        # grains one by one (ids 1..n in input order) at their seeded positions
        for i in range(n):
            lmp.command(f"create_atoms 1 single {_f(c[i, 0])} {_f(c[i, 1])} {_f(c[i, 2])} "
                        "units box")
            lmp.command(f"set atom {i + 1} diameter {_f(ds[i])} density 1.0")
        if obstacles is not None:
            # the frozen floor: ids n+1.., type 2, neither gravity nor integration
            for i in range(len(ob)):
                lmp.command(f"create_atoms 2 single {_f(ob[i, 0])} {_f(ob[i, 1])} "
                            f"{_f(ob[i, 2])} units box")
            _command(lmp, f"set type 2 diameter {_f(dob)} density 1.0")
            for cmd in ("group grains type 1", "fix grav grains gravity 1.0 vector 0 0 -1",
                        "fix nve grains nve/sphere"):
                _command(lmp, cmd)
        lmp.command("run 0 post no")
        mass = np.pi / 6 * ds ** 3
        ke_ref = n * mass.mean() * 1.0 * 1.0                # n m g d_max
        steps, t0, ke = 0, time.time(), float("inf")
        history = []
        while True:
            _command(lmp, f"run {par['check_every']} post no")
            steps += par["check_every"]
            nl = lmp.extract_setting("nlocal")        # the floor's spheres have v = 0
            v = lmp.numpy.extract_atom("v")[:nl]
            w = lmp.numpy.extract_atom("omega")[:nl]
            rm = lmp.numpy.extract_atom("rmass")[:nl]
            rad = lmp.numpy.extract_atom("radius")[:nl]
            ke = float(0.5 * np.sum(rm * (v ** 2).sum(1))
                       + 0.5 * np.sum(0.4 * rm * rad ** 2 * (w ** 2).sum(1)))    # + rotation
            history.append(ke / ke_ref)
            if ke / ke_ref < par["ke_tol"] or steps * dt > par["max_time"]:
                break
        nl = lmp.extract_setting("nlocal")
        ids = np.array(lmp.numpy.extract_atom("id")[:nl], copy=True)
        x = np.array(lmp.numpy.extract_atom("x")[:nl], copy=True)
        if lmp.get_natoms() != n + (0 if obstacles is None else len(ob)):
            raise RuntimeError("DEM lost grains")
        grain = ids <= n
        out = np.empty((n, 3))
        out[ids[grain] - 1] = x[grain]
    finally:
        lmp.close()
    info = {"steps": steps, "time_units": steps * dt, "timestep": dt, "ke_history": history,
            "ke_ratio": ke / ke_ref, "settled": ke / ke_ref < par["ke_tol"],
            "wall_s": time.time() - t0, "parameters": par,
            "units": "length = largest diameter, grain density 1, g = 1"}
    info = {k: (float(v) if isinstance(v, (np.floating, float)) else
                bool(v) if isinstance(v, np.bool_) else v) for k, v in info.items()}
    return out * L, info


# --------------------------------------------------------------------------------------
# SPH filling on one global lattice

def lattice_counts(box, dx, option="box"):
    """Lattice cells per box side (the box is rounded to whole cells of dx)."""
    out = []
    for L in box:
        n = int(round(L / dx))
        if n < 1:
            raise PowderError(option, f"{box[0]} {box[1]}", f"smaller than dx = {dx}")
        out.append(n)
    return tuple(out)


def fill(centres, diameters, box, dx, layer, edge="periodic"):
    """SPH particles of the grains on the global cubic lattice x = (i + 1/2) dx,
    y = (j + 1/2) dx, z = (k + 1/2) dx (the substrate's lattice continued upwards).

    edge 'periodic': the box is a window into a bed periodic in x and y (a grain across a
    side face is cut there and continues at the opposite face); 'drop': grains across a
    side face are left out. A lattice point inside several grains (their DEM overlap)
    goes to the grain of the smallest |x - c| / r (then the lower grain index).
    Returns (positions N x 3, grain index per particle, lattice indices N x 3), sorted by
    grain, then k, j, i."""
    c = np.asarray(centres, float)
    r = 0.5 * np.asarray(diameters, float)
    nx, ny = lattice_counts(box, dx)
    lx, ly = float(box[0]), float(box[1])          # whole cells of dx (build() checks)
    nz = int(math.ceil(layer / dx))
    flat, score, grain = [], [], []
    for g in range(len(c)):
        shifts = [(0.0, 0.0)]
        if edge == "periodic":
            sx = [0.0] + ([lx] if c[g, 0] - r[g] < 0 else []) \
                + ([-lx] if c[g, 0] + r[g] > lx else [])
            sy = [0.0] + ([ly] if c[g, 1] - r[g] < 0 else []) \
                + ([-ly] if c[g, 1] + r[g] > ly else [])
            shifts = [(a, b) for a in sx for b in sy]
        for ax, by in shifts:
            cx, cy, cz = c[g, 0] + ax, c[g, 1] + by, c[g, 2]
            rng_ = []
            for cc, n in ((cx, nx), (cy, ny), (cz, nz)):
                lo = max(int(math.floor((cc - r[g]) / dx - 0.5)), 0)
                hi = min(int(math.ceil((cc + r[g]) / dx - 0.5)), n - 1)
                rng_.append(np.arange(lo, hi + 1))
            if any(len(a) == 0 for a in rng_):
                continue
            K, J, I = np.meshgrid(rng_[2], rng_[1], rng_[0], indexing="ij")
            px, py, pz = (I + 0.5) * dx - cx, (J + 0.5) * dx - cy, (K + 0.5) * dx - cz
            q = (px * px + py * py + pz * pz) / (r[g] * r[g])
            m = q <= 1.0
            flat.append(((K[m] * ny + J[m]) * nx + I[m]).astype(np.int64))
            score.append(q[m])
            grain.append(np.full(int(m.sum()), g, dtype=np.int64))
    if not flat:
        return np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty((0, 3), dtype=np.int64)
    flat, score, grain = np.concatenate(flat), np.concatenate(score), np.concatenate(grain)
    order = np.lexsort((grain, score, flat))        # by point, then best score, then grain
    flat, grain = flat[order], grain[order]
    first = np.ones(len(flat), bool)
    first[1:] = flat[1:] != flat[:-1]
    flat, grain = flat[first], grain[first]
    order = np.lexsort((flat, grain))               # by grain, then lattice order
    flat, grain = flat[order], grain[order]
    i = flat % nx
    j = (flat // nx) % ny
    k = flat // (nx * ny)
    ijk = np.column_stack([i, j, k])
    pos = (ijk + 0.5) * dx
    return pos, grain, ijk


def substrate_points(box, dx, depth_cells):
    """The substrate block: lattice points below z = 0, sorted by k (downwards), j, i."""
    nx, ny = lattice_counts(box, dx)
    K, J, I = np.meshgrid(np.arange(depth_cells), np.arange(ny), np.arange(nx), indexing="ij")
    ijk = np.column_stack([I.ravel(), J.ravel(), -1 - K.ravel()])
    return (ijk + 0.5) * dx


def min_spacing(positions, box=None):
    """Smallest distance between two particles (periodic in x and y when box is given)."""
    from scipy.spatial import cKDTree
    p = np.asarray(positions, float)
    if len(p) < 2:
        return float("inf")
    if box is not None:
        q = p.copy()
        q[:, 0] = _wrap(q[:, 0], box[0])
        q[:, 1] = _wrap(q[:, 1], box[1])
        q[:, 2] -= q[:, 2].min()
        tree = cKDTree(q, boxsize=[box[0], box[1], q[:, 2].max() * 2 + 1.0])
    else:
        q = p
        tree = cKDTree(q)
    dist, _ = tree.query(q, k=2)
    return float(dist[:, 1].min())


# --------------------------------------------------------------------------------------
# the layer

class PowderLayer:
    """A generated powder layer (SI units). Attributes:

    centres, diameters   kept grains (after the recoater cut), grain index g = 0..n-1
    positions, types     SPH particles (type 1 substrate, 2 powder), in id order
    grain_of             grain index per particle (-1 for the substrate)
    packing_fraction     solid fraction of the kept grains in d_max <= z <= layer - d_max
                         (None when the layer is thinner than 3 d_max)
    layer_fraction       solid fraction of the kept grains in 0 <= z <= layer
    n_grains, n_particles, n_substrate, n_powder
    bed_centres, bed_diameters  every poured grain after settling
    report               the JSON report (dict)
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def data_text(self):
        """The LAMMPS data file (atom_style sph: id type rho esph cv x y z), byte-exact."""
        lx, ly = self.box
        zlo = -self.substrate_depth
        zhi = self.layer + self.headroom
        m = self.density * self.dx ** 3
        head = [
            f"LAMMPS data file: USER-SLM powder layer (lammps_slm.powder), seed {self.seed}, "
            f"{self.n_grains} grains, dx {_g(self.dx)}",
            "",
            f"{self.n_particles} atoms",
            "2 atom types",
            "",
            f"0 {_g(lx)} xlo xhi",
            f"0 {_g(ly)} ylo yhi",
            f"{_g(zlo)} {_g(zhi)} zlo zhi",
            "",
            "Masses",
            "",
            f"1 {_g(m)}",
            f"2 {_g(m)}",
            "",
            "Atoms # sph",
            "",
        ]
        p = self.positions
        rho = _g(self.density)
        rows = [f"{i + 1} {t} {rho} 0 0 {_g(a)} {_g(b)} {_g(c)}"
                for i, (t, a, b, c) in enumerate(zip(self.types.tolist(), p[:, 0].tolist(),
                                                    p[:, 1].tolist(), p[:, 2].tolist()))]
        return "\n".join(head + rows) + "\n"

    def write_data(self, path):
        text = self.data_text()
        with open(path, "w", newline="\n") as f:
            f.write(text)
        self.report["data_sha256"] = hashlib.sha256(text.encode()).hexdigest()
        return path

    def write_json(self, path):
        with open(path, "w", newline="\n") as f:
            json.dump(self.report, f, indent=1, sort_keys=True)
            f.write("\n")
        return path


def _g(v):
    """Fixed formatting of a coordinate or value (12 significant digits)."""
    return "%.12g" % v


def _check_number(option, v, minimum=None, positive=False, integer=False):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise PowderError(option, v, "not a number") from None
    if not math.isfinite(x):
        raise PowderError(option, v, "must be finite")
    if positive and not x > 0:
        raise PowderError(option, v, "must be positive")
    if minimum is not None and x < minimum:
        raise PowderError(option, v, f"must be >= {minimum}")
    if integer and x != int(x):
        raise PowderError(option, v, "must be an integer")
    return x


MAX_GRAINS = 50000


def generate(box, layer, dx, diameters, seed, substrate=0.0, law="diameter",
             density=DENSITY, edge="periodic", overfill=2.5, headroom=0.0, dem=None,
             floor=None, atom_type=2, clearance=0.9):
    """Pour, settle, cut and fill a powder layer; returns a PowderLayer (SI metres).

    With floor (positions N x 3 of the existing material's particles, in the frame of
    the first layer: its substrate's top face at z = 0) the layer is poured onto that
    uneven surface instead (a next layer on a resolidified one): see deposit(), which
    returns a PowderDeposit; substrate must then be 0.

    box        (lx, ly) of the substrate's top face; rounded to whole lattice cells
    layer      layer thickness: the recoater keeps the grains whose top is at or below it
    dx         SPH lattice spacing (<= half the smallest diameter)
    diameters  a diameter (one size), (low, high) (a range), or [(d, weight), ...]
    seed       seed of numpy's default_rng (grain sizes and pour positions)
    substrate  depth of the substrate block below z = 0 (0: powder particles only)
    law        of a range: 'diameter' (uniform in diameter) or 'volume'
    edge       'periodic' (grains across a side face cut there and continued at the
               opposite face) or 'drop' (such grains left out)
    overfill   the poured bed reaches about layer + overfill * d_max before the cut
    headroom   empty space above the layer in the data file's box
    dem        overrides of the DEM parameters (powder.DEM)
    """
    if floor is not None:
        if substrate:
            raise PowderError("substrate", substrate, "must be 0 with floor (the floor is "
                              "the existing material)")
        return deposit(floor, box, layer, dx, diameters, seed, law=law, density=density,
                       edge=edge, overfill=overfill, headroom=headroom, dem=dem,
                       atom_type=atom_type, clearance=clearance)
    t_start = time.time()
    try:
        lx, ly = (float(b) for b in box)
    except (TypeError, ValueError):
        raise PowderError("box", box, "give two side lengths lx ly") from None
    for v in (lx, ly):
        _check_number("box", v, positive=True)
    layer = _check_number("layer", layer, positive=True)
    dx = _check_number("dx", dx, positive=True)
    seed = int(_check_number("seed", seed, minimum=0, integer=True))
    substrate = _check_number("substrate", substrate, minimum=0.0)
    density = _check_number("density", density, positive=True)
    overfill = _check_number("overfill", overfill, minimum=1.0)
    headroom = _check_number("headroom", headroom, minimum=0.0)
    if edge not in ("periodic", "drop"):
        raise PowderError("edge", edge, "must be 'periodic' or 'drop'")
    S = sizes(diameters, law)
    if dx > 0.5 * S.dmin:
        raise PowderError("dx", dx, f"must not exceed half the smallest diameter "
                          f"({_g(0.5 * S.dmin)}): a grain needs at least 2 particles across")
    if layer < S.dmin:
        raise PowderError("layer", layer, f"thinner than the smallest grain ({_g(S.dmin)}): "
                          "no grain fits under the recoater")
    if min(lx, ly) < 2 * S.dmax:
        raise PowderError("box", f"{lx} {ly}", f"each side must be at least two largest "
                          f"diameters ({_g(2 * S.dmax)})")
    box, nsub = _lattice_box((lx, ly), dx, substrate)
    area = box[0] * box[1]
    # enough grains for a bed of height layer + overfill d_max at a solid fraction of 0.62
    # (a pour settles at about 0.59: the bed's surface ends above layer + 2 d_max)
    height = layer + overfill * S.dmax
    n = int(math.ceil(0.62 * area * height / S.mean_volume()))
    if n > MAX_GRAINS:
        raise PowderError("box", f"{lx} {ly}", f"needs {n} grains for the pour (more than "
                          f"{MAX_GRAINS}): use a smaller box or a thinner layer")
    rng = np.random.default_rng(seed)
    d_all = S.sample(rng, n)
    c0 = insert_random(rng, d_all, box, zlo=0.0)
    t_dem = time.time()
    c_all, dem_info = settle(d_all, box, c0, dem)
    t_dem = time.time() - t_dem
    return build(c_all, d_all, box, layer, dx, seed=seed, substrate=substrate, density=density,
                 edge=edge, headroom=headroom, sizes_spec=S, dem_info=dem_info,
                 input_extra={"box_requested": [lx, ly], "overfill": overfill, "law": law},
                 timings={"dem_s": t_dem, "start": t_start})


def _lattice_box(box, dx, substrate):
    """The box rounded to whole cells of dx; a side that already is a whole number of cells
    (to 1e-9) is kept as given, so that the same seed pours the same grains at every dx
    (nx * dx may differ from the side in the last bit, and the DEM amplifies that)."""
    nx, ny = lattice_counts(box, dx)
    sides = tuple(float(L) if abs(L / dx - n) <= 1e-9 * n else n * dx
                  for L, n in zip(box, (nx, ny)))
    nsub = int(round(substrate / dx))
    if substrate > 0 and nsub < 1:
        raise PowderError("substrate", substrate, f"must be 0 or at least dx ({_g(dx)})")
    return sides, nsub


def build(centres, diameters, box, layer, dx, seed=None, substrate=0.0, density=DENSITY,
          edge="periodic", headroom=0.0, sizes_spec=None, dem_info=None, input_extra=None,
          timings=None):
    """The layer from a settled bed (centres, diameters in m, the substrate plane z = 0,
    periodic in x and y): the recoater cut at z = layer (grains whose top is at or below
    it are kept), the SPH filling, the substrate block, the metrics and the report.
    generate() calls it after the DEM; a test or a user may call it with any bed."""
    timings = dict(timings or {})
    t_start = timings.pop("start", time.time())
    c_all = np.array(centres, float)
    d_all = np.asarray(diameters, float)
    for L in box:
        if abs(L / dx - round(L / dx)) > 1e-9 * (L / dx):
            raise PowderError("box", f"{box[0]} {box[1]}", f"build() needs whole cells of "
                              f"dx = {dx} (generate() rounds the box)")
    box, nsub = _lattice_box(box, dx, substrate)
    area = box[0] * box[1]
    dmax = float(sizes_spec.dmax if sizes_spec is not None else d_all.max())
    dem_info = dem_info or {}
    S = sizes_spec
    c_all[:, 0] = _wrap(c_all[:, 0], box[0])
    c_all[:, 1] = _wrap(c_all[:, 1], box[1])
    ov_max, ov_pairs = overlaps(c_all, d_all, box)
    wall_ov = float(max(0.0, np.max((0.5 * d_all - c_all[:, 2]) / d_all)))
    # the bed's surface: highest grain top in each column of d_max x d_max
    top_all = c_all[:, 2] + 0.5 * d_all
    mx, my = max(1, int(box[0] // dmax)), max(1, int(box[1] // dmax))
    cell = (np.minimum((c_all[:, 0] / box[0] * mx).astype(int), mx - 1) * my
            + np.minimum((c_all[:, 1] / box[1] * my).astype(int), my - 1))
    surf = np.zeros(mx * my)
    np.maximum.at(surf, cell, top_all)
    # the recoater: keep the grains whose top is at or below the blade (z = layer)
    keep = top_all <= layer * (1 + 1e-12)
    dropped_edge = 0
    if edge == "drop":
        inside = ((c_all[:, 0] - 0.5 * d_all >= 0) & (c_all[:, 0] + 0.5 * d_all <= box[0])
                  & (c_all[:, 1] - 0.5 * d_all >= 0) & (c_all[:, 1] + 0.5 * d_all <= box[1]))
        dropped_edge = int((keep & ~inside).sum())
        keep &= inside
    kc, kd = c_all[keep], d_all[keep]
    order = np.lexsort((kc[:, 0], kc[:, 1], kc[:, 2]))       # grains by height, then y, x
    kc, kd = kc[order], kd[order]
    t_fill = time.time()
    ppos, pgrain, _ = fill(kc, kd, box, dx, layer, edge)
    spos = substrate_points(box, dx, nsub)
    t_fill = time.time() - t_fill
    positions = np.vstack([spos, ppos]) if len(spos) else ppos
    types = np.concatenate([np.ones(len(spos), np.int64), np.full(len(ppos), 2, np.int64)])
    grain_of = np.concatenate([np.full(len(spos), -1, np.int64), pgrain])
    counts = np.bincount(pgrain, minlength=len(kc)) if len(pgrain) else np.zeros(len(kc), int)
    first = len(spos) + 1 + np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(kc) else []
    win = (dmax, layer - dmax)
    packing = solid_fraction(kc, kd, area, *win) if layer >= 3 * dmax else None
    bed_window = (dmax, float(surf.min()) - dmax)
    bed_packing = (solid_fraction(c_all, d_all, area, *bed_window)
                   if bed_window[1] - bed_window[0] >= dmax else None)
    layer_fraction = solid_fraction(kc, kd, area, 0.0, layer)
    grains = [{"grain": g, "x": float(kc[g, 0]), "y": float(kc[g, 1]), "z": float(kc[g, 2]),
               "diameter": float(kd[g]), "first_id": int(first[g]), "particles": int(counts[g]),
               "volume_ratio": float(counts[g] * dx ** 3 / (np.pi / 6 * kd[g] ** 3))}
              for g in range(len(kc))]
    dem_report = {k: v for k, v in dem_info.items() if k != "wall_s"}
    report = {
        "generator": "lammps_slm.powder",
        "input": dict({"box": [float(b) for b in box], "layer": layer, "dx": dx,
                       "sizes": S.spec() if S is not None else None, "seed": seed,
                       "substrate": substrate, "density": density, "edge": edge,
                       "headroom": headroom}, **(input_extra or {})),
        "box": {"x": [0.0, box[0]], "y": [0.0, box[1]],
                "z": [-nsub * dx, layer + headroom],
                "lattice": [int(round(box[0] / dx)), int(round(box[1] / dx))]},
        "substrate_depth": nsub * dx,
        "types": {"1": "substrate", "2": "powder"},
        "mass": density * dx ** 3,
        "n_particles": int(len(positions)), "n_substrate": int(len(spos)),
        "n_powder": int(len(ppos)), "n_grains": int(len(kc)),
        "n_poured": int(len(d_all)), "n_dropped_at_edge": dropped_edge,
        "packing_fraction": packing,
        "packing_window": [win[0], win[1]] if packing is not None else None,
        "layer_fraction": layer_fraction,
        "sph_layer_fraction": float(len(ppos) * dx ** 3 / (area * layer)),
        "bed_packing_fraction": bed_packing,
        "bed_window": list(bed_window) if bed_packing is not None else None,
        "bed_surface_min": float(surf.min()), "bed_surface_mean": float(surf.mean()),
        "layer_filled": bool(surf.min() >= layer),
        "overlap_max": ov_max, "overlap_pairs": ov_pairs, "wall_overlap_max": wall_ov,
        "dem": dem_report,
        "particle_grain": "ids first_id .. first_id + particles - 1 of each grain; "
                          "the substrate is ids 1 .. n_substrate",
        "grains": grains,
    }
    return PowderLayer(
        box=box, layer=layer, dx=dx, seed=seed, density=density, headroom=headroom,
        substrate_depth=nsub * dx, sizes=S, edge=edge,
        centres=kc, diameters=kd, positions=positions, types=types, grain_of=grain_of,
        packing_fraction=packing, layer_fraction=layer_fraction, bed_packing_fraction=bed_packing,
        n_grains=int(len(kc)), n_particles=int(len(positions)), n_substrate=int(len(spos)),
        n_powder=int(len(ppos)), bed_centres=c_all, bed_diameters=d_all,
        overlap_max=ov_max, report=report,
        timings=dict(timings, fill_s=t_fill, total_s=time.time() - t_start,
                     dem_steps=dem_info.get("steps")))


# --------------------------------------------------------------------------------------
# a next layer on an existing, uneven surface (multi-layer builds)

class PowderDeposit:
    """A powder layer poured onto existing material (deposit()). Attributes:

    centres, diameters   kept grains (grain index g = 0..n-1)
    positions            the new SPH particles (in id order; ids 1..n in the data file,
                         which read_data FILE add append renumbers after the existing ones)
    grain_of             grain index per new particle
    atom_type            the type of every new particle in the data file
    n_grains, n_particles, n_skipped (lattice points of the grains left empty because an
    existing particle is closer than clearance dx), min_spacing_new (between new
    particles), min_spacing_floor (new to existing), floor_surface (mean, min, max of the
    column tops), report
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def data_text(self):
        """The data file (atom_style sph: id type rho esph cv x y z) of the new particles
        only, for read_data FILE add append; byte-exact."""
        lx, ly = self.box
        m = self.density * self.dx ** 3
        p = self.positions
        zlo = min(float(p[:, 2].min()) - 0.5 * self.dx, self.layer) if len(p) else self.layer
        head = [
            f"LAMMPS data file: USER-SLM powder layer on a floor (lammps_slm.powder), seed "
            f"{self.seed}, {self.n_grains} grains, dx {_g(self.dx)}; read with 'read_data "
            f"FILE add append'",
            "",
            f"{self.n_particles} atoms",
            f"{self.atom_type} atom types",
            "",
            f"0 {_g(lx)} xlo xhi",
            f"0 {_g(ly)} ylo yhi",
            f"{_g(zlo)} {_g(self.layer + self.headroom)} zlo zhi",
            "",
            "Masses",
            "",
        ] + [f"{t} {_g(m)}" for t in range(1, self.atom_type + 1)] + ["", "Atoms # sph", ""]
        rho = _g(self.density)
        rows = [f"{i + 1} {self.atom_type} {rho} 0 0 {_g(a)} {_g(b)} {_g(c)}"
                for i, (a, b, c) in enumerate(zip(p[:, 0].tolist(), p[:, 1].tolist(),
                                                   p[:, 2].tolist()))]
        return "\n".join(head + rows) + "\n"

    write_data = PowderLayer.write_data
    write_json = PowderLayer.write_json


def floor_surface(floor, box, dx):
    """Column tops of the existing material: the highest particle (+ dx/2) in each
    column of dx x dx (x, y wrapped into the box); columns without material get the
    lowest top. Returns an array (ny, nx)."""
    f = np.asarray(floor, float)
    nx, ny = lattice_counts(box, dx)
    i = np.minimum((_wrap(f[:, 0].copy(), box[0]) / dx).astype(int), nx - 1)
    j = np.minimum((_wrap(f[:, 1].copy(), box[1]) / dx).astype(int), ny - 1)
    top = np.full(nx * ny, -np.inf)
    np.maximum.at(top, j * nx + i, f[:, 2] + 0.5 * dx)
    top[~np.isfinite(top)] = top[np.isfinite(top)].min()
    return top.reshape(ny, nx)


def deposit(floor, box, layer, dx, diameters, seed, law="diameter", density=DENSITY,
            edge="periodic", overfill=2.5, headroom=0.0, dem=None, atom_type=2,
            clearance=0.9, floor_depth=2.0):
    """Pour a powder layer onto existing material and fill it on the same global lattice.

    floor      positions (N x 3, m) of the existing particles, in the first layer's frame
               (x, y on the lattice box (0..lx, 0..ly), periodic for the pour; z = 0 the
               first substrate's top face). Of the particles with a neighbour within
               1.5 dx and inside the box (to dx/2), the particles within floor_depth dx below
               the lowest column top (columns of dx x dx) within one largest diameter
               around them become frozen DEM spheres of diameter dx (a particle's own
               volume): the grains settle on the real, uneven surface.
    box        (lx, ly): the lattice box of the first layer (whole cells of dx)
    layer      the recoater blade's height z (m, the same frame): grains whose top is at
               or below it are kept (for layer n of thickness t on a substrate whose top
               is z = 0: n t, the build platform lowered by t per layer)
    dx         the lattice spacing of the existing material; new particles sit on the
               same lattice (i + 1/2) dx, (j + 1/2) dx, (k + 1/2) dx, k of any sign
    clearance  a lattice point closer than clearance dx to an existing particle is left
               empty (existing particles that have moved: resolidified melt)
    atom_type  the type of the new particles in the data file (its header declares
               atom_type types, all of mass density dx^3)
    Other arguments as in generate(). Returns a PowderDeposit."""
    t_start = time.time()
    try:
        lx, ly = (float(b) for b in box)
    except (TypeError, ValueError):
        raise PowderError("box", box, "give two side lengths lx ly") from None
    for v in (lx, ly):
        _check_number("box", v, positive=True)
    layer = _check_number("layer", layer)
    dx = _check_number("dx", dx, positive=True)
    seed = int(_check_number("seed", seed, minimum=0, integer=True))
    density = _check_number("density", density, positive=True)
    overfill = _check_number("overfill", overfill, minimum=1.0)
    headroom = _check_number("headroom", headroom, minimum=0.0)
    clearance = _check_number("clearance", clearance, positive=True)
    floor_depth = _check_number("floor_depth", floor_depth, positive=True)
    atom_type = int(_check_number("type", atom_type, minimum=1, integer=True))
    if edge not in ("periodic", "drop"):
        raise PowderError("edge", edge, "must be 'periodic' or 'drop'")
    try:
        fl = np.array(floor, dtype=float).reshape(-1, 3)
    except (TypeError, ValueError):
        raise PowderError("floor", "...", "give the positions as an N x 3 array") from None
    if len(fl) == 0 or not np.all(np.isfinite(fl)):
        raise PowderError("floor", f"{len(fl)} positions", "need at least one finite position")
    S = sizes(diameters, law)
    if dx > 0.5 * S.dmin:
        raise PowderError("dx", dx, f"must not exceed half the smallest diameter "
                          f"({_g(0.5 * S.dmin)}): a grain needs at least 2 particles across")
    if min(lx, ly) < 2 * S.dmax:
        raise PowderError("box", f"{lx} {ly}", f"each side must be at least two largest "
                          f"diameters ({_g(2 * S.dmax)})")
    for L in (lx, ly):
        if abs(L / dx - round(L / dx)) > 1e-9 * (L / dx):
            raise PowderError("box", f"{lx} {ly}", f"must be whole cells of dx = {dx} (the "
                              "existing material's lattice box)")
    box = (lx, ly)
    area = lx * ly
    # the floor of the pour: neither detached particles (no other particle within
    # 1.5 dx: a spatter droplet is not a surface a grain rests on, and one flown high
    # would set the insertion height) nor material that bulged out of the box in x or y
    # by more than dx/2 (wrapped, it would stand at the opposite face); both still
    # count for the clearance of the new particles
    from scipy.spatial import cKDTree
    if len(fl) > 1:
        nd, _ = cKDTree(fl).query(fl, k=2)
        attached = nd[:, 1] <= 1.5 * dx
    else:
        attached = np.ones(len(fl), bool)
    inbox = ((fl[:, 0] >= -0.5 * dx) & (fl[:, 0] <= lx + 0.5 * dx)
             & (fl[:, 1] >= -0.5 * dx) & (fl[:, 1] <= ly + 0.5 * dx))
    support = fl[attached & inbox]
    if len(support) == 0:
        raise PowderError("floor", f"{len(fl)} positions", "no particle inside the box with a "
                          "neighbour within 1.5 dx")
    n_detached = int((~attached).sum())
    n_outside = int((attached & ~inbox).sum())
    surf = floor_surface(support, box, dx)
    s_min, s_mean, s_max = float(surf.min()), float(surf.mean()), float(surf.max())
    if layer < s_min + S.dmin:
        raise PowderError("layer", layer, f"the blade must be at least the smallest diameter "
                          f"({_g(S.dmin)}) above the lowest point of the floor ({_g(s_min)})")
    # the frozen floor of the DEM: the particles within floor_depth dx below the lowest
    # column top around them (columns within one largest diameter): a closed skin that
    # no grain reaches under, without the bulk of the material
    nx, ny = surf.shape[1], surf.shape[0]
    rr = int(math.ceil(S.dmax / dx))
    local = surf.copy()
    for a in range(-rr, rr + 1):
        for b in range(-rr, rr + 1):
            local = np.minimum(local, np.roll(np.roll(surf, a, axis=0), b, axis=1))
    ci = np.minimum((_wrap(support[:, 0].copy(), lx) / dx).astype(int), nx - 1)
    cj = np.minimum((_wrap(support[:, 1].copy(), ly) / dx).astype(int), ny - 1)
    fz = support[:, 2] + 0.5 * dx >= local[cj, ci] - floor_depth * dx
    obst = support[fz].copy()
    obst[:, 0] = _wrap(obst[:, 0], lx)
    obst[:, 1] = _wrap(obst[:, 1], ly)
    # grains for a bed from the mean floor top to layer + overfill d_max at 0.62
    height = layer - s_mean + overfill * S.dmax
    n = int(math.ceil(0.62 * area * height / S.mean_volume()))
    if n > MAX_GRAINS:
        raise PowderError("box", f"{lx} {ly}", f"needs {n} grains for the pour (more than "
                          f"{MAX_GRAINS}): use a smaller box or a thinner layer")
    rng = np.random.default_rng(seed)
    d_all = S.sample(rng, n)
    c0 = insert_random(rng, d_all, box, zlo=s_max)
    t_dem = time.time()
    c_all, dem_info = settle(d_all, box, c0, dem, obstacles=obst, obstacle_diameter=dx)
    t_dem = time.time() - t_dem
    c_all[:, 0] = _wrap(c_all[:, 0], lx)
    c_all[:, 1] = _wrap(c_all[:, 1], ly)
    ov_max, ov_pairs = overlaps(c_all, d_all, box)
    # grain-floor overlap (of the grain's diameter): a grain sitting on frozen spheres
    zb = min(float(fl[:, 2].min()), float(c_all[:, 2].min())) - 2 * S.dmax
    zspan = max(float(fl[:, 2].max()), float(c_all[:, 2].max())) - zb + 4 * S.dmax

    def tree_of(p):
        q = np.column_stack([_wrap(p[:, 0].copy(), lx), _wrap(p[:, 1].copy(), ly), p[:, 2] - zb])
        return cKDTree(q, boxsize=[lx, ly, 2 * zspan]), q
    ftree, _ = tree_of(fl)
    _, cq = tree_of(c_all)
    dist, _ = tree_of(obst)[0].query(cq, k=1)          # the DEM's own floor contacts
    floor_ov = float(max(0.0, np.max((0.5 * d_all + 0.5 * dx - dist) / d_all)))
    top_all = c_all[:, 2] + 0.5 * d_all
    keep = top_all <= layer * (1 + 1e-12) if layer > 0 else top_all <= layer
    dropped_edge = 0
    if edge == "drop":
        inside = ((c_all[:, 0] - 0.5 * d_all >= 0) & (c_all[:, 0] + 0.5 * d_all <= lx)
                  & (c_all[:, 1] - 0.5 * d_all >= 0) & (c_all[:, 1] + 0.5 * d_all <= ly))
        dropped_edge = int((keep & ~inside).sum())
        keep &= inside
    kc, kd = c_all[keep], d_all[keep]
    order = np.lexsort((kc[:, 0], kc[:, 1], kc[:, 2]))       # grains by height, then y, x
    kc, kd = kc[order], kd[order]
    t_fill = time.time()
    # the global lattice continued to any k: fill() works from k = 0, so the grains are
    # shifted down by a whole number K0 of cells and the heights rebuilt from k + K0
    if len(kc):
        K0 = int(math.floor(float((kc[:, 2] - 0.5 * kd).min()) / dx)) - 1
    else:
        K0 = 0
    sc = kc.copy()
    sc[:, 2] -= K0 * dx
    _, pgrain, ijk = fill(sc, kd, box, dx, layer - K0 * dx + dx, edge)
    ijk = ijk.astype(np.int64)
    ijk[:, 2] += K0
    ppos = (ijk + 0.5) * dx
    # lattice points taken (or crowded) by the existing material stay empty
    n_candidates = len(ppos)
    if len(ppos):
        _, pq = tree_of(ppos)
        dmin_f, _ = ftree.query(pq, k=1)
        ok = dmin_f >= clearance * dx
        ppos, pgrain = ppos[ok], pgrain[ok]
    t_fill = time.time() - t_fill
    n_skipped = n_candidates - len(ppos)
    if len(ppos):
        _, pq = tree_of(ppos)
        dmin_floor = float(ftree.query(pq, k=1)[0].min())
    else:
        dmin_floor = float("inf")
    dmin_new = min_spacing(ppos, box) if len(ppos) > 1 else float("inf")
    counts = (np.bincount(pgrain, minlength=len(kc)) if len(pgrain)
              else np.zeros(len(kc), int))
    first = 1 + np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(kc) else []
    grains = [{"grain": g, "x": float(kc[g, 0]), "y": float(kc[g, 1]), "z": float(kc[g, 2]),
               "diameter": float(kd[g]), "first_id": int(first[g]), "particles": int(counts[g]),
               "volume_ratio": float(counts[g] * dx ** 3 / (np.pi / 6 * kd[g] ** 3))}
              for g in range(len(kc))]
    # the powder's solid fraction between the floor's mean top and the blade (exact
    # sphere-slab volumes; a grain below the mean top counts only above it)
    slab = (s_mean, layer)
    frac = solid_fraction(kc, kd, area, *slab) if len(kc) and layer > s_mean else 0.0
    dem_report = {k: v for k, v in dem_info.items() if k != "wall_s"}
    report = {
        "generator": "lammps_slm.powder (floor)",
        "input": {"box": [lx, ly], "layer": layer, "dx": dx, "sizes": S.spec(), "seed": seed,
                  "density": density, "edge": edge, "headroom": headroom, "law": law,
                  "overfill": overfill, "atom_type": atom_type, "clearance": clearance,
                  "floor_depth": floor_depth, "floor_particles": int(len(fl))},
        "box": {"x": [0.0, lx], "y": [0.0, ly], "z_blade": layer,
                "lattice": [int(round(lx / dx)), int(round(ly / dx))]},
        "floor_surface": {"min": s_min, "mean": s_mean, "max": s_max},
        "floor_obstacles": int(len(obst)),
        "floor_detached": n_detached, "floor_outside_box": n_outside,
        "types": {str(atom_type): "powder of this layer"},
        "mass": density * dx ** 3,
        "n_particles": int(len(ppos)), "n_grains": int(len(kc)), "n_poured": int(n),
        "n_skipped_near_floor": int(n_skipped), "n_dropped_at_edge": dropped_edge,
        "layer_fraction": frac, "layer_fraction_window": [slab[0], slab[1]],
        "sph_volume_per_area": float(len(ppos) * dx ** 3 / area),
        "min_spacing_new": dmin_new, "min_spacing_floor": dmin_floor,
        "overlap_max": ov_max, "overlap_pairs": ov_pairs, "floor_overlap_max": floor_ov,
        "dem": dem_report,
        "ids": "1 .. n_particles in this file; 'read_data FILE add append' puts them after "
               "the existing ids (grain g: first_id .. first_id + particles - 1 here)",
        "grains": grains,
    }
    return PowderDeposit(
        box=box, layer=layer, dx=dx, seed=seed, density=density, headroom=headroom,
        sizes=S, edge=edge, atom_type=atom_type, centres=kc, diameters=kd, positions=ppos,
        grain_of=pgrain, n_grains=int(len(kc)), n_particles=int(len(ppos)),
        n_skipped=int(n_skipped), min_spacing_new=dmin_new, min_spacing_floor=dmin_floor,
        floor_surface=report["floor_surface"], layer_fraction=frac, overlap_max=ov_max,
        bed_centres=c_all, bed_diameters=d_all, report=report,
        timings={"dem_s": t_dem, "fill_s": t_fill, "total_s": time.time() - t_start,
                 "dem_steps": dem_info.get("steps")})


def read_positions(path):
    """Particle positions (N x 3) from a LAMMPS text dump (the last frame; columns x y z,
    or xu yu zu) or a data file (Atoms section of style sph or atomic, as write_data
    writes them): the floor of a next layer."""
    from pathlib import Path
    try:
        text = Path(path).read_text()
    except OSError as err:
        raise PowderError("floor", path, f"cannot read it ({err.strerror})") from None
    if text.startswith("ITEM:"):
        from .run import read_dump
        f = read_dump(path)[-1][1]
        for cols in (("x", "y", "z"), ("xu", "yu", "zu")):
            if all(c in f for c in cols):
                return np.column_stack([f[c] for c in cols])
        raise PowderError("floor", path, "the dump has no x y z (or xu yu zu) columns")
    lines = text.splitlines()
    start = [k for k, ln in enumerate(lines) if ln.split("#")[0].strip() == "Atoms"]
    if not start:
        raise PowderError("floor", path, "neither a dump (ITEM: lines) nor a data file with "
                          "an Atoms section")
    style = lines[start[0]].partition("#")[2].strip() or "sph"
    first = {"sph": 5, "atomic": 2}.get(style)
    if first is None:
        raise PowderError("floor", path, f"Atoms section of style '{style}': sph or atomic")
    rows = []
    for ln in lines[start[0] + 1:]:
        w = ln.split("#")[0].split()
        if not w:
            if rows:
                break
            continue
        if not w[0].lstrip("-").isdigit():
            break
        rows.append([float(v) for v in w[first:first + 3]])
    if not rows:
        raise PowderError("floor", path, "the Atoms section is empty")
    return np.array(rows)
