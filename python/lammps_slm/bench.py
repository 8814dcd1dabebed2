"""Benchmarks: USER-SLM styles side by side with LAMMPS's built-in SPH styles."""

import json
from pathlib import Path

from .run import run_deck

BENCH = Path(__file__).resolve().parents[2] / "bench"


def _timed_runs(log):
    """The timed runs of a bench log, by round: a list of {name: {"loop", "pair",
    "atoms"}}, one dict per round of the deck. Each run after a 'BENCH name' marker is
    timed; a round ends when a name comes again."""
    rounds, pending, cur = [], None, {}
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
                if not rounds or pending in rounds[-1]:
                    rounds.append({})
                rounds[-1][pending] = cur
                pending, cur = None, {}
    return rounds


def _median(v):
    v = sorted(v)
    n = len(v)
    return 0.5 * (v[(n - 1) // 2] + v[n // 2])


def _rounds(deck, name, n, steps, np_, reps, rounds, outdir, variables, styles):
    """Every complete round of every repetition (process) of a deck on np_ ranks."""
    out = []
    for rep in range(reps):
        _, log = run_deck(BENCH / deck, dict(variables or {"n": n}, nsteps=steps,
                                             rounds=rounds),
                             np=np_, cwd=outdir, log=f"log.{name}.np{np_}.{rep}")
        out += [r for r in _timed_runs(log) if all(st in r for st in styles)]
    if not out:
        raise RuntimeError(f"{outdir}/log.{name}.np{np_}.*: no complete round of {styles}")
    return out


def side_by_side(deck, name, baseline, ours, n, steps, ranks, reps, outdir, progress,
                 variables=None, rounds=3):
    """Built-in style vs ours from one deck: the median over rounds of the ratio of the
    two styles' timed runs in the same round.

    The deck alternates the two models `rounds` times in one process (and the whole
    is repeated `reps` times): the ratio of a round compares runs a few seconds
    apart, so the drift of a shared machine's speed cancels in it, and the median
    over rounds is not pulled by a round that one of them ran in a slow spell.
    """
    outdir = Path(outdir)
    results = []
    for np_ in ranks:
        rs = _rounds(deck, name, n, steps, np_, reps, rounds, outdir, variables,
                     ("builtin", "slm"))
        natoms = rs[0]["slm"]["atoms"]
        row = {"np": np_, "particles": natoms, "steps": steps, "rounds": len(rs)}
        for style in ("builtin", "slm"):
            row[f"{style}_pair_s"] = _median([r[style]["pair"] for r in rs])
            for t in ("pair", "loop"):
                row[f"{style}_{t}_particle_steps_per_s"] = _median(
                    [natoms * steps / r[style][t] for r in rs])
        for t in ("pair", "loop"):
            ratios = [r["builtin"][t] / r["slm"][t] for r in rs]
            row[f"throughput_ratio_{t}"] = _median(ratios)
            row[f"throughput_ratio_{t}_rounds"] = ratios
        results.append(row)
        if progress:
            progress(f"  np={np_}: done")
    return {"benchmark": name, "baseline": baseline, "ours": ours,
            "note": "same particles, neighbour list and cutoff (3 dx, h = 1.5 dx) in one "
                    "process; ratio > 1 means USER-SLM is faster; the median over rounds of "
                    "the ratio within a round (rates: the median over rounds)",
            "results": results}


def conduction(n=40, steps=200, ranks=(1, 2), reps=1, outdir="bench_conduction", progress=print,
               rounds=3):
    return side_by_side("in.bench_conduction", "conduction",
                        "pair sph/heatconduction + fix sph/stationary (built-in SPH package)",
                        "pair slm/conduction + fix slm (chi(T), harmonic mean, enthalpy)",
                        n, steps, ranks, reps, outdir, progress, rounds=rounds)


def flow(n=30, steps=200, ranks=(1, 2), reps=1, outdir="bench_flow", progress=print, rounds=3):
    return side_by_side("in.bench_flow", "flow",
                        "pair sph/taitwater/morris + fix sph (built-in SPH package)",
                        "pair slm/flow + fix slm (rho0(T) EOS, Morris viscosity, dissipation, "
                        "wall pass, enthalpy)", n, steps, ranks, reps, outdir, progress,
                        rounds=rounds)


def full(n=40, steps=200, ranks=(1, 2), reps=1, outdir="bench_full", progress=print, rounds=3):
    return side_by_side("in.bench_full", "full",
                        "pair hybrid/overlay sph/taitwater/morris sph/heatconduction + fix sph "
                        "(built-in SPH package)",
                        "pair hybrid/overlay slm/flow slm/conduction slm/surface + fix slm + "
                        "fix slm/laser + fix slm/loss + fix slm/shift (the complete model, "
                        "settings of the spot deck)",
                        n, steps, ranks, reps, outdir, progress, rounds=rounds)


def powder(n=5, steps=200, ranks=(1, 2), reps=1, outdir="bench_powder", progress=print,
           rounds=3):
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
                        variables={"data": "powder.data", "dx": dx}, rounds=rounds)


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


def surface(n=24, steps=200, ranks=(1, 2), reps=1, outdir="bench_surface", progress=print,
            rounds=3):
    """Pair time of slm/surface over that of slm/flow, same drop and neighbour list:
    the median over rounds of the ratio within a round."""
    outdir = Path(outdir)
    rows = []
    for np_ in ranks:
        rs = _rounds("in.bench_surface", "surface", n, steps, np_, reps, rounds, outdir, None,
                     ("flow", "surface"))
        ratios = [r["surface"]["pair"] / r["flow"]["pair"] for r in rs]
        rows.append({"np": np_, "particles": rs[0]["flow"]["atoms"], "steps": steps,
                     "rounds": len(rs),
                     "flow_pair_s": _median([r["flow"]["pair"] for r in rs]),
                     "surface_pair_s": _median([r["surface"]["pair"] for r in rs]),
                     "surface_over_flow": _median(ratios), "surface_over_flow_rounds": ratios})
        if progress:
            progress(f"  np={np_}: done")
    return {"benchmark": "surface", "ours": "pair slm/surface", "baseline": "pair slm/flow",
            "note": "a spherical drop of radius n/2 dx with the Marangoni term active; "
                    "the median over rounds of the ratio of the warm runs' Pair time",
            "results": rows}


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
