"""Benchmarks: USER-SLM styles side by side with LAMMPS's built-in SPH styles."""

import json
from pathlib import Path

from .run import run_deck

BENCH = Path(__file__).resolve().parents[2] / "bench"


def _timed_runs(log):
    """Pair and loop seconds of the runs that follow each 'BENCH name' marker."""
    out, pending, cur = {}, None, {}
    with open(log) as f:
        for line in f:
            if line.startswith("BENCH "):
                pending = line.split()[1]
                continue
            if line.startswith("Loop time of") and pending:
                cur = {"loop": float(line.split()[3]), "atoms": int(line.split()[-2])}
            s = [p.strip() for p in line.split("|")]
            if pending and cur and s[0] == "Pair" and len(s) >= 3:
                cur["pair"] = float(s[2])
                out[pending] = cur
                pending, cur = None, {}
    return out



def side_by_side(deck, name, baseline, ours, n, steps, ranks, reps, outdir, progress,
                 variables=None):
    """Built-in style vs ours from one deck; min over reps of the warm run's Pair time.

    The 'BENCH name' print comes after the warm-up run and before the timed one,
    so the run after each marker is the timed one.
    """
    outdir = Path(outdir)
    results = []
    for np_ in ranks:
        best = {}
        for rep in range(reps):
            wall, log = run_deck(BENCH / deck, dict(variables or {"n": n}, nsteps=steps),
                                 np=np_, cwd=outdir, log=f"log.{name}.np{np_}.{rep}")
            for style, r in _timed_runs(log).items():
                if style not in best or r["pair"] < best[style]["pair"]:
                    best[style] = r
        natoms = best["slm"]["atoms"]
        row = {"np": np_, "particles": natoms, "steps": steps}
        for style in ("builtin", "slm"):
            row[f"{style}_pair_s"] = best[style]["pair"]
            row[f"{style}_pair_particle_steps_per_s"] = natoms * steps / best[style]["pair"]
            row[f"{style}_loop_particle_steps_per_s"] = natoms * steps / best[style]["loop"]
        row["throughput_ratio_pair"] = (row["slm_pair_particle_steps_per_s"]
                                        / row["builtin_pair_particle_steps_per_s"])
        row["throughput_ratio_loop"] = (row["slm_loop_particle_steps_per_s"]
                                        / row["builtin_loop_particle_steps_per_s"])
        results.append(row)
        if progress:
            progress(f"  np={np_}: done")
    return {"benchmark": name, "baseline": baseline, "ours": ours,
            "note": "same particles, neighbour list and cutoff (3 dx, h = 1.5 dx) in one "
                    "process; ratio > 1 means USER-SLM is faster; min of reps",
            "results": results}


def conduction(n=40, steps=200, ranks=(1, 2), reps=3, outdir="bench_conduction", progress=print):
    return side_by_side("in.bench_conduction", "conduction",
                        "pair sph/heatconduction + fix sph/stationary (built-in SPH package)",
                        "pair slm/conduction + fix slm (chi(T), harmonic mean, enthalpy)",
                        n, steps, ranks, reps, outdir, progress)


def flow(n=30, steps=200, ranks=(1, 2), reps=3, outdir="bench_flow", progress=print):
    return side_by_side("in.bench_flow", "flow",
                        "pair sph/taitwater/morris + fix sph (built-in SPH package)",
                        "pair slm/flow + fix slm (rho0(T) EOS, Morris viscosity, dissipation, "
                        "wall pass, enthalpy)", n, steps, ranks, reps, outdir, progress)


def full(n=40, steps=200, ranks=(1, 2), reps=3, outdir="bench_full", progress=print):
    return side_by_side("in.bench_full", "full",
                        "pair hybrid/overlay sph/taitwater/morris sph/heatconduction + fix sph "
                        "(built-in SPH package)",
                        "pair hybrid/overlay slm/flow slm/conduction slm/surface + fix slm + "
                        "fix slm/laser + fix slm/loss + fix slm/shift (the complete model, "
                        "settings of the spot deck)",
                        n, steps, ranks, reps, outdir, progress)


def powder(n=5, steps=200, ranks=(1, 2), reps=3, outdir="bench_powder", progress=print):
    """The powder-track case (SPEC 3.4 geometry) at dx = n um with uniform 25 um grains."""
    from . import powder as pw
    from .cases.powder_track import GEOMETRY
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    dx = n * 1e-6
    layer = pw.generate(box=GEOMETRY["box"], layer=GEOMETRY["layer"], dx=dx, diameters=25e-6,
                        seed=1, substrate=GEOMETRY["substrate"], headroom=GEOMETRY["layer"])
    layer.write_data(outdir / "powder.data")
    return side_by_side("in.bench_powder", "powder",
                        "pair hybrid/overlay sph/taitwater/morris sph/heatconduction + fix sph "
                        "(built-in SPH package)",
                        "the complete model of examples/powder_track (flow, conduction, "
                        "surface tension with Sahoo sigma(T), laser, losses, gravity)",
                        n, steps, ranks, reps, outdir, progress,
                        variables={"data": "powder.data", "dx": dx})


def table(res):
    lines = [f"benchmark {res['benchmark']}: {res['ours']}  vs  {res['baseline']}",
             f"{'np':>3} {'particles':>9} {'built-in Mps/s':>15} {'USER-SLM Mps/s':>15} "
             f"{'ratio pair':>10} {'ratio loop':>10}"]
    for r in res["results"]:
        lines.append(f"{r['np']:>3} {r['particles']:>9} "
                     f"{r['builtin_pair_particle_steps_per_s'] / 1e6:>15.3f} "
                     f"{r['slm_pair_particle_steps_per_s'] / 1e6:>15.3f} "
                     f"{r['throughput_ratio_pair']:>10.3f} {r['throughput_ratio_loop']:>10.3f}")
    lines.append("(Mps/s: million particle-steps per second of the pair computation)")
    return "\n".join(lines)


def surface(n=24, steps=200, ranks=(1, 2), reps=3, outdir="bench_surface", progress=print):
    """Pair time of slm/surface over that of slm/flow, same drop and neighbour list."""
    outdir = Path(outdir)
    rows = []
    for np_ in ranks:
        best = {}
        for rep in range(reps):
            wall, log = run_deck(BENCH / "in.bench_surface", {"n": n, "nsteps": steps}, np=np_,
                                 cwd=outdir, log=f"log.surface.np{np_}.{rep}")
            for style, r in _timed_runs(log).items():
                if style not in best or r["pair"] < best[style]["pair"]:
                    best[style] = r
        rows.append({"np": np_, "particles": best["flow"]["atoms"], "steps": steps,
                     "flow_pair_s": best["flow"]["pair"], "surface_pair_s": best["surface"]["pair"],
                     "surface_over_flow": best["surface"]["pair"] / best["flow"]["pair"]})
        if progress:
            progress(f"  np={np_}: done")
    return {"benchmark": "surface", "ours": "pair slm/surface", "baseline": "pair slm/flow",
            "note": "a spherical drop of radius n/2 dx with the Marangoni term active; "
                    "min of reps of the warm run's Pair time", "results": rows}


def surface_table(res):
    lines = ["benchmark surface: pair slm/surface against pair slm/flow, same particles",
             f"{'np':>3} {'particles':>9} {'flow pair s':>12} {'surface pair s':>15} {'ratio':>7}"]
    for r in res["results"]:
        lines.append(f"{r['np']:>3} {r['particles']:>9} {r['flow_pair_s']:>12.3f} "
                     f"{r['surface_pair_s']:>15.3f} {r['surface_over_flow']:>7.3f}")
    lines.append("(ratio: cost of the surface pass relative to the flow pass)")
    return "\n".join(lines)


BENCHMARKS = {"conduction": conduction, "flow": flow, "surface": surface, "full": full,
              "powder": powder}


def write_json(res, path):
    Path(path).write_text(json.dumps(res, indent=2) + "\n")


def stefan(dxs=(0.1, 0.05, 0.02, 0.01), ranks=(1,), outdir="bench_stefan", progress=print,
           **_):
    """Stefan case over resolutions: errors, observed convergence order, wall time."""
    import numpy as np
    from .cases import stefan as case
    rows = []
    for dx in dxs:
        res = case.run("paper", np_ranks=ranks[0], outdir=Path(outdir) / f"dx{dx:g}", dx=dx,
                       plot=True)
        m = res["metrics"]
        rows.append({k: m[k] for k in ("dx", "particles", "np", "wall_time_s",
                                       "max_rel_error_t1", "max_rel_error_t4",
                                       "l2_rel_error_t1", "l2_rel_error_t4",
                                       "front_error_t1", "front_error_t4",
                                       "energy_balance_rel_error")})
        if progress:
            progress(f"  dx={dx:g}: max rel error t1 {m['max_rel_error_t1']:.3e} "
                     f"t4 {m['max_rel_error_t4']:.3e}, {m['wall_time_s']:.0f} s")
    orders = {}
    for key in ("max_rel_error_t1", "max_rel_error_t4", "l2_rel_error_t1", "l2_rel_error_t4"):
        x = np.log([r["dx"] for r in rows])
        y = np.log([r[key] for r in rows])
        orders[key] = float(np.polyfit(x, y, 1)[0]) if len(rows) > 1 else None
        orders[key + "_pairwise"] = [float((y[k + 1] - y[k]) / (x[k + 1] - x[k]))
                                     for k in range(len(rows) - 1)]
    return {"benchmark": "stefan", "paper_claim_max_rel_error": 3e-4, "results": rows,
            "convergence_order": orders}


def stefan_table(res):
    lines = ["Stefan problem (SPEC 3.1): maximum / L2 relative error of T",
             f"{'dx':>6} {'N':>6} {'max t=1':>10} {'max t=4':>10} {'L2 t=1':>10} {'L2 t=4':>10}"
             f" {'front t=4':>10} {'wall s':>8}"]
    for r in res["results"]:
        lines.append(f"{r['dx']:>6g} {r['particles']:>6} {r['max_rel_error_t1']:>10.3e} "
                     f"{r['max_rel_error_t4']:>10.3e} {r['l2_rel_error_t1']:>10.3e} "
                     f"{r['l2_rel_error_t4']:>10.3e} {r['front_error_t4']:>10.3e} "
                     f"{r['wall_time_s']:>8.0f}")
    o = res["convergence_order"]
    lines.append(f"observed order (least squares): max t=1 {o['max_rel_error_t1']:.2f}, "
                 f"max t=4 {o['max_rel_error_t4']:.2f}, L2 t=1 {o['l2_rel_error_t1']:.2f}, "
                 f"L2 t=4 {o['l2_rel_error_t4']:.2f}")
    lines.append(f"paper's claim: max error <= {res['paper_claim_max_rel_error']:.1e}")
    return "\n".join(lines)


BENCHMARKS["stefan"] = stefan
TABLES = {"conduction": table, "flow": table, "full": table, "powder": table, "surface": surface_table, "stefan": stefan_table}
