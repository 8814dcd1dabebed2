"""Atoms lost through a fixed box face (thermo_modify lost warn/ignore): fix slm books
the enthalpy, kinetic energy, mass and number they carry out, and compute slm/energy
keeps the lost enthalpy in its balance (doc/compute_slm_energy.md)."""

import json
import struct

import numpy as np
import pytest

import lammps_slm
from conftest import REPO, STEEL, run_lines, write_deck
from lammps_slm.run import run_deck

DX = 1e-4
V = 0.23     # m/s, the block's drift towards the fixed face at x = 8 dx: its lattice
             # planes (at 0.5 dx, 1.5 dx, ...) cross it at steps 21.7, 65.2, 108.7, 152.2
             # and 195.7 of 1e-5 s, none at a step where the list is rebuilt
MASS = 7200 * DX ** 3


def physics(temperature, laser=True):
    """The hub, conduction, the laser and the balance of the drifting block (also
    re-specified after read_restart)."""
    return [f"fix hub all slm h 1.5e-4 temperature {temperature} {STEEL}",
            "pair_style slm/conduction", "pair_coeff * *"] + ([
            "fix laser all slm/laser power 50 radius 2e-4 reflectance 0.7 absorption 1e5 "
            "position 4e-4 4e-4"] if laser else []) + ["compute energy all slm/energy"]


def continuation(path, steps):
    """The drifting block continued from a restart file (list every 5 steps)."""
    return ["units si", "atom_style sph", f"read_restart {path}",
            f"neighbor {1.2 * V * 5e-5} bin", "neigh_modify every 5 delay 0 check no"
            ] + physics(1800) + ["thermo_modify lost warn", "timestep 1e-5", f"run {steps}"]


def drifting_block(newton="on", prism=False, every=5):
    """A liquid steel block (all above the liquidus) that drifts as a whole through the
    fixed +x face of its box, with conduction and a laser: no flow forces, so every
    particle keeps v = (V, 0, 0) and the kinetic energy carried out is known exactly.
    The list is rebuilt (and the atoms outside dropped) every `every` steps, counted
    from a run's start: a run split at a multiple of it drops the same atoms at the
    same steps as the whole run."""
    region = ("region box prism 0 8 0 8 0 8 0 0 0" if prism else "region box block 0 8 0 8 0 8")
    return [
        f"newton {newton}", "units si", "atom_style sph", "boundary f p p",
        "atom_modify map array", f"lattice sc {DX} origin 0.5 0.5 0.5", region,
        "create_box 1 box", "create_atoms 1 box", f"mass 1 {MASS}",
        f"neighbor {1.2 * V * 1e-5 * every} bin", f"neigh_modify every {every} delay 0 check no",
        "variable T0 atom 1800+400*x/lx",
    ] + physics("v_T0", laser=not prism) + [    # (fix slm/laser takes orthogonal boxes)
        f"velocity all set {V} 0 0 units box",
        "thermo_style custom step atoms c_energy[1] c_energy[6] c_energy[8] c_energy[9] "
        "f_hub[5] f_hub[6] f_hub[7] f_hub[8]",
        "thermo_modify lost warn format float %.17g",
        "thermo 50", "timestep 1e-5",
    ]


def balance(lmp):
    e = lmp.numpy.extract_compute("energy", 0, 1).copy()
    hub = [lmp.extract_fix("hub", 0, 1, k) for k in range(8)]
    return e, hub


@pytest.mark.parametrize("prism", [False, True])
def test_lost_atoms_are_booked(lmp, prism):
    """200 steps: about half of the block leaves through the face. The number and mass
    booked are LAMMPS's own count of lost atoms times the particle mass, the kinetic
    energy is theirs (1/2 m V^2 each, to 1e-12), and with the lost enthalpy the balance
    closes to round-off (1e-12 of the enthalpy carried out), where without it the
    residual would be that enthalpy. The triclinic box (zero tilt) takes the lamda
    route of the test (without the laser, which takes orthogonal boxes only)."""
    run_lines(lmp, drifting_block(prism=prism) + ["run 200"])
    e, hub = balance(lmp)
    n = 512 - lmp.get_natoms()
    assert n == 5 * 64    # five lattice planes
    assert hub[7] == n
    assert hub[6] == pytest.approx(n * MASS, rel=1e-12)
    assert hub[5] == pytest.approx(n * 0.5 * MASS * V * V, rel=1e-12)
    lost_h = e[7]
    assert lost_h == hub[4]
    assert e[8] == hub[5]
    # the atoms carried out their enthalpy (liquid steel at about 1800-2200 K)
    assert lost_h > n * MASS * 1.2e6
    assert abs(e[5]) <= 1e-12 * lost_h
    assert prism or e[1] > 0    # the laser deposited energy meanwhile
    assert abs(e[0] + lost_h - e[1]) <= 1e-12 * lost_h


def test_atoms_lost_at_the_next_setup_are_booked_once(lmp):
    """With the list rebuilt every 50 steps, atoms that crossed the face after step 100
    are still in the box's sums at the end of run 120; the next run's setup drops them.
    They are booked as lost (not as a change of the enthalpy between the runs, which
    would move the reference): the residual stays at round-off across the runs."""
    run_lines(lmp, drifting_block(every=50) + ["run 120"])
    e1, hub1 = balance(lmp)
    x = lmp.numpy.extract_atom("x")
    outside = int(np.sum(x[:lmp.extract_global("nlocal"), 0] >= 8 * DX))
    assert outside > 0
    lmp.command("run 0")
    e2, hub2 = balance(lmp)
    assert hub2[7] - hub1[7] == outside
    assert e2[7] > e1[7]
    assert abs(e1[5]) <= 1e-12 * e1[7] and abs(e2[5]) <= 1e-12 * e2[7]
    assert e2[0] == pytest.approx(e1[0] - (e2[7] - e1[7]), rel=1e-12, abs=1e-15)


def _totals(d, lines, np_):
    d.mkdir()
    write_deck(d / "in.t", lines + [
        'print "TOTALS $(c_energy[6]:%.17g) $(c_energy[8]:%.17g) $(c_energy[9]:%.17g) '
        '$(f_hub[7]:%.17g) $(f_hub[8]:%.17g) $(c_energy[1]:%.17g)"'])
    run_deck(d / "in.t", np=np_, cwd=d)
    line = [s for s in (d / "log.lammps").read_text().splitlines() if s.startswith("TOTALS")]
    return np.array([float(v) for v in line[-1].split()[1:]])


@pytest.mark.mpi
def test_lost_totals_ranks_newton_and_restart(tmp_path):
    """The lost totals and the residual on 1 and 2 ranks (the face on rank 1's side),
    newton on and off, agree to 1e-12 after 200 steps; on 2 ranks run 200 = run 100 +
    write_restart/read_restart + run 100, the totals carried by the restart file."""
    ref = _totals(tmp_path / "np1_on", drifting_block("on") + ["run 200"], 1)
    assert ref[4] == 5 * 64
    for np_, newton in ((1, "off"), (2, "on"), (2, "off")):
        got = _totals(tmp_path / f"np{np_}_{newton}", drifting_block(newton) + ["run 200"], np_)
        assert got[4] == ref[4]
        np.testing.assert_allclose(got[1:], ref[1:], rtol=1e-12)
        assert abs(got[0]) <= 1e-12 * ref[1]
    d = tmp_path / "pieces"
    d.mkdir()
    write_deck(d / "in.a", drifting_block() + ["run 100", "write_restart state.rst"])
    run_deck(d / "in.a", np=2, cwd=d, log="log.a")
    got = _totals(tmp_path / "cont", continuation("../pieces/state.rst", 100), 2)
    straight = _totals(tmp_path / "np2_straight", drifting_block() + ["run 200"], 2)
    assert got[4] == straight[4]
    np.testing.assert_allclose(got[1:], straight[1:], rtol=1e-12)


def _old_record(path):
    """Rewrite fix slm's global record in a restart file to the three-value form of the
    builds before the lost totals (e_ref, time, step; as c4724ea wrote it). LAMMPS
    writes each fix's record after its ID and style, as (int bytes, data), and the file
    has no offsets, so the record can be replaced in place."""
    raw = path.read_bytes()
    key = struct.pack("i", 4) + b"hub\0" + struct.pack("i", 4) + b"slm\0"
    at = raw.index(key) + len(key)
    size, = struct.unpack_from("i", raw, at)
    assert size == 7 * 8
    rec = struct.unpack_from("7d", raw, at + 4)
    old = struct.pack("i", 24) + struct.pack("3d", rec[0], rec[1], -1.0 - rec[2])
    path.write_bytes(raw[:at] + old + raw[at + 4 + size:])
    return rec


def test_restart_record_without_lost_totals(tmp_path):
    """A restart file whose fix slm record has the three values of the builds before
    the lost totals continues: the energy reference and the time are the written ones,
    the lost totals start at 0, so the enthalpy that left before the file stays in the
    residual, as it did in those builds, and nothing more does (1e-12). The same file
    with the present record carries the totals and keeps the residual at round-off."""
    first = lammps_slm.lammps()
    run_lines(first, drifting_block() + ["run 100"])
    e_ref, hub_ref = balance(first)
    t_ref = first.get_thermo("time")
    first.command(f"write_restart {tmp_path / 'new.rst'}")
    first.close()
    assert hub_ref[7] == 128
    (tmp_path / "old.rst").write_bytes((tmp_path / "new.rst").read_bytes())
    rec = _old_record(tmp_path / "old.rst")
    assert rec[3:] == tuple(hub_ref[4:])
    for name, lost in (("new.rst", hub_ref[4:]), ("old.rst", [0.0] * 4)):
        lmp = lammps_slm.lammps()
        run_lines(lmp, continuation(tmp_path / name, 0))
        e, hub = balance(lmp)
        assert lmp.get_thermo("time") == pytest.approx(t_ref, rel=1e-15)
        assert e[0] == pytest.approx(e_ref[0], rel=1e-12)
        assert hub[4:] == lost
        lmp.command("run 100")
        e, hub = balance(lmp)
        assert hub[7] - lost[3] == 192    # three more planes
        assert abs(e[5] - (e_ref[5] if name == "new.rst" else e_ref[5] - e_ref[7])) \
            <= 1e-12 * hub[4]
        lmp.close()


def test_restart_file_without_lost_totals(lmp):
    """A restart file written before the lost totals existed (tests/data, fix slm's
    3-value record, written by c4724ea with the pinned wheel's LAMMPS) still continues:
    the enthalpy reference and the time are the written ones, the lost totals start at
    0. LAMMPS reads restart files of its own version only (LAMMPS 4 Feb 2025 of the
    Open MPI lane stops on this header: "Invalid flag in header section"), so there
    the test is skipped; the record itself is tested in both lanes above."""
    if lmp.version() != 20250722:
        pytest.skip(f"restart file of LAMMPS 20250722, this is {lmp.version()}")
    rec = json.loads((REPO / "tests/data/restart_fix_slm_v1.json").read_text())
    run_lines(lmp, [
        "units si", "atom_style sph",
        f"read_restart {REPO / 'tests/data/restart_fix_slm_v1.bin'}",
        f"neighbor {0.1 * DX} bin",
        f"fix hub all slm h 1.5e-4 temperature 1500 {STEEL}",
        "pair_style slm/conduction", "pair_coeff * *",
        "fix laser all slm/laser power 50 radius 2e-4 reflectance 0.7 absorption 1e5 "
        "position 3e-4 3e-4",
        "compute energy all slm/energy", "timestep 5e-5", "run 0"])
    e, hub = balance(lmp)
    assert lmp.get_thermo("time") == pytest.approx(rec["time"], rel=1e-15)
    assert hub[0] == pytest.approx(rec["enthalpy"], rel=1e-15)
    assert e[0] == pytest.approx(rec["dH"], rel=1e-12)
    assert hub[4:] == [0.0, 0.0, 0.0, 0.0]
    lmp.command("run 20")
    e, _ = balance(lmp)
    assert e[1] > rec["laser"]
    assert abs(e[5]) <= 1e-12 * e[1]
