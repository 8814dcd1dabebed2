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



def conduction(n=40, steps=200, ranks=(1, 2), reps=3, outdir="bench_out", progress=print):
    """slm/conduction vs sph/heatconduction; min over reps of the warm run's Pair time.

    The 'BENCH name' print comes after the warm-up run and before the timed one,
    so the run after each marker is the timed one.
    """
    outdir = Path(outdir)
    results = []
    for np_ in ranks:
        best = {}
        for rep in range(reps):
            wall, log = run_deck(BENCH / "in.bench_conduction", {"n": n, "nsteps": steps},
                                 np=np_, cwd=outdir, log=f"log.conduction.np{np_}.{rep}")
            for name, r in _timed_runs(log).items():
                if name not in best or r["pair"] < best[name]["pair"]:
                    best[name] = r
        natoms = best["slm"]["atoms"]
        row = {"np": np_, "particles": natoms, "steps": steps}
        for name in ("builtin", "slm"):
            row[f"{name}_pair_s"] = best[name]["pair"]
            row[f"{name}_pair_particle_steps_per_s"] = natoms * steps / best[name]["pair"]
            row[f"{name}_loop_particle_steps_per_s"] = natoms * steps / best[name]["loop"]
        row["throughput_ratio_pair"] = (row["slm_pair_particle_steps_per_s"]
                                        / row["builtin_pair_particle_steps_per_s"])
        row["throughput_ratio_loop"] = (row["slm_loop_particle_steps_per_s"]
                                        / row["builtin_loop_particle_steps_per_s"])
        results.append(row)
        if progress:
            progress(f"  np={np_}: done")
    return {"benchmark": "conduction",
            "baseline": "pair sph/heatconduction + fix sph/stationary (built-in SPH package)",
            "ours": "pair slm/conduction + fix slm (chi(T), harmonic mean, enthalpy)",
            "note": "same particles, neighbour list and cutoff (3 dx, h = 1.5 dx) in one "
                    "process; ratio > 1 means USER-SLM is faster; min of reps",
            "results": results}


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


BENCHMARKS = {"conduction": conduction}


def write_json(res, path):
    Path(path).write_text(json.dumps(res, indent=2) + "\n")
