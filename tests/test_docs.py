"""Every ```lammps block in doc/*.md runs, and every style has its doc page.

Each block is a complete deck (the plugin is loaded by lammps_slm.lammps(), so the
decks have no 'plugin load'). It runs in a fresh in-process instance, command by
command, in a temporary folder (decks may write restart or dump files).
"""

import re
import time
from pathlib import Path

import pytest

import lammps_slm
from conftest import deck_commands

DOC = Path(__file__).resolve().parents[1] / "doc"
FENCE = re.compile(r"^```lammps[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
# a doc deck must stay a quick example (they are meant to take well under 2 s;
# the bound is loose so that a busy machine does not fail the test)
MAX_SECONDS = 20.0


def doc_blocks():
    blocks = []
    for page in sorted(DOC.glob("*.md")):
        for k, m in enumerate(FENCE.finditer(page.read_text()), start=1):
            blocks.append(pytest.param(m.group(1), id=f"{page.stem}:{k}"))
    return blocks


BLOCKS = doc_blocks()


def test_docs_have_decks():
    assert len(BLOCKS) > 0, f"no ```lammps blocks found in {DOC}"


@pytest.mark.parametrize("block", BLOCKS)
def test_doc_deck_runs(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert "plugin load" not in block, "doc decks rely on the plugin being loaded"
    lmp = lammps_slm.lammps()
    try:
        t0 = time.time()
        for cmd in deck_commands(block):
            try:
                lmp.command(cmd)
            except Exception as err:
                raise AssertionError(f"command failed: {cmd}\n{err}") from None
        wall = time.time() - t0
        assert lmp.extract_global("ntimestep") > 0, "the deck should run some steps"
        assert wall < MAX_SECONDS, f"doc deck took {wall:.1f} s"
    finally:
        lmp.close()


def page_name(category, style):
    return f"{category}_{style.replace('/', '_')}.md"


@pytest.mark.parametrize("category,style", [(c, s) for c, names in lammps_slm.STYLES.items()
                                            for s in names])
def test_every_style_has_a_page(category, style):
    page = DOC / page_name(category, style)
    assert page.is_file(), f"{category} style {style} has no page {page}"
    text = page.read_text()
    for section in ("## Syntax", "## Examples", "## Description", "## Restrictions",
                    "## Related commands", "## Default"):
        assert section in text, f"{page.name} lacks section '{section}'"
    examples = text.split("## Examples", 1)[1].split("\n## ", 1)[0]
    assert FENCE.search(examples), f"{page.name}: Examples has no complete ```lammps deck"


def test_index_lists_every_page():
    index = (DOC / "README.md").read_text()
    for page in sorted(DOC.glob("*.md")):
        if page.name != "README.md":
            assert f"({page.name})" in index, f"doc/README.md does not link {page.name}"
