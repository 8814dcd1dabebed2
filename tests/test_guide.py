"""doc/guide.md: its deck melts a track with the whole model and closes the energy
balance; its Python example drives the same deck."""

import re

import pytest

import lammps_slm
from conftest import REPO, deck_commands

GUIDE = (REPO / "doc" / "guide.md").read_text()
DECK = re.search(r"^```lammps\n(.*?)^```", GUIDE, re.S | re.M).group(1)
PY = re.search(r"^```python\n(.*?)^```", GUIDE, re.S | re.M).group(1)


@pytest.mark.parametrize("cap", ["max 1e-6", "heating 50"])
def test_guide_deck_melts_a_track(tmp_path, monkeypatch, cap):
    """The printed pool is connected liquid at least dx deep under the moving beam;
    the laser deposited (1 - K) P t (the beam 3 r_L inside the plate) and the energy
    residual is below 1e-6 of it; no particle lost. With the deck's cap of the step
    and with the heating limit the guide offers instead."""
    monkeypatch.chdir(tmp_path)
    deck = DECK.replace("slm/dt 1 max 1e-6", f"slm/dt 1 {cap}")
    assert "slm/dt 1 max 1e-6" in DECK and (cap in deck)
    lmp = lammps_slm.lammps()
    try:
        cmds = deck_commands(deck)
        irun = [k for k, c in enumerate(cmds) if c.split()[0] == "run"]
        assert len(irun) == 1
        for cmd in cmds[:irun[0]]:
            lmp.command(cmd)
        # the heating limit sets the first step (only the thermal limit would apply)
        lmp.command("run 0")
        assert int(lmp.extract_fix("dt", 0, 1, 1)) == (7 if cap.startswith("heating") else 4)
        for cmd in cmds[irun[0]:]:
            lmp.command(cmd)
        pool = [lmp.extract_compute("pool", 0, 1)[k] for k in range(16)]
        energy = [lmp.extract_compute("energy", 0, 1)[k] for k in range(7)]
        liquid_mass = lmp.extract_fix("hub", 0, 1, 1)
        natoms = lmp.get_natoms()
        t = lmp.get_thermo("time")
    finally:
        lmp.close()
    dx, K, P = 20e-6, 0.6, 100.0
    assert natoms == 24 * 12 * 8
    assert liquid_mass > 0 and pool[9] > 0
    assert pool[6] >= dx and pool[4] >= dx
    # each step applies the power of the previous step's forces (the setup's in the
    # first), so the total is P times the sum of the steps
    assert energy[1] == pytest.approx((1 - K) * P * t, rel=1e-6)
    assert abs(energy[5]) < 1e-6 * energy[1]


def test_guide_python_example(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.track").write_text(DECK)
    exec(compile(PY, "doc/guide.md", "exec"), {})
    out = capsys.readouterr().out
    m = re.search(r"(\d+) liquid particles, T_max (\d+) K, pool depth (\d+) um", out)
    assert m and int(m.group(1)) > 0 and int(m.group(2)) > 1727 and int(m.group(3)) >= 20
