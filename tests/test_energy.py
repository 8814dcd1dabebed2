"""Energy conservation of conduction with phase change, and the Dirichlet heat flow."""

import numpy as np

import lammps_slm
from conftest import STEEL, block, run_lines


def _hub_energy(lmp):
    return lmp.extract_fix("hub", 0, 0)    # global scalar: total enthalpy (J)


def test_insulated_body_keeps_enthalpy(lmp):
    """Periodic steel block with temperatures across solid, mushy zone and liquid:
    conduction only, 10 000 steps. Pairwise antisymmetric exchange conserves the
    total enthalpy to round-off; 1e-12 relative is the issue's bound."""
    run_lines(lmp, block(6))
    run_lines(lmp, [
        "variable T0 atom 1703+400*sin(2*PI*x/lx)*cos(2*PI*y/ly)*cos(2*PI*z/lz)",
        f"fix hub all slm h 1.5e-4 temperature v_T0 {STEEL}",
        "pair_style slm/conduction", "pair_coeff * *",
        "timestep 5e-5", "thermo 1000", "run 0"])
    e0 = _hub_energy(lmp)
    fl0 = lmp.numpy.extract_fix("hub", 1, 2)[:, 2].copy()
    lmp.command("run 10000")
    e1 = _hub_energy(lmp)
    st = lammps_slm.state(lmp)
    assert abs(e1 - e0) / abs(e0) <= 1e-12
    # not a trivial conservation: solid and liquid at the start, heat exchanged,
    # and the block ends (nearly uniform) inside the mushy zone
    assert fl0.min() == 0.0 and fl0.max() == 1.0
    assert np.ptp(st["T"]) < 0.1 * 800
    assert 0.0 < st["fl"].min() and st["fl"].max() < 1.0


def test_dirichlet_heat_flow_closes_energy_balance(lmp):
    """A slab held at 2000 K heats a 1500 K block: the enthalpy change of all
    material equals the accumulated heat reported by fix slm/temperature."""
    run_lines(lmp, block(8, boundary="f p p"))
    run_lines(lmp, [
        f"fix hub all slm h 1.5e-4 temperature 1500 {STEEL}",
        "region hot block INF 2 INF INF INF INF",
        "group hot region hot",
        "fix hold hot slm/temperature 2000",
        "pair_style slm/conduction", "pair_coeff * *",
        "timestep 5e-5", "run 0"])
    e0 = _hub_energy(lmp)
    lmp.command("run 2000")
    e1 = _hub_energy(lmp)
    q = lmp.extract_fix("hold", 0, 1, 1)    # global vector [power, energy]
    assert q > 0
    assert abs((e1 - e0) - q) / q <= 1e-10
    # some material melted: the latent heat is part of the balance
    assert lmp.extract_fix("hub", 0, 1, 1) > 0


def test_dirichlet_equal_style_variable(lmp):
    """A time-dependent boundary: the held group follows the variable exactly."""
    run_lines(lmp, block(6, boundary="f p p"))
    run_lines(lmp, [
        f"fix hub all slm h 1.5e-4 temperature 1500 {STEEL}",
        "region hot block INF 2 INF INF INF INF", "group hot region hot",
        "variable Tb equal 1500+1e5*time",
        "fix hold hot slm/temperature v_Tb",
        "pair_style slm/conduction", "pair_coeff * *",
        "timestep 5e-5", "run 100"])
    st = lammps_slm.state(lmp)
    hot = st["x"][:, 0] < 2e-4
    t = 100 * 5e-5
    assert np.allclose(st["T"][hot], 1500 + 1e5 * t, rtol=1e-14)
