// USER-SLM: measurements of the header-only physics, printed as
// "name value" lines; tests/test_physics.py asserts them.
#include "slm_kernel.h"
#include "slm_material.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using SLM::Material;

static Material make(int law, double Ts, double Tl, double L, double cs, double cl)
{
  Material m;
  m.law = law;
  m.rho0 = 1.0;
  m.Ts = Ts;
  m.Tl = Tl;
  m.latent = L;
  m.cs = cs;
  m.cl = cl;
  m.ks = 1.0;
  m.kl = 5.0;
  m.finalize();
  return m;
}

// max |T(H(T)) - T| over a dense sweep that resolves the mushy zone
static double roundtrip(const Material &m, double Tlo, double Thi)
{
  double err = 0.0;
  const int n = 200000;
  for (int k = 0; k <= n; k++) {
    const double T = Tlo + (Thi - Tlo) * k / n;
    err = std::max(err, std::fabs(m.temperature(m.enthalpy(T)) - T));
  }
  if (m.has_phase_change()) {
    for (int k = 0; k <= n; k++) {
      const double T = m.Ts + (m.Tl - m.Ts) * k / n;
      err = std::max(err, std::fabs(m.temperature(m.enthalpy(T)) - T));
    }
  }
  return err;
}

// |H(T_L) - H(T_S) - (L + mean c (T_L - T_S))|: the latent heat is released exactly
static double latent_error(const Material &m)
{
  const double expect = m.latent + 0.5 * (m.cs + m.cl) * (m.Tl - m.Ts);
  // integrate c_p numerically (midpoint rule) over the zone and compare with H
  const int n = 200000;
  const double dT = (m.Tl - m.Ts) / n;
  double integral = 0.0;
  for (int k = 0; k < n; k++) integral += m.heat_capacity(m.Ts + (k + 0.5) * dT) * dT;
  return std::max(std::fabs(m.enthalpy(m.Tl) - m.enthalpy(m.Ts) - expect),
                  std::fabs(integral - expect)) / expect;
}

// integral of W over space (should be 1) and of r.gradW (should be -dim)
static void kernel_moments(int dim, double &w0, double &w1)
{
  const double h = 0.7;
  SLM::CubicSpline k(h, dim);
  const int n = 200000;
  const double R = k.support();
  const double dr = R / n;
  w0 = w1 = 0.0;
  for (int i = 0; i < n; i++) {
    const double r = (i + 0.5) * dr;
    const double shell = dim == 3 ? 4.0 * M_PI * r * r : (dim == 2 ? 2.0 * M_PI * r : 2.0);
    w0 += k.w(r) * shell * dr;
    w1 += r * k.dwdr(r) * shell * dr;
  }
}

int main()
{
  Material stefan = make(SLM::LAW_SMOOTH, 9.99, 10.01, 1.0, 1.0, 1.0);
  Material steel = make(SLM::LAW_MUSHY, 1679.0, 1727.0, 2.69e5, 711.6, 837.2);
  Material steel_smooth = make(SLM::LAW_SMOOTH, 1679.0, 1727.0, 2.69e5, 711.6, 837.2);
  Material cst;
  cst.law = SLM::LAW_CONSTANT;
  cst.rho0 = 7200.0;
  cst.cs = 500.0;
  cst.ks = 20.0;
  cst.finalize();

  std::printf("roundtrip_smooth_stefan %.6e\n", roundtrip(stefan, 5.0, 15.0));
  std::printf("roundtrip_mushy_steel %.6e\n", roundtrip(steel, 300.0, 3500.0));
  std::printf("roundtrip_smooth_steel %.6e\n", roundtrip(steel_smooth, 300.0, 3500.0));
  std::printf("roundtrip_constant %.6e\n", roundtrip(cst, 300.0, 3500.0));
  std::printf("latent_rel_error_smooth_stefan %.6e\n", latent_error(stefan));
  std::printf("latent_rel_error_mushy_steel %.6e\n", latent_error(steel));
  std::printf("latent_rel_error_smooth_steel %.6e\n", latent_error(steel_smooth));

  // liquid fraction: 0 at T_S, 1 at T_L, 1/2 at the centre of the smooth law
  std::printf("fl_at_Tm_smooth %.15f\n", stefan.liquid_fraction(stefan.enthalpy(10.0)));

  for (int dim = 1; dim <= 3; dim++) {
    double w0, w1;
    kernel_moments(dim, w0, w1);
    std::printf("kernel_norm_%dd %.12f\n", dim, w0);
    std::printf("kernel_rgradw_%dd %.12f\n", dim, w1);
  }
  return 0;
}
