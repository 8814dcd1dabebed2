"""Scan paths for fix slm/laser: hatch patterns, reading, writing, the beam at a time.

A scan path file holds one segment per line (doc/fix_slm_laser.md):

    line  X0 Y0 X1 Y1 SPEED POWER    the beam moves from (X0,Y0) to (X1,Y1) at SPEED
    dwell X Y DURATION POWER         it stays at (X,Y)

POWER 0 is the laser off; a segment that starts elsewhere than the last one ended is an
instantaneous jump. :func:`hatch` lays the scan vectors of one layer over a rectangle
(serpentine or raster, at an angle, with an optional contour); :class:`ScanPath` reads,
writes and evaluates a path the way fix slm/laser does, bit for bit (doc/scanpath.md).
"""

import math
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Segment", "ScanPath", "ScanPathError", "hatch", "read", "PATTERNS"]

PATTERNS = ("serpentine", "raster")
MAX_VECTORS = 1_000_000    # a bound on hatch()'s work (a spacing typo of 1e-12 m)
# hatch()'s parameters (the command line's options are --NAME, _ as -)
HATCH_OPTIONS = ("region", "spacing", "speed", "power", "angle", "pattern", "inset", "contour",
                 "jump_speed", "delay", "min_length")


class ScanPathError(ValueError):
    """Bad input; ``option`` names the offending parameter (for the command line)."""

    def __init__(self, option, value, why):
        self.option, self.value, self.why = option, value, why
        super().__init__(f"{option} = {value}: {why}")


@dataclass(frozen=True)
class Segment:
    """One segment: kind 'line' (speed > 0) or 'dwell' (duration > 0)."""

    kind: str
    x0: float
    y0: float
    x1: float
    y1: float
    speed: float       # m/s (0 for a dwell)
    duration: float    # s
    power: float       # W

    @property
    def length(self):
        return math.hypot(self.x1 - self.x0, self.y1 - self.y0)

    @property
    def velocity(self):
        """(ux, uy) as fix slm/laser computes them: (dx/len) speed."""
        if self.kind == "dwell":
            return 0.0, 0.0
        n = math.sqrt((self.x1 - self.x0) * (self.x1 - self.x0)
                      + (self.y1 - self.y0) * (self.y1 - self.y0))
        return (self.x1 - self.x0) / n * self.speed, (self.y1 - self.y0) / n * self.speed

    def line(self):
        """The segment as a line of a path file (shortest round-trip floats)."""
        if self.kind == "dwell":
            return f"dwell {self.x0!r} {self.y0!r} {self.duration!r} {self.power!r}"
        return (f"line {self.x0!r} {self.y0!r} {self.x1!r} {self.y1!r} "
                f"{self.speed!r} {self.power!r}")


def line(x0, y0, x1, y1, speed, power):
    """A 'line' segment, checked as fix slm/laser checks it."""
    vals = [float(v) for v in (x0, y0, x1, y1, speed, power)]
    if not all(math.isfinite(v) for v in vals):
        raise ScanPathError("line", " ".join(map(repr, vals)), "not a finite number")
    x0, y0, x1, y1, speed, power = vals
    if not speed > 0.0:
        raise ScanPathError("speed", speed, "must be > 0")
    if not power >= 0.0:
        raise ScanPathError("power", power, "must be >= 0")
    n = math.sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0))
    if not n > 0.0:
        raise ScanPathError("line", f"{x0!r} {y0!r} {x1!r} {y1!r}",
                            "a line needs distinct end points (use dwell to stay)")
    return Segment("line", x0, y0, x1, y1, speed, n / speed, power)


def dwell(x, y, duration, power):
    """A 'dwell' segment."""
    x, y, duration, power = (float(v) for v in (x, y, duration, power))
    if not all(math.isfinite(v) for v in (x, y, duration, power)):
        raise ScanPathError("dwell", f"{x!r} {y!r} {duration!r} {power!r}",
                            "not a finite number")
    if not duration > 0.0:
        raise ScanPathError("duration", duration, "must be > 0")
    if not power >= 0.0:
        raise ScanPathError("power", power, "must be >= 0")
    return Segment("dwell", x, y, x, y, 0.0, duration, power)


class ScanPath:
    """A sequence of segments from the path's start (fix slm/laser's keyword start) on."""

    def __init__(self, segments=(), comment=""):
        self.segments = list(segments)
        self.comment = comment

    def __len__(self):
        return len(self.segments)

    def __eq__(self, other):
        return isinstance(other, ScanPath) and self.segments == other.segments

    # --- summary ------------------------------------------------------------------
    @property
    def duration(self):
        """Time from the start to the end of the last segment (s), summed as the fix does."""
        t = 0.0
        for s in self.segments:
            t += s.duration
        return t

    @property
    def on_time(self):
        """Time with the laser on (s)."""
        return math.fsum(s.duration for s in self.segments if s.power > 0.0)

    @property
    def energy(self):
        """Energy the beam emits over the path (J): the sum of P t over the segments.
        The material receives (1 - K) times this where it intercepts the whole beam."""
        return math.fsum(s.power * s.duration for s in self.segments)

    @property
    def scanned_length(self):
        """Length travelled with the laser on (m)."""
        return math.fsum(s.length for s in self.segments if s.power > 0.0)

    @property
    def vectors(self):
        """The 'line' segments with the laser on."""
        return [s for s in self.segments if s.kind == "line" and s.power > 0.0]

    def bounds(self):
        """(xmin, xmax, ymin, ymax) of every point the beam visits."""
        xs = [v for s in self.segments for v in (s.x0, s.x1)]
        ys = [v for s in self.segments for v in (s.y0, s.y1)]
        return min(xs), max(xs), min(ys), max(ys)

    def summary(self):
        n_jump = sum(1 for a, b in zip(self.segments, self.segments[1:])
                     if (a.x1, a.y1) != (b.x0, b.y0))
        return {"segments": len(self.segments), "vectors": len(self.vectors),
                "instant_jumps": n_jump, "duration_s": self.duration,
                "on_time_s": self.on_time, "scanned_length_m": self.scanned_length,
                "energy_J": self.energy, "bounds_m": list(self.bounds())}

    # --- the beam -----------------------------------------------------------------
    def at(self, tau):
        """(x, y, power) of the beam at time tau since the start, as fix slm/laser
        computes it (x0 + ux (tau - t0), the segments' start times summed in order):
        before the start the beam is at the first point, after the end at the last,
        with the laser off."""
        if not self.segments:
            raise ScanPathError("path", "empty", "has no segments")
        if tau < 0.0:
            return self.segments[0].x0, self.segments[0].y0, 0.0
        t0 = 0.0
        for s in self.segments:
            if tau < t0 + s.duration:
                ux, uy = s.velocity
                dt = tau - t0
                return s.x0 + ux * dt, s.y0 + uy * dt, s.power
            t0 += s.duration
        last = self.segments[-1]
        return last.x1, last.y1, 0.0

    # --- files --------------------------------------------------------------------
    def text(self):
        head = "".join(f"# {c}\n" for c in self.comment.splitlines()) if self.comment else ""
        return head + "".join(s.line() + "\n" for s in self.segments)

    def write(self, path):
        """Write the path file (floats as shortest round-trip decimals, so that fix
        slm/laser reads back exactly these numbers); returns the path."""
        path = Path(path)
        path.write_text(self.text())
        return path


def read(path):
    """Read a scan path file, with fix slm/laser's syntax and checks."""
    path = Path(path)
    segs, comments = [], []
    for n, raw in enumerate(path.read_text().splitlines(), start=1):
        body, _, comment = raw.partition("#")
        if not segs and not body.strip() and comment:
            comments.append(comment.strip())
        w = body.split()
        if not w:
            continue
        try:
            num = [float(v) for v in w[1:]]
        except ValueError:
            bad = next(v for v in w[1:] if not _is_number(v))
            raise ScanPathError(f"{path} line {n}: value", bad, "is not a number") from None
        try:
            if w[0] == "line":
                if len(num) != 6:
                    raise ScanPathError("line", " ".join(w[1:]), "needs x0 y0 x1 y1 speed power")
                segs.append(line(*num))
            elif w[0] == "dwell":
                if len(num) != 4:
                    raise ScanPathError("dwell", " ".join(w[1:]), "needs x y duration power")
                segs.append(dwell(*num))
            else:
                raise ScanPathError("segment", w[0], "unknown (line or dwell)")
        except ScanPathError as err:
            raise ScanPathError(f"{path} line {n}: {err.option}", err.value, err.why) from None
    if not segs:
        raise ScanPathError(str(path), "", "has no segments")
    return ScanPath(segs, "\n".join(comments))


def _is_number(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


# --------------------------------------------------------------------------------------
# hatch patterns

def _clip(cx, cy, dx, dy, rect):
    """The end points of the line (cx, cy) + t (dx, dy) inside rect (x0, x1, y0, y1)
    (Liang-Barsky), each with the coordinate of the edge it lies on set exactly to that
    edge; None if the line misses the rectangle."""
    lo, hi = (-math.inf, None), (math.inf, None)
    for axis, p, c, a, b in ((0, dx, cx, rect[0], rect[1]), (1, dy, cy, rect[2], rect[3])):
        if p == 0.0:
            if c < a or c > b:
                return None
            continue
        (ta, ea), (tb, eb) = sorted((((a - c) / p, a), ((b - c) / p, b)))
        if ta > lo[0]:
            lo = (ta, (axis, ea))
        if tb < hi[0]:
            hi = (tb, (axis, eb))
    if not hi[0] > lo[0]:
        return None
    ends = []
    for t, (axis, edge) in (lo, hi):
        pt = [cx + t * dx, cy + t * dy]
        pt[axis] = edge
        ends.append(tuple(pt))
    return ends


def _positive(name, value, allow_zero=False):
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ScanPathError(name, value, "must be >= 0" if allow_zero else "must be > 0")
    return v


def hatch(region, spacing, speed, power, angle=0.0, pattern="serpentine", inset=0.0,
          contour=None, jump_speed=None, delay=0.0, min_length=0.0, comment=None):
    """The scan vectors of one layer over the rectangle region = (x0, x1, y0, y1) (m).

    The vectors run at ``angle`` degrees from the x axis, ``spacing`` (m, the hatch
    distance) apart along their normal, centred on the rectangle shrunk by ``inset``
    (m) and clipped to it; the first lies on the side of the smallest normal offset.
    ``pattern`` 'serpentine' reverses every second vector, 'raster' scans them all the
    same way. ``contour`` (m, optional): first one pass around the rectangle shrunk by
    that distance, counter-clockwise from its lower left corner. Between two vectors the
    beam jumps with the laser off: instantaneously (``jump_speed`` None, the default: a
    galvanometer's jump is fast against the scan) or as a 'line' at ``jump_speed``
    (m/s); ``delay`` (s) adds a laser-off dwell at the end of each vector (before the
    jump). Speed (m/s) and power (W) are those of every laser-on segment. Returns a
    :class:`ScanPath`.
    """
    try:
        x0, x1, y0, y1 = (float(v) for v in region)
    except (TypeError, ValueError):
        raise ScanPathError("region", region, "needs four numbers x0 x1 y0 y1") from None
    if not all(math.isfinite(v) for v in (x0, x1, y0, y1)) or not (x1 > x0 and y1 > y0):
        raise ScanPathError("region", f"{x0!r} {x1!r} {y0!r} {y1!r}", "needs x1 > x0 and y1 > y0")
    spacing = _positive("spacing", spacing)
    speed = _positive("speed", speed)
    power = _positive("power", power, allow_zero=True)
    inset = _positive("inset", inset, allow_zero=True)
    delay = _positive("delay", delay, allow_zero=True)
    min_length = _positive("min_length", min_length, allow_zero=True)
    if jump_speed is not None:
        jump_speed = _positive("jump_speed", jump_speed)
    if pattern not in PATTERNS:
        raise ScanPathError("pattern", pattern, f"must be one of {', '.join(PATTERNS)}")
    a = float(angle)
    if not math.isfinite(a):
        raise ScanPathError("angle", angle, "must be a finite number of degrees")
    rect = (x0 + inset, x1 - inset, y0 + inset, y1 - inset)
    if not (rect[1] > rect[0] and rect[3] > rect[2]):
        raise ScanPathError("inset", inset, "leaves nothing of the region")
    if contour is not None:
        contour = _positive("contour", contour, allow_zero=True)
        if not (x1 - x0 > 2 * contour and y1 - y0 > 2 * contour):
            raise ScanPathError("contour", contour, "leaves nothing of the region")

    # scan direction d and normal n; exact along the axes (cos 90 degrees is not 0)
    turns = a / 90.0
    if turns == round(turns):
        dx, dy = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(round(turns)) % 4]
    else:
        dx, dy = math.cos(math.radians(a)), math.sin(math.radians(a))
    nx, ny = -dy, dx
    cx, cy = 0.5 * (rect[0] + rect[1]), 0.5 * (rect[2] + rect[3])
    # normal offsets of the corners about the centre, and the vectors centred in them
    corners = [(rect[i], rect[j]) for i in (0, 1) for j in (2, 3)]
    s = [(px - cx) * nx + (py - cy) * ny for px, py in corners]
    extent = max(s) - min(s)
    count = extent / spacing
    if count > MAX_VECTORS:
        raise ScanPathError("spacing", spacing, f"gives {count:.3g} vectors over the region "
                            f"(at most {MAX_VECTORS})")
    n_lines = int(math.floor(count * (1 + 1e-12))) + 1
    # a line that only touches a corner has no length
    min_len = max(min_length, 1e-9 * math.hypot(rect[1] - rect[0], rect[3] - rect[2]))
    vecs = []
    for k in range(n_lines):
        off = (k - 0.5 * (n_lines - 1)) * spacing
        ends = _clip(cx + off * nx, cy + off * ny, dx, dy, rect)
        if ends is None or math.dist(*ends) <= min_len:
            continue
        a0, a1 = ends
        if pattern == "serpentine" and len(vecs) % 2 == 1:
            a0, a1 = a1, a0
        vecs.append((a0, a1))
    if not vecs:
        raise ScanPathError("min_length" if min_length > 0.0 else "spacing",
                            min_length if min_length > 0.0 else spacing,
                            "leaves no vector in the region")

    segs, pos = [], None

    def go(p0, p1, laser):
        nonlocal pos
        if pos is not None and pos != p0 and jump_speed is not None:
            segs.append(line(*pos, *p0, jump_speed, 0.0))
        segs.append(line(*p0, *p1, speed, power if laser else 0.0))
        pos = p1

    if contour is not None:
        c = (x0 + contour, x1 - contour, y0 + contour, y1 - contour)
        loop = [(c[0], c[2]), (c[1], c[2]), (c[1], c[3]), (c[0], c[3]), (c[0], c[2])]
        for p0, p1 in zip(loop, loop[1:]):
            go(p0, p1, True)
        if delay > 0.0:
            segs.append(dwell(*pos, delay, 0.0))
    for p0, p1 in vecs:
        go(p0, p1, True)
        if delay > 0.0:
            segs.append(dwell(*p1, delay, 0.0))
    if comment is None:
        comment = (f"slm scanpath hatch: region {x0!r} {x1!r} {y0!r} {y1!r}, spacing {spacing!r}, "
                   f"angle {a!r}, {pattern}, speed {speed!r}, power {power!r}, inset {inset!r}"
                   + (f", contour {contour!r}" if contour is not None else "")
                   + (f", jump speed {jump_speed!r}" if jump_speed is not None else
                      ", instant jumps")
                   + (f", delay {delay!r}" if delay > 0.0 else "")
                   + (f", min length {min_length!r}" if min_length > 0.0 else ""))
    return ScanPath(segs, comment)


def plot(path, filename, region=None, title=None):
    """A PNG of the path: laser-on segments solid, laser-off moves dashed, jumps dotted."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 5))
    if region is not None:
        x0, x1, y0, y1 = region
        ax.plot([x0 * 1e3, x1 * 1e3, x1 * 1e3, x0 * 1e3, x0 * 1e3],
                [y0 * 1e3, y0 * 1e3, y1 * 1e3, y1 * 1e3, y0 * 1e3], color="0.6", lw=0.8)
    prev = None
    for k, s in enumerate(path.segments):
        if prev is not None and (prev.x1, prev.y1) != (s.x0, s.y0):
            ax.plot([prev.x1 * 1e3, s.x0 * 1e3], [prev.y1 * 1e3, s.y0 * 1e3], ":", color="0.5",
                    lw=0.8)
        if s.kind == "line":
            style = dict(color="tab:red", lw=1.5) if s.power > 0 else dict(color="0.5", lw=0.8,
                                                                            ls="--")
            ax.plot([s.x0 * 1e3, s.x1 * 1e3], [s.y0 * 1e3, s.y1 * 1e3], **style)
            if s.power > 0:
                ax.annotate("", xy=(s.x1 * 1e3, s.y1 * 1e3),
                            xytext=((0.4 * s.x0 + 0.6 * s.x1) * 1e3, (0.4 * s.y0 + 0.6 * s.y1) * 1e3),
                            arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.0))
        prev = s
    first = path.segments[0]
    ax.plot([first.x0 * 1e3], [first.y0 * 1e3], "o", color="k", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    info = path.summary()
    ax.set_title(title or f"{info['vectors']} vectors, {info['scanned_length_m'] * 1e3:.3g} mm, "
                 f"{info['duration_s'] * 1e3:.3g} ms", fontsize=9)
    fig.tight_layout()
    fig.savefig(filename, dpi=120)
    plt.close(fig)
    return filename
