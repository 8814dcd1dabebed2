"""The plugin builds, loads from Python and from the lmp wrapper, and registers its styles."""

import os
import subprocess
from pathlib import Path

import lammps
import pytest

import lammps_slm
from lammps_slm.run import is_wrapper, lmp_command

EXPECTED = [f"{cat} style plugin {name}" for styles in (lammps_slm.STYLES, lammps_slm.INTERNAL)
            for cat, names in styles.items() for name in names]


def test_plugin_file_and_styles(lmp):
    assert lammps_slm.plugin_path().name == "slmplugin.so"
    for cat, names in lammps_slm.STYLES.items():
        for name in names:
            assert lmp.has_style(cat, name), f"{cat} {name} not registered"


def _listed(out):
    return [line.split(":", 1)[1].strip() for line in out.splitlines()
            if line.strip()[:1].isdigit() and "style plugin" in line]


def _real_lmp():
    """The LAMMPS binary itself: the wheel's binary behind the venv's lmp wrapper, else the
    lmp of lmp_command (SLM_LMP, e.g. a LAMMPS built from source)."""
    cmd = lmp_command(1)
    if is_wrapper(cmd):
        return str(Path(lammps.__file__).parent / "lmp")
    return cmd[-1]


@pytest.mark.skipif(not is_wrapper(lmp_command(1)),
                    reason="the 'lammps.plugins' entry point is a feature of the lammps wheel's "
                           "lmp wrapper; this lmp (SLM_LMP) is a plain binary")
def test_lmp_wrapper_autoloads_through_entry_point(tmp_path):
    """The venv's lmp adds the folders of the 'lammps.plugins' entry point to
    LAMMPS_PLUGIN_PATH, so a deck needs no 'plugin load'. The registered version
    string is the host's, so the loader prints no version warning."""
    deck = tmp_path / "in.t"
    deck.write_text("plugin list\n")
    env = {k: v for k, v in os.environ.items() if k != "LAMMPS_PLUGIN_PATH"}
    out = subprocess.run(lmp_command(1) + ["-in", str(deck), "-log", "none"], env=env,
                         capture_output=True, text=True, cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr


def test_lmp_autoloads_from_plugin_path(tmp_path):
    """The real binary loads the plugin from the folder in LAMMPS_PLUGIN_PATH (set by
    lammps_slm.lmp_env, as run_deck does), without a version warning."""
    deck = tmp_path / "in.t"
    deck.write_text("plugin list\n")
    out = subprocess.run([_real_lmp(), "-in", str(deck), "-log", "none"],
                         env=lammps_slm.lmp_env(), capture_output=True, text=True,
                         cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr


def test_plugin_load_explicit(tmp_path):
    """A user's deck can load the plugin by path with 'plugin load' in the real binary."""
    deck = tmp_path / "in.t"
    deck.write_text(f"plugin load {lammps_slm.plugin_path()}\nplugin list\n")
    env = {k: v for k, v in lammps_slm.lmp_env().items() if k != "LAMMPS_PLUGIN_PATH"}
    out = subprocess.run([_real_lmp(), "-in", str(deck), "-log", "none"], env=env,
                         capture_output=True, text=True, cwd=tmp_path, check=True)
    assert sorted(_listed(out.stdout)) == sorted(EXPECTED)
    assert "WARNING" not in out.stdout + out.stderr
