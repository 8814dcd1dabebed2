"""USER-SLM: SPH model of selective laser melting as a LAMMPS plugin.

Finds the compiled plugin ``slmplugin.so``, makes the pip wheel's LAMMPS
loadable from Python (its liblammps needs the mpich wheel's libmpi, which is
not on the loader path), and creates LAMMPS instances with the plugin loaded
and checked.
"""

import ctypes
import os
import sys
from pathlib import Path

__version__ = "0.1.0"

REPO = Path(__file__).resolve().parents[2]
STYLES = {"fix": ["slm", "slm/temperature", "slm/dt", "slm/laser", "slm/loss", "slm/shift"],
          "pair": ["slm/conduction", "slm/flow", "slm/surface"],
          "compute": ["slm/energy", "slm/meltpool"]}
# registered too, but internal (created by other styles, no doc page)
INTERNAL = {"fix": ["SLM/MELTPOOL/PEAKS"]}


def plugin_path():
    """Path of slmplugin.so: $SLM_PLUGIN, else the package folder, else build/ of the checkout."""
    env = os.environ.get("SLM_PLUGIN")
    candidates = [Path(env)] if env else []
    candidates += [Path(__file__).with_name("slmplugin.so"), REPO / "build" / "slmplugin.so"]
    for c in candidates:
        if c.is_file():
            return c
    raise FileNotFoundError(
        "slmplugin.so not found (looked in: %s); build it with 'make plugin' or set SLM_PLUGIN"
        % ", ".join(str(c) for c in candidates))


def plugin_dir():
    """Entry point 'lammps.plugins': the wheel's lmp adds this folder to LAMMPS_PLUGIN_PATH."""
    try:
        return str(plugin_path().parent)
    except FileNotFoundError:
        return ""


def mpi_libdir():
    """Folder of the mpich wheel's libmpi.so.12, or None when mpich is not a wheel here."""
    try:
        from importlib import metadata
        for f in metadata.files("mpich") or []:
            if f.name == "libmpi.so.12":
                return Path(f.locate()).parent
    except Exception:
        pass
    return None


_MPI_LOADED = False


def preload_mpi():
    """Load libmpi with RTLD_GLOBAL so that liblammps.so (and the plugin) resolve it."""
    global _MPI_LOADED
    if _MPI_LOADED:
        return
    d = mpi_libdir()
    if d is not None:
        ctypes.CDLL(str(d / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)
    _MPI_LOADED = True


def lmp_env(env=None, wrapper=False):
    """Environment for running lmp with the plugin auto-loaded.

    wrapper: the venv's lmp script, which adds the entry-point folder itself
    (adding it here too would load the plugin twice).
    """
    env = dict(os.environ if env is None else env)
    if not wrapper:
        env["LAMMPS_PLUGIN_PATH"] = _plugin_search_path(env.get("LAMMPS_PLUGIN_PATH", ""))
    d = mpi_libdir()
    if d is not None:
        env["LD_LIBRARY_PATH"] = os.pathsep.join(
            p for p in [str(d), env.get("LD_LIBRARY_PATH", "")] if p)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _plugin_search_path(current):
    """LAMMPS_PLUGIN_PATH with the plugin's folder first, each folder once."""
    folders = [str(plugin_path().parent)] + [p for p in current.split(os.pathsep) if p]
    return os.pathsep.join(dict.fromkeys(folders))


def _lammps_class():
    """lammps.lammps, or for LAMMPS Python modules before 22 Jul 2025 (which read only
    the first 99 characters of an error message) a subclass that reads the whole message."""
    import lammps
    from lammps import core
    if hasattr(core, "LMP_BUFSIZE"):
        return lammps.lammps

    class _lammps(lammps.lammps):
        @property
        def _lammps_exception(self):
            buf = ctypes.create_string_buffer(4096)
            kind = self.lib.lammps_get_last_error_message(self.lmp, buf, 4096)
            msg = buf.value.decode().strip()
            return core.MPIAbortException(msg) if kind == 2 else Exception(msg)
    return _lammps


def check_plugin(lmp):
    """Raise if any USER-SLM style is missing (a failed 'plugin load' is only logged)."""
    missing = [f"{cat} {name}" for cat, names in STYLES.items() for name in names
               if not lmp.has_style(cat, name)]
    if missing:
        raise RuntimeError("USER-SLM plugin not loaded, missing styles: " + ", ".join(missing))


def lammps(cmdargs=None, **kwargs):
    """A lammps.lammps instance with the USER-SLM plugin loaded and verified.

    The plugin's folder is put on this process's LAMMPS_PLUGIN_PATH, so LAMMPS loads it
    when the instance is created and again after 'clear' (LAMMPS before 22 Jul 2025
    unloads every plugin on 'clear' and reloads only those on LAMMPS_PLUGIN_PATH).
    """
    preload_mpi()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ["LAMMPS_PLUGIN_PATH"] = _plugin_search_path(os.environ.get("LAMMPS_PLUGIN_PATH", ""))
    args = ["-log", "none", "-screen", "none"] if cmdargs is None else list(cmdargs)
    lmp = _lammps_class()(cmdargs=args, **kwargs)
    if not all(lmp.has_style(c, n) for c, ns in STYLES.items() for n in ns):
        lmp.command(f"plugin load {plugin_path()}")
    check_plugin(lmp)
    return lmp


def state(lmp, fix_id="hub"):
    """Per-atom state of the hub fix as numpy arrays (local atoms, sorted by id).

    Thermal state H, T, fl, phase; and what pair slm/surface writes at every force
    evaluation (zeros without it): colour C, normal n (N x 3), curvature kappa,
    surface flag surf, surface delta."""
    import numpy as np
    from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY
    n = lmp.extract_global("nlocal")
    arr = np.array(lmp.numpy.extract_fix(fix_id, LMP_STYLE_ATOM, LMP_TYPE_ARRAY)[:n], copy=True)
    ids = np.array(lmp.numpy.extract_atom("id")[:n], copy=True)
    x = np.array(lmp.numpy.extract_atom("x")[:n], copy=True)
    order = np.argsort(ids)
    a = arr[order]
    return {"id": ids[order], "x": x[order], "H": a[:, 0], "T": a[:, 1], "fl": a[:, 2],
            "phase": a[:, 3], "C": a[:, 5], "n": a[:, 6:9], "kappa": a[:, 9],
            "surf": a[:, 10], "delta": a[:, 11]}
