"""Shared helpers for the USER-SLM tests.

Decks run either in-process through the lammps Python module (lammps_slm.lammps,
which loads and checks the plugin) or as 'mpirun -np N lmp' subprocesses
(never pytest under mpirun; never two MPI jobs at once: MPICH busy-waits).
"""

import re
import shlex
import subprocess
from pathlib import Path

import numpy as np
import pytest

import lammps_slm
from lammps_slm.run import read_dump, run_deck

REPO = Path(__file__).resolve().parents[1]


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long verification runs (not in the fast tier)")
    config.addinivalue_line("markers", "mpi: starts mpirun subprocesses")
    config.addinivalue_line("markers", "verification: a long verification case of the fast "
                            "tier, run in the wheel lane only (.ci/openmpi-lane.sh)")


@pytest.fixture
def lmp():
    """A fresh in-process LAMMPS with the plugin loaded; closed afterwards."""
    inst = lammps_slm.lammps()
    yield inst
    inst.close()


# a small periodic steel block with the hub and conduction (SPEC 3.3 steel)
STEEL = ("material 1 density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 "
         "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1")


def block(n=6, dx=1e-4, boundary="p p p", dim=3, rho=7200):
    zhi = n if dim == 3 else 0.5
    cmds = [
        "units si",
        f"dimension {dim}",
        "atom_style sph",
        f"boundary {boundary}",
        "atom_modify map array",
        f"lattice {'sc' if dim == 3 else 'sq'} {dx}",
        f"region box block 0 {n} 0 {n} {-0.5 if dim == 2 else 0} {zhi}",
        "create_box 2 box",
        "create_atoms 1 box",
        f"mass * {rho * dx ** dim}",
        f"neighbor {0.1 * dx} bin",
    ]
    return cmds


def deck_commands(block, strip_comments=False):
    """LAMMPS input lines of a deck text: a line ending in '&' continues on the next
    one. strip_comments: drop '#' comments first (for decks whose comments follow a
    continuation; not for decks with '#' inside quotes)."""
    out, cur = [], ""
    for line in block.splitlines():
        s = line.rstrip()
        if strip_comments:
            s = line.split("#", 1)[0].rstrip() if not line.lstrip().startswith("#") else ""
        if s.endswith("&"):
            cur += s[:-1] + " "
            continue
        cur += s
        if cur.strip():
            out.append(cur)
        cur = ""
    assert not cur.strip(), "deck ends with a continuation line"
    return out


# a number as a LAMMPS input word
NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def doc_slm_commands():
    """Each USER-SLM command of the ```lammps blocks of doc/*.md: (block id, the
    block's commands, the command's index, its words, the index of the style's first
    argument). A command counts when one of its first four words starts with slm."""
    from test_docs import BLOCKS
    for param in BLOCKS:
        cmds = deck_commands(param.values[0])
        for ci, cmd in enumerate(cmds):
            words = cmd.split()
            if words[0] in ("fix", "compute") and len(words) > 3 and words[3].startswith("slm"):
                start = 4
            elif any(w.startswith("slm") for w in words[:4]):
                start = 1
            else:
                continue
            yield param.id, cmds, ci, words, start


def run_lines(lmp, lines):
    for line in lines:
        lmp.command(line)


def write_deck(path, lines):
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def dump_by_id(path, column):
    """Last frame of a dump: {id: value of column}."""
    step, fr = read_dump(path)[-1]
    return dict(zip(fr["id"].astype(int), fr[column]))


def doc_command_blocks(page, command, deck_tag):
    """The examples of a doc page for a `slm COMMAND` tool (doc/powder.md, doc/scanpath.md):
    the ```sh command's argv, the ```lammps DECK_TAG deck, the ```python block, and the
    bad-input example's argv and the message it prints."""
    text = (REPO / "doc" / page).read_text()
    sh = re.search(rf"^```sh\n(slm {command} .*?)^```", text, re.S | re.M).group(1)
    deck = re.search(rf"^```lammps {deck_tag}\n(.*?)^```", text, re.S | re.M).group(1)
    py = re.search(r"^```python\n(.*?)^```", text, re.S | re.M).group(1)
    bad = re.search(rf"^```text\n\$ (slm {command} .*?)\n(.*?)^```", text, re.S | re.M)
    return (shlex.split(sh.replace("\\\n", " "))[1:], deck, py,
            shlex.split(bad.group(1))[1:], bad.group(2))
