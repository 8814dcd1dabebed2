/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: per-type material with temperature-dependent properties.
   One place for c_p(T), chi(T), H(T), T(H) and the liquid fraction.

   Laws (SPEC 1, 3.1):
     constant : c_p = cp, chi = k, no phase change (state fixed solid or liquid)
     mushy    : step functions c_S | (c_S+c_L)/2 + L/(T_L-T_S) | c_L
     smooth   : c_S | (c_S+c_L)/2 + (3L/(4d^3))(d^2-(T-T_m)^2) | c_L,
                T_m = (T_S+T_L)/2, d = (T_L-T_S)/2 (parabolic smoothed delta)
   chi follows chi_S | (chi_S+chi_L)/2 | chi_L over [T_S, T_L] for both
   phase-change laws.
   H(T) = int_0^T c_p dT, so H is continuous and strictly increasing and the
   inversion T(H) is exact to round-off (closed form per piece; the cubic
   piece of the smooth law is solved by safeguarded Newton to machine
   precision).
------------------------------------------------------------------------- */

#ifndef SLM_MATERIAL_H
#define SLM_MATERIAL_H

#include <algorithm>
#include <cmath>
#include <limits>

namespace SLM {

enum Law { LAW_NONE = 0, LAW_CONSTANT, LAW_MUSHY, LAW_SMOOTH };
enum KRule { KRULE_DEFAULT = 0, KRULE_MEAN, KRULE_STEP, KRULE_FRACTION };
enum SigmaLaw { SIGMA_NONE = 0, SIGMA_CONSTANT, SIGMA_LINEAR, SIGMA_SAHOO };

// universal gas constant in the per-kmol units of Sahoo et al. (SPEC 3.4)
constexpr double R_GAS_KMOL = 8314.5;    // J/(kmol K)

struct Material {
  int law = LAW_NONE;
  double rho0 = 0.0;          // reference density (kg/m^3)
  double Ts = 0.0, Tl = 0.0;  // solidus, liquidus (K)
  double latent = 0.0;        // latent heat (J/kg)
  double cs = 0.0, cl = 0.0;  // heat capacity solid/liquid (J/(kg K))
  double ks = 0.0, kl = 0.0;  // conductivity solid/liquid (W/(m K))
  int state = 0;              // constant law only: 0 solid, 1 liquid
  int krule = KRULE_DEFAULT;  // conductivity over the mushy zone (see conductivity())

  // flow (pair slm/flow; SPEC 1, 2.2): set by the material keywords
  int flow = 0;               // viscosity and sound_speed given
  double mu = 0.0;            // dynamic viscosity (Pa s)
  double sound = 0.0;         // artificial sound speed c_s (m/s)
  double beta = 0.0;          // volumetric thermal expansion (1/K)
  double Tref = 0.0;          // temperature at which the density is rho0 (K)
  // surface tension sigma(T) (pair slm/surface; SPEC 2.4, 3.4):
  //   constant: sigma0; linear: sigma0 + dsdT (T - Tsig);
  //   sahoo: sigma0 + dsdT (T - Tsig) - R T Gamma ln(1 + k1 a exp(-dH0/(R T)))
  int sigma_law = SIGMA_NONE;
  double sigma0 = 0.0;        // N/m
  double dsdT = 0.0;          // N/(m K) (Sahoo's -A)
  double Tsig = 0.0;          // K (Sahoo's T_m)
  double gamma_s = 0.0, k1 = 0.0, a_s = 0.0, dH0 = 0.0;    // kmol/m^2, -, -, J/kmol
  // sigma(T) held at sigma(Tsig_max) above Tsig_max (keyword T_sigma_max): the laws
  // are fits below the boiling point, and extrapolated they turn negative (Sahoo with
  // the SPEC 3.4 set above 6292 K)
  double Tsig_max = std::numeric_limits<double>::infinity();

  // derived by finalize()
  double Hs = 0.0, Hl = 0.0;  // H(T_S), H(T_L)
  double cm = 0.0;            // mean heat capacity in the mushy zone
  double km = 0.0;            // mean conductivity in the mushy zone
  double Tm = 0.0, d = 0.0, a = 0.0;    // smooth law: centre, half width, 3L/(4d^3)
  double slope = 0.0;         // mushy law: c_p inside the zone

  void finalize()
  {
    if (krule == KRULE_DEFAULT) krule = KRULE_MEAN;
    if (law == LAW_CONSTANT) {
      cl = cs;
      kl = ks;
      km = ks;
      return;
    }
    cm = 0.5 * (cs + cl);
    km = 0.5 * (ks + kl);
    Hs = cs * Ts;
    if (law == LAW_MUSHY) {
      slope = cm + latent / (Tl - Ts);
      Hl = Hs + slope * (Tl - Ts);
    } else {
      Tm = 0.5 * (Ts + Tl);
      d = 0.5 * (Tl - Ts);
      a = 3.0 * latent / (4.0 * d * d * d);
      Hl = Hs + cm * (Tl - Ts) + latent;
    }
  }

  // rho0(T) = rho0 [1 - beta (T - Tref)] (SPEC 1 decision)
  double rho_ref(double T) const { return rho0 * (1.0 - beta * (T - Tref)); }

  // P = c_s^2 (rho - rho0(T))
  double pressure(double rho, double T) const { return sound * sound * (rho - rho_ref(T)); }

  // Sahoo's adsorption term k1 a exp(-dH0/(R T))
  double sahoo_ka(double T) const { return k1 * a_s * std::exp(-dH0 / (R_GAS_KMOL * T)); }

  double surface_tension(double T) const
  {
    if (sigma_law == SIGMA_NONE) return 0.0;
    if (sigma_law == SIGMA_CONSTANT) return sigma0;
    T = std::min(T, Tsig_max);
    double s = sigma0 + dsdT * (T - Tsig);
    if (sigma_law == SIGMA_SAHOO) s -= R_GAS_KMOL * T * gamma_s * std::log1p(sahoo_ka(T));
    return s;
  }

  // the lowest temperature above T_sigma (below 1e5 K, to 1 K) where sigma(T) < 0; inf
  // if none (below T_sigma the material is solid or undercooled; Sahoo's term overflows
  // towards 0 K)
  double sigma_zero_temperature() const
  {
    for (double T = std::max(Tsig, 1.0); T < 1e5; T += 1.0)
      if (surface_tension(T) < 0.0) return T;
    return std::numeric_limits<double>::infinity();
  }

  // d sigma/dT, in closed form; for Sahoo, with K a = k1 a exp(-dH0/(R T)):
  // -R Gamma ln(1 + K a) - Gamma dH0 K a / (T (1 + K a))
  double dsigma_dT(double T) const
  {
    if (sigma_law == SIGMA_NONE || sigma_law == SIGMA_CONSTANT || T > Tsig_max) return 0.0;
    double d = dsdT;
    if (sigma_law == SIGMA_SAHOO) {
      const double ka = sahoo_ka(T);
      d -= R_GAS_KMOL * gamma_s * std::log1p(ka) + gamma_s * dH0 * ka / (T * (1.0 + ka));
    }
    return d;
  }

  bool has_phase_change() const { return law == LAW_MUSHY || law == LAW_SMOOTH; }

  // smooth law: H - Hs inside the zone as a function of u = T - Ts
  double smooth_zone(double T) const
  {
    const double u = T - Ts;
    const double v = T - Tm;
    return cm * u + a * (d * d * u - (v * v * v + d * d * d) / 3.0);
  }

  double enthalpy(double T) const
  {
    if (law == LAW_CONSTANT) return cs * T;
    if (T <= Ts) return cs * T;
    if (T >= Tl) return Hl + cl * (T - Tl);
    if (law == LAW_MUSHY) return Hs + slope * (T - Ts);
    return Hs + smooth_zone(T);
  }

  double heat_capacity(double T) const
  {
    if (law == LAW_CONSTANT) return cs;
    if (T <= Ts) return cs;
    if (T >= Tl) return cl;
    if (law == LAW_MUSHY) return slope;
    const double v = T - Tm;
    return cm + a * (d * d - v * v);
  }

  double temperature(double H) const
  {
    if (law == LAW_CONSTANT) return H / cs;
    if (H <= Hs) return H / cs;
    if (H >= Hl) return Tl + (H - Hl) / cl;
    if (law == LAW_MUSHY) return Ts + (H - Hs) / slope;

    // smooth law: g(T) = smooth_zone(T) - (H - Hs) is increasing on [Ts, Tl]
    const double target = H - Hs;
    double lo = Ts, hi = Tl;
    double T = Ts + (Tl - Ts) * target / (Hl - Hs);
    for (int iter = 0; iter < 200; iter++) {
      const double g = smooth_zone(T) - target;
      if (g > 0.0)
        hi = T;
      else
        lo = T;
      double Tn = T - g / heat_capacity(T);
      if (!(Tn > lo && Tn < hi)) Tn = 0.5 * (lo + hi);
      const double step = std::fabs(Tn - T);
      T = Tn;
      if (step <= 4.0e-16 * std::fabs(T) || hi - lo <= 4.0e-16 * std::fabs(T)) break;
    }
    return T;
  }

  // chi over [T_S, T_L]: KRULE_MEAN (chi_S+chi_L)/2 (SPEC 1, the default: it
  // gave the smallest Stefan error, see doc/verification.md), KRULE_STEP chi_S
  // below the centre T_m and chi_L from it on, KRULE_FRACTION chi_S + f_L (chi_L - chi_S)
  double conductivity(double T) const
  {
    if (law == LAW_CONSTANT) return ks;
    if (T < Ts) return ks;
    if (T > Tl) return kl;
    if (krule == KRULE_STEP) return T < 0.5 * (Ts + Tl) ? ks : kl;
    if (krule == KRULE_FRACTION) return ks + liquid_fraction(enthalpy(T)) * (kl - ks);
    return km;
  }

  double liquid_fraction(double H) const
  {
    if (law == LAW_CONSTANT) return state ? 1.0 : 0.0;
    if (H <= Hs) return 0.0;
    if (H >= Hl) return 1.0;
    return (H - Hs) / (Hl - Hs);
  }
};

}    // namespace SLM

#endif
