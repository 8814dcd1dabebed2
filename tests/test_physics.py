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


def _sahoo(T, A=4.3e-4):
    import math
    R, gamma, k1, a, dH0 = 8314.5, 1.3e-8, 3.18e-3, 0.0022, -1.66e8
    return 1.943 - A * (T - 1773.0) - R * T * gamma * math.log(1 + k1 * a * math.exp(-dH0 / (R * T)))


def test_sahoo_surface_tension(measured):
    # SPEC 3.4 quotes sigma = 1.86 N/m at T_m = 1773 K (2 decimals: +-0.005), and the
    # formula written out independently here agrees to round-off at 1773 and 3000 K.
    # (SPEC's 1.33 N/m at 3000 K is what the printed A = 0.5e-3 gives; with the decided
    # A = 4.3e-4 the same formula gives 1.41 N/m: see doc/theory.md)
    assert abs(measured["sahoo_sigma_1773"] - 1.86) <= 0.005
    for T in (1773, 3000):
        assert abs(measured[f"sahoo_sigma_{T}"] - _sahoo(T)) <= 1e-9
    assert abs(_sahoo(3000, A=0.5e-3) - 1.33) <= 0.005


def test_linear_surface_tension(measured):
    # sigma0 + dsigma/dT (T - T_ref) = 1.5 - 4.3e-4 * 1000
    assert abs(measured["linear_sigma_2700"] - 1.07) <= 1e-12


def test_surface_tension_zero_and_cap(measured):
    # the SPEC 3.4 Sahoo law is negative above 6292 K (to the 1 K step of the scan; the
    # formula written out here changes sign between 6291 and 6292 K), the linear law
    # at T_sigma + sigma0/|dsigma/dT| = 1700 + 3488.4 K; T_sigma_max 3090 holds sigma at
    # sigma(3090 K) above, with d sigma/dT = 0 there, and changes nothing below
    assert _sahoo(6291) > 0 > _sahoo(6292)
    assert measured["sahoo_zero_temperature"] == 6292.0
    assert measured["linear_zero_temperature"] == 5189.0
    assert abs(measured["capped_sigma_3090"] - _sahoo(3090)) <= 1e-9
    assert measured["capped_sigma_8000"] == measured["capped_sigma_3090"]
    assert measured["capped_sigma_2000"] == measured["uncapped_sigma_2000"]
    assert measured["capped_dsigma_2000"] == measured["uncapped_dsigma_2000"] < 0
    assert measured["capped_dsigma_3091"] == 0.0


@pytest.mark.parametrize("law", ["sahoo", "linear"])
def test_dsigma_dT_closed_form(measured, law):
    # the closed-form derivative against a central difference with step 1e-3 K
    # (truncation ~ 1e-9 relative, round-off ~ 1e-16 sigma / 1e-3 K ~ 1e-13)
    assert measured[f"{law}_dsigma_rel_error"] <= 1e-6


@pytest.mark.parametrize("dim", [2, 3])
def test_flat_surface_colour_profile(measured, dim):
    # SPEC 2.3: with h = 1.5 dx the threshold 0.95 flags exactly one layer of a flat
    # lattice surface; deep inside C is the lattice sum of W (1 to 0.5 %); |grad C|
    # integrates to about 1/2 across the half-profile of a free surface (SPEC 2.4)
    assert measured[f"flat_C_top_{dim}d"] < 0.95 <= measured[f"flat_C_second_{dim}d"]
    assert abs(measured[f"flat_C_deep_{dim}d"] - 1.0) <= 0.005
    assert abs(measured[f"flat_gradC_integral_{dim}d"] - 0.5) <= 0.01


def test_gradient_correction_solve(measured):
    # M g = b solved for a well-conditioned symmetric M, to round-off
    assert measured["moment_solve_error"] <= 1e-12


def test_normal_limiter(measured):
    # a turn below the 1-degree cap passes unchanged; a 90-degree one is cut to the
    # cap, in the plane of the two normals, at unit length; an opposite one keeps n
    assert abs(measured["limit_small_turn_deg"] - 0.5) <= 1e-9
    assert abs(measured["limit_large_turn_deg"] - 1.0) <= 1e-9
    assert measured["limit_large_plane_error"] <= 1e-14
    assert measured["limit_large_norm_error"] <= 1e-14
    assert measured["limit_opposite_z"] == 1.0


def test_branch_free_kernel_derivative(measured):
    # dwdr_inside (used in the slm/flow pair loop) equals dwdr on [0, 2h) to round-off
    assert measured["kernel_dwdr_inside_error"] <= 1e-14
    # and W (the colour sum of pair slm/conduction's surface images)
    assert measured["kernel_w_inside_error"] <= 1e-14


def test_depth_from_colour(measured):
    # the curvature shift places a particle by its colour: the flat-surface layers sit
    # at (k + 1/2) dx, linear in C between them, and an exposed particle (C below the
    # top layer's) at dx/2
    assert abs(measured["depth_top_layer"] - 0.5) <= 1e-12
    assert abs(measured["depth_second_layer"] - 1.5) <= 1e-12
    assert abs(measured["depth_midway"] - 1.0) <= 1e-12
    assert abs(measured["depth_exposed"] - 0.5) <= 1e-12


def test_laser_footprint_and_total(measured):
    """The erf footprint fraction of fix slm/laser equals a 2000 x 2000 midpoint sum
    of the Gaussian over a rectangle (to 1e-6), and Q_L integrated over the half
    space is (1 - K) P (to 1e-6: the depth quadrature's error)."""
    assert measured["laser_fraction_rel_error"] < 1e-6
    assert measured["laser_total_rel_error"] < 1e-6


def test_scan_path(measured):
    """A line, a laser-off jump and a dwell: positions and power at chosen times
    exact to 1e-15 m, the path off at its end point, the total duration, and a
    zero-length line rejected."""
    assert measured["scan_path_error"] < 1e-15
    assert measured["scan_path_duration_error"] < 1e-15
    assert measured["scan_path_parse_ok"] == 1
