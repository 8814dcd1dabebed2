"""Analytic reference solutions used by the laser verification cases."""

import numpy as np
from scipy import integrate, special


def gaussian_beer_lambert_rise(t, z, r, P_abs, r_L, alpha, k, rho, cp):
    """Temperature rise at depth z below the surface and distance r from the beam
    axis of a semi-infinite solid with an adiabatic surface, heated from t = 0 by
    the absorbed volumetric source of SPEC 1,
        Q = P_abs 2 alpha/(pi r_L^2) exp(-2 r^2/r_L^2) exp(-alpha z),
    constant properties (k, rho, cp).

    Superposition of instantaneous point sources (Carslaw & Jaeger), the surface
    made adiabatic by an image source at -z'.  With a^2 = r_L^2/2,
    q0 = 2 P_abs/(pi r_L^2) and D = kappa tau:
        dT = int_0^t q0 a^2/(rho cp (a^2 + 4D)) exp(-r^2/(a^2 + 4D)) S(z, D) dtau,
        S  = int_0^inf alpha e^{-alpha z'} [g(z - z') + g(z + z')] dz',
    g the 1-D heat kernel; S in closed form with erfc (via erfcx for stability).
    For alpha -> inf this is the Gaussian surface flux, whose centre value
    q0 a/(k sqrt(pi)) arctan(sqrt(4 kappa t)/a) is checked in the tests.
    """
    kappa = k / (rho * cp)
    a2 = 0.5 * r_L ** 2
    q0 = 2.0 * P_abs / (np.pi * r_L ** 2)

    def S(D):
        s = 2.0 * np.sqrt(D)
        gz = np.exp(-z * z / (4.0 * D))
        b1 = (2.0 * alpha * D - z) / s
        b2 = (2.0 * alpha * D + z) / s
        t2 = special.erfcx(b2) * gz
        if b1 >= 0.0:
            t1 = special.erfcx(b1) * gz
        else:
            t1 = np.exp(alpha * alpha * D - alpha * z) * special.erfc(b1)
        return 0.5 * alpha * (t1 + t2)

    def f(tau):
        if tau <= 0.0:
            return q0 * np.exp(-r * r / a2) * alpha * np.exp(-alpha * z) / (rho * cp)
        D = kappa * tau
        return q0 * a2 / (rho * cp * (a2 + 4 * D)) * np.exp(-r * r / (a2 + 4 * D)) * S(D)

    out = []
    for ti in np.atleast_1d(t):
        # the integrand varies on the time scale 1/(alpha^2 kappa) at first
        t_fast = min(ti, 50.0 / (alpha * alpha * kappa))
        v1, _ = integrate.quad(f, 0.0, t_fast, limit=200, epsabs=0, epsrel=1e-10)
        v2 = 0.0
        if ti > t_fast:
            v2, _ = integrate.quad(f, t_fast, ti, limit=200, epsabs=0, epsrel=1e-10)
        out.append(v1 + v2)
    return np.array(out) if np.ndim(t) else out[0]


def gaussian_surface_centre_rise(t, P_abs, r_L, k, rho, cp):
    """Surface-flux limit at the spot centre: q0 a/(k sqrt(pi)) arctan(sqrt(4 kappa t)/a)."""
    kappa = k / (rho * cp)
    a = r_L / np.sqrt(2.0)
    q0 = 2.0 * P_abs / (np.pi * r_L ** 2)
    return q0 * a / (k * np.sqrt(np.pi)) * np.arctan(np.sqrt(4 * kappa * np.asarray(t)) / a)
