"""Running LAMMPS decks with the USER-SLM plugin, in a subprocess (with MPI)."""

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from . import lmp_env

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _bin(name, env_var):
    """An executable: $env_var, else next to this Python (the venv), else on PATH."""
    if os.environ.get(env_var):
        return os.environ[env_var]
    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if not found:
        raise FileNotFoundError(f"{name} not found; set {env_var}")
    return found


def lmp_command(np=1):
    """Command prefix that runs lmp on np ranks (SLM_LMP / SLM_MPIRUN override)."""
    lmp = _bin("lmp", "SLM_LMP")
    if np <= 1:
        return [lmp]
    mpirun = _bin("mpirun", "SLM_MPIRUN")
    extra = os.environ.get("SLM_MPIRUN_ARGS", "").split()
    return [mpirun, "-np", str(np)] + extra + [lmp]


# MPICH's progress throttle: a usleep(1) after this many polls without progress
THROTTLE = {"MPIR_CVAR_CH4_PROGRESS_THROTTLE": "1",
            "MPIR_CVAR_CH4_PROGRESS_THROTTLE_NO_PROGRESS_COUNT": "100"}


def oversubscribed_env(env, np):
    """env for np ranks: with more ranks than this process may use cores, MPICH's ranks
    (which busy-poll) spend each exchange waiting out the time slices of ranks that
    have work, so the throttle is switched on unless env sets it (4 ranks on 2 cores,
    the 2 x 2 deck of tests/test_many_ranks.py: 17.6 s -> 4.6 s). It changes no
    arithmetic. Open MPI yields by itself when oversubscribed and ignores these."""
    if np > len(os.sched_getaffinity(0)):
        env = dict(env)
        for k, v in THROTTLE.items():
            env.setdefault(k, v)
    return env


def is_wrapper(cmd):
    """True if the lmp of cmd is the lammps wheel's Python launcher script."""
    lmp = next((c for c in cmd if os.path.basename(c).startswith("lmp")), None)
    try:
        with open(lmp, "rb") as f:
            return f.read(2) == b"#!"
    except (OSError, TypeError):
        return False


class LammpsError(RuntimeError):
    pass


def run_deck(deck, variables=None, np=1, cwd=None, log="log.lammps", progress=None,
             timeout=None):
    """Run a deck; returns (wall seconds, log path). Raises LammpsError with the log tail.

    progress: callable(line) fed with every output line (for a progress display).
    """
    cwd = Path(cwd or ".")
    cwd.mkdir(parents=True, exist_ok=True)
    # LAMMPS reads its input as it goes (again at every jump SELF), so a deck edited or
    # updated (git pull) during a run of hours breaks it at its next command: run a
    # copy in the run's folder
    deck = Path(deck)
    copy = cwd / deck.name
    if copy.resolve() != deck.resolve():
        shutil.copyfile(deck, copy)
        deck = copy.resolve()
    cmd = lmp_command(np) + ["-in", str(deck), "-log", str(log), "-echo", "none"]
    for k, v in (variables or {}).items():
        cmd += ["-var", str(k), str(v)]
    t0 = time.time()
    env = oversubscribed_env(lmp_env(wrapper=is_wrapper(cmd)), np)
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, stdin=subprocess.DEVNULL)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if len(lines) > 400:
            del lines[:200]
        if progress:
            progress(line)
    rc = proc.wait(timeout=timeout)
    wall = time.time() - t0
    text = "".join(lines)
    if rc != 0 or "ERROR" in text:
        hint = ""
        if "Unrecognized" in text and "slm" in text:
            hint = "(the USER-SLM plugin did not load: is slmplugin.so built?)\n"
        raise LammpsError(f"LAMMPS failed (exit {rc}): {' '.join(cmd)}\n{hint}"
                          + "".join(lines[-40:]))
    return wall, cwd / log


def read_dump(path):
    """Frames of a 'dump custom' text file: list of (timestep, {column: numpy array}).

    With 'dump_modify time yes' the frame's time is in the column dict as "time"."""
    import numpy as np
    frames = []
    with open(path) as f:
        time = None
        while True:
            line = f.readline()
            if not line:
                break
            if line.startswith("ITEM: TIME") and not line.startswith("ITEM: TIMESTEP"):
                time = float(f.readline())
                continue
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(4):
                f.readline()
            cols = f.readline().split()[2:]
            # (a dump_modify thresh frame may hold no atoms)
            data = (np.loadtxt([f.readline() for _ in range(n)], ndmin=2) if n
                    else np.zeros((0, len(cols))))
            frame = {c: data[:, k] for k, c in enumerate(cols)}
            if time is not None:
                frame["time"] = time
                time = None
            frames.append((step, frame))
    return frames


def continuation(outdir, out, log, deck_vars):
    """deck_vars for the next piece of a run in outdir. Given a restart, the earlier
    pieces' log LOG is kept as LOG.1, LOG.2, ... (the first free); restart=latest
    becomes the newest of the deck's restart files OUT.restart.a/.b (every N steps) and
    .c (where the deck's walltime stopped a piece) that LAMMPS reads: a run killed while
    writing one leaves that file, the newest, half written, so each is tried with
    read_restart first (1-2 s for the paper's 570 000 particles)."""
    outdir = Path(outdir)
    if "restart" not in deck_vars:
        return deck_vars
    if (outdir / log).is_file():
        k = 1
        while (outdir / f"{log}.{k}").exists():
            k += 1
        (outdir / log).rename(outdir / f"{log}.{k}")
    if deck_vars["restart"] != "latest":
        return deck_vars
    files = [outdir / f"{out}.restart.{k}" for k in "abc"]
    files = [p for p in files if p.is_file()]
    if not files:
        raise FileNotFoundError(f"restart=latest: no {out}.restart.a, .b or .c in {outdir}")
    errors = []
    for f in sorted(files, key=lambda p: p.stat().st_mtime, reverse=True):
        why = restart_error(f)
        if why is None:
            if errors:
                print(f"restart=latest: {errors[0]}; continuing from {f.name}", file=sys.stderr)
            return dict(deck_vars, restart=f.name)
        errors.append(f"{f.name} does not read ({why})")
    raise LammpsError("restart=latest: " + "; ".join(errors))


def restart_error(path):
    """None if LAMMPS reads the restart file at path, else its error message."""
    cmd = lmp_command(1) + ["-log", "none", "-echo", "none", "-nocite"]
    proc = subprocess.run(cmd, input=f"read_restart {Path(path).resolve()}\n",
                          env=lmp_env(wrapper=is_wrapper(cmd)), capture_output=True, text=True)
    text = proc.stdout + proc.stderr
    if proc.returncode == 0 and "ERROR" not in text:
        return None
    err = [ln.strip() for ln in text.splitlines() if "ERROR" in ln]
    return err[0] if err else f"exit {proc.returncode}"


def log_runs(text):
    """The runs of a LAMMPS log's text, in order: dicts with the thermo `header` (None
    for a run without thermo output yet), its numeric `rows`, and `loop_time` and
    `loop_steps` from the "Loop time of T ... for N steps" line (None for a run still
    going or killed). The one parser behind read_thermo, last_step and the wall-time
    sums of runs in pieces."""
    import re
    runs, cur = [], None
    for line in text.splitlines():
        s = line.split()
        if s[:1] == ["Step"]:
            cur = {"header": s, "rows": [], "loop_time": None, "loop_steps": None}
            runs.append(cur)
        elif s[:2] == ["Loop", "time"] and cur is not None:
            cur["loop_time"] = float(s[3])
            m = re.search(r"for (\d+) steps", line)
            cur["loop_steps"] = int(m.group(1)) if m else None
            cur = None
        elif cur is not None and len(s) == len(cur["header"]):
            try:
                cur["rows"].append([float(v) for v in s])
            except ValueError:
                pass
    return runs


def last_step(log, thermo):
    """The last time step of a run: a run stopped by fix halt or by the timer's timeout
    ends between two thermo lines. Fix halt names the step ("... met on step N"); a
    finished run's "Loop time ... for N steps" gives it from the run's first step."""
    import re
    text = Path(log).read_text()
    steps = [int(thermo["Step"][-1])] + [int(n) for n in re.findall(r"met on step (\d+)", text)]
    for r in log_runs(text):
        if r["loop_steps"] is not None and r["rows"] and "Step" in r["header"]:
            steps.append(int(r["rows"][0][r["header"].index("Step")]) + r["loop_steps"])
    return max(steps)


def read_history(path):
    """Rows of a deck's history file (fix print, time in the first column). A run
    continued from a restart file appends to it; rows that a killed run wrote after
    that restart's time are superseded by the continuation's: each row is kept only if
    every later row is later in time."""
    import numpy as np
    h = np.atleast_2d(np.loadtxt(path))
    # the earliest time of the rows after each row (inf after the last)
    later = np.append(np.minimum.accumulate(h[::-1, 0])[::-1][1:], np.inf)
    return h[h[:, 0] < later]


def read_thermo(log):
    """Thermo rows of the last run in a log file: {column: numpy array}; a run still
    going (or killed) gives its rows so far."""
    import numpy as np
    runs = [r for r in log_runs(Path(log).read_text(errors="replace")) if r["rows"]]
    if not runs:
        raise LammpsError(f"no thermo output in {log}")
    header, data = runs[-1]["header"], np.array(runs[-1]["rows"])
    return {c: data[:, k] for k, c in enumerate(header)}


def read_timing(log):
    """The MPI task timing breakdown of the last run: {section: avg seconds}, plus 'loop'."""
    out = {}
    with open(log) as f:
        lines = f.readlines()
    for line in lines:
        if line.startswith("Loop time of"):
            out = {"loop": float(line.split()[3])}
        s = [p.strip() for p in line.split("|")]
        if len(s) >= 3 and s[0] in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other"):
            try:
                out[s[0].lower()] = float(s[2])
            except ValueError:
                pass
    return out
