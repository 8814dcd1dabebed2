"""Verification cases: each module has NAME, DESCRIPTION and run(resolution, np, outdir)."""

from . import stefan

CASES = {m.NAME: m for m in (stefan,)}
