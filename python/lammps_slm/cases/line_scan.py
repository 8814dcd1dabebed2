"""Line scan: a beam crossing a plate at constant speed deposits (1-K)P/v per
unit length; the velocity, variable and scan-path forms of the beam agree."""

import filecmp
from pathlib import Path

import numpy as np

from ..run import EXAMPLES, read_dump, run_deck

NAME = "line_scan"
DESCRIPTION = "energy per unit length (1-K)P/v of a moving beam; path file = variables exactly"
DECK = EXAMPLES / "line_scan" / "in.line_scan"
P, K = 100.0, 0.73
RESOLUTIONS = {"ci": {"dx": 20e-6, "v": 0.5}, "paper": {"dx": 10e-6, "v": 0.5}}


def run(resolution="ci", np_ranks=2, outdir=".", plot=False, progress=None):
    cfg = RESOLUTIONS[resolution]
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    walls = {}
    for mode in ("velocity", "variable", "path"):
        walls[mode], _ = run_deck(DECK, {"mode": mode, "dx": cfg["dx"], "v": cfg["v"], "P": P,
                                         "out": f"line_{mode}.dump"},
                                  np=np_ranks, cwd=outdir, log=f"log.{mode}", progress=progress)
    fr = read_dump(outdir / "line_path.dump")[-1][1]
    # energy per unit length in slabs along the track, away from its ends
    # (0.2 and 1.4 mm; the beam radius is 0.1 mm)
    ref = (1 - K) * P / cfg["v"]
    edges = np.linspace(0.5e-3, 1.1e-3, 7)
    per_len = [float(fr["f_laser[2]"][(fr["x"] >= a) & (fr["x"] < b)].sum() / (b - a))
               for a, b in zip(edges[:-1], edges[1:])]
    err = float(max(abs(e / ref - 1) for e in per_len))
    same_dump = {m: filecmp.cmp(outdir / "line_velocity.dump", outdir / f"line_{m}.dump",
                                shallow=False) for m in ("variable", "path")}
    # beam positions while the laser is on (the path holds the end point after it)
    h = {m: np.loadtxt(outdir / f"line_{m}.dump.hist") for m in ("velocity", "variable", "path")}
    on = h["velocity"][:, 2] > 0
    same_x = {m: bool(np.array_equal(h["velocity"][on, 1], h[m][on, 1])) for m in ("variable", "path")}
    m = {"np": np_ranks, "dx": cfg["dx"], "speed": cfg["v"], "energy_per_length_ref_J_m": ref,
         "energy_per_length_J_m": per_len, "max_rel_error_per_length": err,
         "dump_identical_variable": same_dump["variable"], "dump_identical_path": same_dump["path"],
         "beam_x_identical_variable": same_x["variable"], "beam_x_identical_path": same_x["path"],
         "wall_time_s": sum(walls.values())}
    ident = all(same_dump.values()) and all(same_x.values())
    crit = {"max_rel_error_per_length": {"value": err, "max": 5e-3, "passed": err <= 5e-3},
            "path_variable_identical": {"value": 1.0 if ident else 0.0, "min": 1.0, "passed": ident}}
    return {"case": NAME, "resolution": resolution, "metrics": m,
            "reference": {"energy_per_length": "(1-K)P/v"}, "criteria": crit,
            "passed": all(c["passed"] for c in crit.values()),
            "files": {"dump": str(outdir / "line_path.dump")}}
