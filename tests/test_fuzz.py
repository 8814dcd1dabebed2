"""Mutation of the doc decks (slow tier): every value of every USER-SLM command in the
```lammps blocks of doc/*.md is replaced, one at a time, by a word, a negative number,
zero, nan, inf or 1e999, or deleted, or the command is cut there. Each variant runs in
its own process (a crash must not take the test with it), and must either run to its
end with finite thermo output or stop with a LAMMPS error that names the style. A
crash, a hang or a NaN run fails the test.

The one kind of error that need not name the style is LAMMPS's "Lost atoms": a valid
but violent value (a beam on the box's edge, d sigma/dT = -1 N/(m K)) that throws
particles out of a fixed face, which LAMMPS reports itself.

About 3800 variants, 12 minutes on 2 cores (`pytest -m slow tests/test_fuzz.py`).
"""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from conftest import NUMBER, doc_slm_commands

# run one deck in a fresh process: the last line says how it ended
RUNNER = r"""
import json, math, sys
import lammps_slm
lmp = lammps_slm.lammps()
for c in json.load(open(sys.argv[1])):
    try:
        lmp.command(c)
    except Exception as e:
        print("ERROR::" + str(e).replace("\n", " "))
        sys.exit(0)
bad = [k for k, v in lmp.last_thermo().items() if isinstance(v, float) and not math.isfinite(v)]
print("OK::" + ",".join(bad))
"""
MUTATIONS = ["abc", "-1", "0", "nan", "inf", "1e999", "DEL", "CUT"]


def variants():
    out = []
    for block, cmds, ci, words, start in doc_slm_commands():
        # the styles' own commands; pair_coeff and the like are LAMMPS's
        if start == 1 and words[0] != "pair_style":
            continue
        style = words[3] if start == 4 else "pair_style"
        for wi in range(start, len(words)):
            for mut in MUTATIONS:
                if mut == "CUT":
                    new = words[:wi]
                elif mut == "DEL":
                    new = words[:wi] + words[wi + 1:]
                elif mut == "abc" or NUMBER.fullmatch(words[wi]):
                    new = words[:wi] + [mut] + words[wi + 1:]
                else:
                    continue
                out.append((block, style, " ".join(new), cmds[:ci] + [" ".join(new)] + cmds[ci + 1:]))
    return out


def run_variant(args, tmp_path):
    k, (block, style, mutated, cmds) = args
    d = tmp_path / f"v{k}"
    d.mkdir()
    (d / "deck.json").write_text(json.dumps(cmds))
    try:
        p = subprocess.run([sys.executable, str(tmp_path / "runner.py"), "deck.json"], cwd=d,
                           capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return block, mutated, "hang", ""
    last = [ln for ln in p.stdout.splitlines() if ln.startswith(("ERROR::", "OK::"))]
    if p.returncode != 0 or not last:
        return block, mutated, f"crash (exit {p.returncode})", (p.stdout + p.stderr)[-400:]
    kind, msg = last[-1].split("::", 1)
    if kind == "OK":
        return block, mutated, "nan" if msg else "ok", msg
    if style.split("/")[0] in msg.lower() or "slm" in msg.lower() or "Lost atoms" in msg:
        return block, mutated, "error", msg
    return block, mutated, "unnamed error", msg


@pytest.mark.slow
def test_mutated_doc_decks_fail_cleanly(tmp_path):
    (tmp_path / "runner.py").write_text(RUNNER)
    todo = list(enumerate(variants()))
    assert len(todo) > 1000
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda a: run_variant(a, tmp_path), todo))
    bad = [r for r in results if r[2] not in ("ok", "error")]
    report = "\n".join(f"{b}: {s}: {c}\n    {m[:300]}" for b, c, s, m in bad[:20])
    assert not bad, f"{len(bad)} of {len(results)} variants fail badly:\n{report}"
