"""The 'slm' command: verify, bench, demo, run, powder, plugin-path."""

import argparse
import json
import re
import sys
import time
from pathlib import Path


def _progress_printer(total_hint=None):
    """Prints thermo lines of a running deck as a one-line progress display."""
    state = {"t0": time.time()}

    def show(line):
        s = line.split()
        try:
            ok = len(s) > 1 and s[0].isdigit() and float(s[1]) >= 0.0    # a thermo row
        except ValueError:
            ok = False
        if ok:
            el = time.time() - state["t0"]
            msg = f"\r  step {s[0]:>9}  t = {s[1]:>10}  ({el:6.1f} s)"
            sys.stderr.write(msg)
            sys.stderr.flush()
        elif line.startswith("Loop time"):
            sys.stderr.write("\n")
    return show


def cmd_verify(a):
    from .cases import CASES
    if a.list or not a.case:
        for name, mod in CASES.items():
            print(f"{name:20s} {mod.DESCRIPTION}  (resolutions: {', '.join(mod.RESOLUTIONS)})")
        return 0
    if a.case not in CASES:
        print(f"slm verify: unknown case '{a.case}'; slm verify --list shows them", file=sys.stderr)
        return 2
    mod = CASES[a.case]
    if a.resolution not in mod.RESOLUTIONS:
        print(f"slm verify {a.case}: unknown resolution '{a.resolution}' (this case has "
              f"{', '.join(mod.RESOLUTIONS)})", file=sys.stderr)
        return 2
    deck_vars = {}
    for item in a.var:
        name, sep, value = item.partition("=")
        if not sep or not name:
            print(f"slm verify: --var '{item}': expected NAME=VALUE", file=sys.stderr)
            return 2
        deck_vars[name] = value
    if deck_vars and not getattr(mod, "DECK_VARIABLES", False):
        print(f"slm verify {a.case}: --var is not supported by this case (its deck "
              "variables are fixed by the resolution)", file=sys.stderr)
        return 2
    out = Path(a.out or f"verify_{a.case}_{a.resolution}")
    head = f"slm verify {a.case} --resolution {a.resolution} --np {a.np}" + \
        "".join(f" --var {k}={v}" for k, v in deck_vars.items())
    if a.measure:
        # the files of a run already there: a long run measured between its pieces
        fn = getattr(mod, "measure_files", None)
        if fn is None:
            have = ", ".join(n for n, m in CASES.items() if hasattr(m, "measure_files"))
            print(f"slm verify {a.case}: --measure is not supported by this case (cases "
                  f"that can measure a folder: {have})", file=sys.stderr)
            return 2
        if not a.out or not out.is_dir():
            print(f"slm verify {a.case} --measure: --out must name the folder of a run "
                  f"(got {a.out!r})", file=sys.stderr)
            return 2
        print(f"{head} --measure  (the run in {out})")
        try:
            res = fn(out, resolution=a.resolution, np_ranks=a.np, **deck_vars)
        except FileNotFoundError as e:
            print(f"slm verify {a.case} --measure: {out} holds no output of a run of this "
                  f"case that can be measured ({e})", file=sys.stderr)
            return 2
    else:
        print(f"{head}  (output in {out})")
        res = mod.run(resolution=a.resolution, np_ranks=a.np, outdir=out,
                      progress=None if a.quiet else _progress_printer(), **deck_vars)
    print(summary(res))
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
        print(f"metrics written to {a.json}")
    return 0 if res["passed"] else 1


def summary(res):
    lines = [f"case {res['case']} ({res['resolution']}): {'PASSED' if res['passed'] else 'FAILED'}"]
    for k, v in res["metrics"].items():
        lines.append(f"  {k:32s} {v:.6g}" if isinstance(v, float) else f"  {k:32s} {v}")
    lines.append("  criteria:")
    for k, c in res["criteria"].items():
        bound = f"<= {c['max']:.3g}" if "max" in c else f">= {c['min']:.3g}"
        lines.append(f"    {k:30s} {c['value']:.4g} {bound}  {'ok' if c['passed'] else 'FAIL'}")
    for k, f in res.get("files", {}).items():
        lines.append(f"  {k}: {f}")
    return "\n".join(lines)


def cmd_bench(a):
    from . import bench
    if a.name not in bench.BENCHMARKS:
        print(f"slm bench: unknown benchmark '{a.name}' (have: {', '.join(bench.BENCHMARKS)})",
              file=sys.stderr)
        return 2
    ranks = a.np
    size = {} if a.n is None else {"n": a.n}
    if a.reps < 1 or a.rounds < 1 or a.steps < 1:
        print(f"slm bench: --reps, --rounds and --steps must be >= 1 (got {a.reps}, {a.rounds}, "
              f"{a.steps})", file=sys.stderr)
        return 2
    res = bench.BENCHMARKS[a.name](steps=a.steps, ranks=ranks, reps=a.reps, rounds=a.rounds,
                                   outdir=a.out or f"bench_{a.name}", **size)
    print(bench.TABLES[a.name](res))
    if a.json:
        bench.write_json(res, a.json)
        print(f"results written to {a.json}")
    return 0


def cmd_demo(a):
    """The main job of 'make demo': laser spot melting of 304 steel (SPEC 3.3) at the
    coarse resolution (dx = 25 um) on 2 ranks, with the melt-pool table."""
    from .cases import spot_melting
    out = Path(a.out)
    print("USER-SLM demo: laser spot melting of 304 stainless steel (SPEC 3.3), 1967 W, "
          "dx = 25 um (36 864 particles), 2 MPI ranks; the first 1.2 ms of the 3 ms pulse "
          "(the full coarse run reaches 3 ms with particle shifting, but as a crater and "
          "losing particles from 2.2 ms: doc/verification.md)")
    res = spot_melting.run(resolution="short", np_ranks=a.np, outdir=out,
                           progress=_progress_printer())
    print(summary(res))
    print(f"\nmelt pool at t = {res['metrics']['t_end_s'] * 1e3:.2f} ms (the references are at the "
          "end of the 3 ms pulse) against the experiment and the SPH results of SPEC 3.3:")
    print(res["table"])
    (out / "spot_melting.json").write_text(json.dumps(res, indent=2) + "\n")
    print(f"cross-section: {res['files']['cross_section']}")
    return 0 if res["passed"] else 1


def cmd_run(a):
    from .run import run_deck
    variables = dict(v.split("=", 1) for v in a.var)
    wall, log = run_deck(Path(a.deck).resolve(), variables, np=a.np, cwd=a.out or ".",
                         progress=lambda line: sys.stdout.write(line))
    print(f"wall time {wall:.1f} s, log {log}")
    return 0


def _parse_sizes(text):
    """'d1:w1,d2:w2,...' -> [(d1, w1), ...] (a bare 'd' has weight 1)."""
    from .powder import PowderError
    pairs = []
    for item in text.split(","):
        parts = item.strip().split(":")
        try:
            if len(parts) == 1:
                pairs.append((float(parts[0]), 1.0))
            elif len(parts) == 2:
                pairs.append((float(parts[0]), float(parts[1])))
            else:
                raise ValueError
        except ValueError:
            raise PowderError("sizes", text, f"'{item}' is not DIAMETER:WEIGHT") from None
    return pairs


def cmd_powder(a):
    """Pour, settle (DEM with LAMMPS GRANULAR), cut and fill a powder layer."""
    from . import powder
    try:
        given = [o for o, v in (("--diameter", a.diameter), ("--range", a.range),
                                ("--sizes", a.sizes)) if v is not None]
        if len(given) != 1:
            raise powder.PowderError("--diameter/--range/--sizes", " ".join(given) or "none",
                                     "give exactly one size distribution")
        if a.law != "diameter" and a.range is None:
            raise powder.PowderError("--law", a.law, "applies to --range only")
        spec = (a.diameter if a.diameter is not None else
                tuple(a.range) if a.range is not None else _parse_sizes(a.sizes))
        if a.type is not None and a.floor is None:
            raise powder.PowderError("--type", a.type, "applies to --floor only")
        floor = powder.read_positions(a.floor) if a.floor is not None else None
        layer = powder.generate(box=a.box, layer=a.layer, dx=a.dx, diameters=spec, seed=a.seed,
                                substrate=a.substrate, law=a.law, density=a.density,
                                edge=a.edge, headroom=a.headroom, floor=floor,
                                atom_type=a.type if a.type is not None else 2)
    except powder.PowderError as err:
        opt = err.option if err.option.startswith("-") else "--" + err.option.split()[0]
        print(f"slm powder: {opt} {err.value}: {err.why}", file=sys.stderr)
        return 2
    except RuntimeError as err:
        print(f"slm powder: {err}", file=sys.stderr)
        return 1
    layer.write_data(a.data)
    dem = layer.report["dem"]
    if not dem["settled"]:
        print(f"slm powder: warning: the DEM stopped after {dem['time_units']:.0f} time units "
              f"before settling (kinetic energy {dem['ke_ratio']:.2e} m g d per grain)",
              file=sys.stderr)
    if layer.n_grains == 0:
        print("slm powder: warning: no grain fits under the blade (the data file holds the "
              "substrate only)", file=sys.stderr)
    if a.floor is not None:
        r = layer.report
        print(f"{layer.n_grains} grains ({r['n_poured']} poured) on the floor of {a.floor} "
              f"({r['floor_obstacles']} of its {r['input']['floor_particles']} particles in "
              f"the DEM), {layer.n_particles} particles of type {layer.atom_type} "
              f"({layer.n_skipped} lattice points left empty next to the floor)")
        print(f"solid fraction {layer.layer_fraction:.4f} (floor's mean top to the blade); "
              f"min spacing {layer.min_spacing_new / a.dx:.3f} dx (new), "
              f"{layer.min_spacing_floor / a.dx:.3f} dx (to the floor)")
        return _powder_tail(a, layer, f" (read_data {a.data} add append)")
    print(f"{layer.n_grains} grains ({layer.report['n_poured']} poured), "
          f"{layer.n_particles} particles ({layer.n_substrate} substrate, {layer.n_powder} powder)")
    pf, bp = layer.packing_fraction, layer.report["bed_packing_fraction"]
    print(f"packing fraction: layer {layer.layer_fraction:.4f} (0 <= z <= layer), "
          + (f"window {pf:.4f}, " if pf is not None else "")
          + ("settled bed " + (f"{bp:.4f}" if bp is not None else
                                 "n/a (bed shallower than 3 diameters)")))
    return _powder_tail(a, layer, "")


def _powder_tail(a, layer, how):
    """The last lines of 'slm powder' (a layer or a deposit): DEM figures, files."""
    print(f"largest DEM overlap {layer.overlap_max:.2e} of a diameter; "
          f"DEM {layer.timings['dem_s']:.1f} s, total {layer.timings['total_s']:.1f} s")
    print(f"data file {a.data}{how}")
    if a.json:
        layer.write_json(a.json)
        print(f"report {a.json}")
    return 0


def cmd_scanpath(a):
    """Write a hatch pattern as a scan path file, or summarise an existing one."""
    from . import scanpath
    try:
        if a.action == "info":
            if a.file is None:
                raise scanpath.ScanPathError("info", "FILE", "needs a path file")
            path = scanpath.read(a.file)
            region = None
        else:
            if a.file is not None:
                raise scanpath.ScanPathError("hatch", a.file, "takes no file (it writes --out)")
            missing = [o for o, v in (("--region", a.region), ("--spacing", a.spacing),
                                      ("--speed", a.speed), ("--power", a.power)) if v is None]
            if missing:
                raise scanpath.ScanPathError(missing[0], "none", "is required by 'hatch'")
            region = a.region
            path = scanpath.hatch(region=region, spacing=a.spacing, speed=a.speed,
                                  power=a.power, angle=a.angle, pattern=a.pattern,
                                  inset=a.inset, contour=a.contour, jump_speed=a.jump_speed,
                                  delay=a.delay, min_length=a.min_length)
    except scanpath.ScanPathError as err:
        opt = ("--" + err.option.replace("_", "-") if err.option in scanpath.HATCH_OPTIONS
               else err.option)
        print(f"slm scanpath: {opt} {err.value}: {err.why}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"slm scanpath: {err}", file=sys.stderr)
        return 2
    info = path.summary()
    if a.action == "hatch":
        path.write(a.out)
    print(f"{info['vectors']} vectors in {info['segments']} segments "
          f"({info['instant_jumps']} instantaneous jumps): scanned {info['scanned_length_m']:.6g} m "
          f"in {info['duration_s']:.6g} s (laser on {info['on_time_s']:.6g} s), "
          f"emitted {info['energy_J']:.6g} J")
    b = info["bounds_m"]
    print(f"beam within x {b[0]:.6g}..{b[1]:.6g} m, y {b[2]:.6g}..{b[3]:.6g} m")
    if a.action == "hatch":
        print(f"path file {a.out}")
    if a.json:
        Path(a.json).write_text(json.dumps(info, indent=1) + "\n")
        print(f"report {a.json}")
    if a.plot:
        scanpath.plot(path, a.plot, region=region)
        print(f"plot {a.plot}")
    return 0


def cmd_plugin_path(a):
    from . import plugin_path
    print(plugin_path())
    return 0


def ranks_type(text):
    """--np: a rank count >= 1 (argparse's error otherwise, not a run on no ranks)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a rank count, got '{text}'") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"rank count must be >= 1, got {n}")
    return n


def rank_list_type(text):
    """slm bench --np: comma-separated rank counts, each >= 1."""
    return tuple(ranks_type(r) for r in text.split(","))


def main(argv=None):
    p = argparse.ArgumentParser(prog="slm", description="USER-SLM: SPH laser melting in LAMMPS")
    sub = p.add_subparsers(dest="cmd", required=True)

    v = sub.add_parser("verify", help="run a verification case and report its metrics")
    v.add_argument("case", nargs="?")
    v.add_argument("--list", action="store_true", help="list the cases")
    v.add_argument("--resolution", default="ci",
                   help="ci (default), paper, or another of the case's (slm verify --list)")
    v.add_argument("--np", type=ranks_type, default=2, help="MPI ranks (default 2)")
    v.add_argument("--json", help="write metrics, references and verdict to this file")
    v.add_argument("--out", help="output folder")
    v.add_argument("--quiet", action="store_true")
    v.add_argument("--measure", action="store_true",
                   help="run nothing: measure the run already in --out (finished, or the "
                        "pieces of a long run so far; spot_melting, powder_track)")
    v.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                   help="set a deck variable (cases with free deck variables: spot_melting, "
                        "powder_track, hatch, gaussian_conduction, static_drop, "
                        "square_droplet, marangoni_layer, oscillating_drop), e.g. "
                        "--var deposit=point")
    v.set_defaults(func=cmd_verify)

    b = sub.add_parser("bench", help="benchmark against LAMMPS's built-in SPH styles")
    b.add_argument("name", help="conduction | flow | surface | full | powder | stefan")
    b.add_argument("--np", type=rank_list_type, default=(1, 2),
                   help="comma-separated rank counts (default 1,2; stefan uses the first)")
    b.add_argument("--n", type=int, default=None,
                   help="size: lattice points per side (conduction 40, flow 30, surface 24, "
                        "full 40), or dx in um (powder, default 5)")
    b.add_argument("--steps", type=int, default=200)
    b.add_argument("--reps", type=int, default=1,
                   help="LAMMPS processes per rank count (default 1)")
    b.add_argument("--rounds", type=int, default=3,
                   help="rounds per process: the two models in turn, the ratio taken within "
                        "each round, the median reported (default 3)")
    b.add_argument("--json")
    b.add_argument("--out")
    b.set_defaults(func=cmd_bench)

    d = sub.add_parser("demo", help="the main example (what 'make demo' runs)")
    d.add_argument("--np", type=ranks_type, default=2)
    d.add_argument("--out", default="out/demo")
    d.set_defaults(func=cmd_demo)

    r = sub.add_parser("run", help="run a deck with the plugin loaded")
    r.add_argument("deck")
    r.add_argument("--np", type=ranks_type, default=1)
    r.add_argument("--var", action="append", default=[], metavar="NAME=VALUE")
    r.add_argument("--out")
    r.set_defaults(func=cmd_run)

    w = sub.add_parser("powder", help="generate a settled powder layer (DEM) as an SPH data file",
                       description="Pour grains onto the substrate plane with LAMMPS's GRANULAR "
                       "package, settle them, keep those below the recoater (layer "
                       "thickness) and fill them with SPH particles on the lattice of "
                       "spacing dx (doc/powder.md). Lengths in m.")
    # negative numbers in e-notation are values (so that '--diameter -25e-6' reaches the
    # range check and its message instead of argparse's 'expected one argument')
    w._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
    w.add_argument("--box", nargs=2, type=float, required=True, metavar=("LX", "LY"))
    w.add_argument("--layer", type=float, required=True,
                   help="layer thickness (m); with --floor the blade's height z (m)")
    w.add_argument("--dx", type=float, required=True, help="SPH lattice spacing (m)")
    w.add_argument("--diameter", type=float, help="one grain size (m)")
    w.add_argument("--range", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="diameters in LOW..HIGH (uniform in diameter unless --law volume)")
    w.add_argument("--law", default="diameter", help="of --range: diameter (default) or volume")
    w.add_argument("--sizes", help="D1:W1,D2:W2,... diameters with weights by number")
    w.add_argument("--seed", type=int, default=1)
    w.add_argument("--substrate", type=float, default=0.0,
                   help="depth of the substrate block below the powder (m; default 0: none)")
    w.add_argument("--density", type=float, default=8020.0, help="kg/m^3 (default 8020)")
    w.add_argument("--edge", default="periodic", help="periodic (default) or drop")
    w.add_argument("--headroom", type=float, default=0.0,
                   help="empty space above the layer in the box (m)")
    w.add_argument("--floor", help="pour onto existing material: a dump or data file of its "
                   "particles (frozen DEM spheres of diameter dx); --layer is then the "
                   "blade's height z in that frame, --substrate 0")
    w.add_argument("--type", type=int, help="with --floor: the new particles' atom type "
                   "(default 2)")
    w.add_argument("--data", default="powder.data", help="data file (default powder.data)")
    w.add_argument("--json", help="JSON report")
    w.set_defaults(func=cmd_powder)

    sp = sub.add_parser("scanpath", help="write a hatch pattern as a scan path for fix "
                        "slm/laser, or summarise a path file",
                        description="'hatch' lays the scan vectors of one layer over a "
                        "rectangle and writes them as a scan path file for fix slm/laser "
                        "(keyword path); 'info FILE' summarises an existing file "
                        "(doc/scanpath.md). Lengths in m, speeds in m/s, power in W, "
                        "times in s.")
    sp._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
    sp.add_argument("action", choices=("hatch", "info"))
    sp.add_argument("file", nargs="?", help="of info: the path file")
    sp.add_argument("--region", nargs=4, type=float, metavar=("X0", "X1", "Y0", "Y1"),
                    help="the rectangle to hatch")
    sp.add_argument("--spacing", type=float, help="hatch distance between vectors (m)")
    sp.add_argument("--speed", type=float, help="scan speed (m/s)")
    sp.add_argument("--power", type=float, help="laser power (W)")
    sp.add_argument("--angle", type=float, default=0.0,
                    help="direction of the vectors from the x axis (degrees, default 0)")
    sp.add_argument("--pattern", default="serpentine",
                    help="serpentine (default: every second vector reversed) or raster")
    sp.add_argument("--inset", type=float, default=0.0,
                    help="the vectors end this far inside the region (m, default 0)")
    sp.add_argument("--contour", type=float, default=None,
                    help="first scan the region's outline shrunk by this distance (m)")
    sp.add_argument("--jump-speed", type=float, default=None,
                    help="laser-off moves between vectors at this speed (default: "
                    "instantaneous jumps)")
    sp.add_argument("--delay", type=float, default=0.0,
                    help="laser-off dwell at the end of each vector (s, default 0)")
    sp.add_argument("--min-length", type=float, default=0.0,
                    help="leave out vectors not longer than this (m, default 0: keep all)")
    sp.add_argument("--out", default="scan.path", help="path file (default scan.path)")
    sp.add_argument("--json", help="JSON summary")
    sp.add_argument("--plot", help="PNG of the path")
    sp.set_defaults(func=cmd_scanpath)

    pp = sub.add_parser("plugin-path", help="print the path of slmplugin.so")
    pp.set_defaults(func=cmd_plugin_path)

    a = p.parse_args(argv)
    return a.func(a)


if __name__ == "__main__":
    sys.exit(main())
