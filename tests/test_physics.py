"""Header-only physics measured directly (tests/unit/test_physics.cpp)."""

import subprocess

import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def measured():
    exe = REPO / "build" / "slm_unit_tests"
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines())}


@pytest.mark.parametrize("law", ["smooth_stefan", "mushy_steel", "smooth_steel", "constant"])
def test_enthalpy_temperature_roundtrip(measured, law):
    # T(H(T)) = T within 1e-12 K over a sweep from solid to liquid (issue 2)
    assert measured[f"roundtrip_{law}"] <= 1e-12


@pytest.mark.parametrize("law", ["smooth_stefan", "mushy_steel", "smooth_steel"])
def test_latent_heat_exact(measured, law):
    # H(T_L) - H(T_S) = L + mean c (T_L - T_S), and equals the integral of c_p
    # (midpoint rule, 2e5 intervals: quadrature error < 1e-10 relative)
    assert measured[f"latent_rel_error_{law}"] <= 1e-10


def test_liquid_fraction_half_at_melting_point(measured):
    # the smoothed delta is symmetric about T_m, so f_L(T_m) = 1/2
    assert abs(measured["fl_at_Tm_smooth"] - 0.5) <= 1e-12


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_normalised(measured, dim):
    # integral of W = 1 and of r.grad W = -dim (integration by parts), quadrature 1e-9
    assert abs(measured[f"kernel_norm_{dim}d"] - 1.0) <= 1e-9
    assert abs(measured[f"kernel_rgradw_{dim}d"] + dim) <= 1e-9
