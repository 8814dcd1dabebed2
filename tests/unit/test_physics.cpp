// USER-SLM: measurements of the header-only physics, printed as
// "name value" lines; tests/test_physics.py asserts them.
#include "slm_kernel.h"
#include "slm_laser.h"
#include "slm_material.h"
#include "slm_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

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

// the Fe-S steel of SPEC 3.4 (Sahoo, DebRoy & McNallan 1988)
static Material sahoo_steel()
{
  Material m;
  m.sigma_law = SLM::SIGMA_SAHOO;
  m.sigma0 = 1.943;
  m.dsdT = -4.3e-4;
  m.Tsig = 1773.0;
  m.gamma_s = 1.3e-8;
  m.k1 = 3.18e-3;
  m.a_s = 0.0022;
  m.dH0 = -1.66e8;
  return m;
}

// max relative difference between dsigma/dT and a central difference (step 1e-3 K)
static double dsigma_error(const Material &m, double Tlo, double Thi)
{
  double err = 0.0;
  for (int k = 0; k <= 1000; k++) {
    const double T = Tlo + (Thi - Tlo) * k / 1000;
    const double fd = (m.surface_tension(T + 1e-3) - m.surface_tension(T - 1e-3)) / 2e-3;
    const double an = m.dsigma_dT(T);
    err = std::max(err, std::fabs(an - fd) / std::max(std::fabs(an), 1e-3));
  }
  return err;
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

  // the branch-free W' of the pair loops against the reference, over [0, 2h)
  {
    SLM::CubicSpline k(0.7, 3);
    double err = 0.0;
    for (int i = 0; i < 100000; i++) {
      const double r = k.support() * i / 100000.0;
      err = std::max(err, std::fabs(k.dwdr_inside(r) - k.dwdr(r)) / (k.dnorm));
    }
    std::printf("kernel_dwdr_inside_error %.6e\n", err);
    double errw = 0.0;
    for (int i = 0; i < 100000; i++) {
      const double r = k.support() * i / 100000.0;
      errw = std::max(errw, std::fabs(k.w_inside(r) - k.w(r)) / (k.norm));
    }
    std::printf("kernel_w_inside_error %.6e\n", errw);
  }

  for (int dim = 1; dim <= 3; dim++) {
    double w0, w1;
    kernel_moments(dim, w0, w1);
    std::printf("kernel_norm_%dd %.12f\n", dim, w0);
    std::printf("kernel_rgradw_%dd %.12f\n", dim, w1);
  }

  // surface tension laws
  Material st = sahoo_steel();
  std::printf("sahoo_sigma_1773 %.10f\n", st.surface_tension(1773.0));
  std::printf("sahoo_sigma_3000 %.10f\n", st.surface_tension(3000.0));
  std::printf("sahoo_dsigma_rel_error %.6e\n", dsigma_error(st, 1500.0, 3500.0));
  Material lin;
  lin.sigma_law = SLM::SIGMA_LINEAR;
  lin.sigma0 = 1.5;
  lin.dsdT = -4.3e-4;
  lin.Tsig = 1700.0;
  std::printf("linear_sigma_2700 %.12f\n", lin.surface_tension(2700.0));
  std::printf("linear_dsigma_rel_error %.6e\n", dsigma_error(lin, 1500.0, 3500.0));
  // where the Sahoo law of SPEC 3.4 turns negative, and the law held above 3090 K
  std::printf("sahoo_zero_temperature %.1f\n", st.sigma_zero_temperature());
  std::printf("linear_zero_temperature %.1f\n", lin.sigma_zero_temperature());
  Material cap = st;
  cap.Tsig_max = 3090.0;
  std::printf("capped_sigma_3090 %.12f\n", cap.surface_tension(3090.0));
  std::printf("capped_sigma_8000 %.12f\n", cap.surface_tension(8000.0));
  std::printf("capped_sigma_2000 %.12f\n", cap.surface_tension(2000.0));
  std::printf("uncapped_sigma_2000 %.12f\n", st.surface_tension(2000.0));
  std::printf("capped_dsigma_2000 %.12e\n", cap.dsigma_dT(2000.0));
  std::printf("uncapped_dsigma_2000 %.12e\n", st.dsigma_dT(2000.0));
  std::printf("capped_dsigma_3091 %.12e\n", cap.dsigma_dT(3091.0));

  // colour profile below a flat lattice surface (h = 1.5 dx): C of the top two
  // layers and the sum of |grad C| dx over all layers (the half-profile)
  for (int dim = 2; dim <= 3; dim++) {
    SLM::CubicSpline k(1.5, dim);
    double total = 0.0, C0 = 0.0, C1 = 0.0, Cdeep = 0.0;
    for (int layer = 0; layer < 8; layer++) {
      double C, g;
      SLM::flat_layer(k, 1.0, dim, layer, C, g);
      total += std::fabs(g);
      if (layer == 0) C0 = C;
      if (layer == 1) C1 = C;
      Cdeep = C;
    }
    std::printf("flat_C_top_%dd %.6f\n", dim, C0);
    std::printf("flat_C_second_%dd %.6f\n", dim, C1);
    std::printf("flat_C_deep_%dd %.6f\n", dim, Cdeep);
    std::printf("flat_gradC_integral_%dd %.6f\n", dim, total);
  }

  // depth below a flat surface from the colour: the layer centres, and between them
  {
    SLM::CubicSpline k(1.5, 2);
    const std::vector<double> c = SLM::flat_colours(k, 1.0, 2);
    std::printf("depth_top_layer %.12f\n", SLM::depth_from_colour(c, 1.0, c[0]));
    std::printf("depth_second_layer %.12f\n", SLM::depth_from_colour(c, 1.0, c[1]));
    std::printf("depth_midway %.12f\n", SLM::depth_from_colour(c, 1.0, 0.5 * (c[0] + c[1])));
    std::printf("depth_exposed %.12f\n", SLM::depth_from_colour(c, 1.0, 0.3));
  }

  // kernel-gradient correction: a symmetric moment matrix applied to a known gradient
  const double M[6] = {0.6, 0.9, 0.7, 0.1, -0.05, 0.2}, g0[3] = {1.0, -2.0, 0.5};
  const double b[3] = {M[0] * g0[0] + M[3] * g0[1] + M[4] * g0[2],
                       M[3] * g0[0] + M[1] * g0[1] + M[5] * g0[2],
                       M[4] * g0[0] + M[5] * g0[1] + M[2] * g0[2]};
  double g[3];
  SLM::solve_moment(3, M, b, g);
  std::printf("moment_solve_error %.6e\n",
              std::max({std::fabs(g[0] - g0[0]), std::fabs(g[1] - g0[1]), std::fabs(g[2] - g0[2])}));

  // normal limiter: a small turn passes unchanged, a large one is cut to the cap
  // in the plane of the two normals, an opposite one leaves n
  {
    const double n[3] = {0.0, 0.0, 1.0}, cap = 1.0 * M_PI / 180.0;
    const double small[3] = {2.0 * std::sin(0.5 * cap), 0.0, 2.0 * std::cos(0.5 * cap)};
    const double large[3] = {3.0, 4.0, 0.0}, opposite[3] = {0.0, 0.0, -2.0};
    double k[3];
    SLM::limit_normal(n, small, cap, k);
    std::printf("limit_small_turn_deg %.12f\n", std::acos(k[2]) * 180.0 / M_PI);
    SLM::limit_normal(n, large, cap, k);
    std::printf("limit_large_turn_deg %.12f\n", std::acos(k[2]) * 180.0 / M_PI);
    std::printf("limit_large_plane_error %.3e\n", std::fabs(4.0 * k[0] - 3.0 * k[1]));
    std::printf("limit_large_norm_error %.3e\n", std::fabs(std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]) - 1.0));
    SLM::limit_normal(n, opposite, cap, k);
    std::printf("limit_opposite_z %.12f\n", k[2]);
  }

  // laser: the erf footprint integral against a midpoint sum of the Gaussian, and the
  // volume integral of Q_L over a half space, (1 - K) P
  {
    SLM::Beam beam;
    beam.radius = 1e-4;
    beam.reflectance = 0.7;
    beam.alpha = 1e5;
    const double x0 = -0.5e-4, x1 = 1.5e-4, y0 = 0.2e-4, y1 = 0.9e-4, bx = 0.1e-4, by = 0.3e-4;
    const int n = 2000;
    double sum = 0.0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        const double x = x0 + (i + 0.5) * (x1 - x0) / n, y = y0 + (j + 0.5) * (y1 - y0) / n;
        const double r2 = (x - bx) * (x - bx) + (y - by) * (y - by);
        sum += 2.0 / (M_PI * beam.radius * beam.radius) * beam.gauss(r2);
      }
    sum *= (x1 - x0) * (y1 - y0) / (double(n) * n);
    std::printf("laser_fraction_rel_error %.6e\n",
                std::fabs(beam.fraction(x0, x1, y0, y1, bx, by) / sum - 1.0));
    // Q_L integrated over the plane (erf fraction of the whole plane: 1) and depth
    double depth = 0.0;
    const int nz = 200000;
    const double dz = 50.0 / beam.alpha / nz;
    for (int k = 0; k < nz; k++) depth += beam.q(100.0, 0.0, (k + 0.5) * dz) * dz;
    // the r = 0 value times the Gaussian's area integral pi r_L^2 / 2
    const double total = depth * M_PI * beam.radius * beam.radius / 2.0;
    std::printf("laser_total_rel_error %.6e\n", std::fabs(total / ((1.0 - 0.7) * 100.0) - 1.0));
  }

  // scan path: a line, a jump with the laser off and a dwell; times and positions
  {
    SLM::ScanPath path;
    const std::string e1 = path.add_line({"line"}, {0.0, 0.0, 1e-3, 0.0, 0.5, 100.0});
    const std::string e2 = path.add_line({"line"}, {1e-3, 0.0, 1e-3, 1e-4, 1.0, 0.0});
    const std::string e3 = path.add_line({"dwell"}, {1e-3, 1e-4, 1e-3, 50.0});
    const std::string bad = path.add_line({"line"}, {0.0, 0.0, 0.0, 0.0, 1.0, 1.0});
    double x, y, p, err = 0.0;
    path.at(1e-3, x, y, p);    // half way along the first line
    err = std::max({err, std::fabs(x - 0.5e-3), std::fabs(y), std::fabs(p - 100.0)});
    path.at(2e-3 + 0.5e-4, x, y, p);    // half way along the jump, laser off
    err = std::max({err, std::fabs(x - 1e-3), std::fabs(y - 0.5e-4), std::fabs(p)});
    path.at(2.1e-3 + 0.5e-3, x, y, p);    // dwelling
    err = std::max({err, std::fabs(x - 1e-3), std::fabs(y - 1e-4), std::fabs(p - 50.0)});
    path.at(5e-3, x, y, p);    // after the end: off at the end point
    err = std::max({err, std::fabs(x - 1e-3), std::fabs(y - 1e-4), std::fabs(p)});
    std::printf("scan_path_error %.6e\n", err);
    std::printf("scan_path_duration_error %.6e\n", std::fabs(path.duration() - 3.1e-3));
    std::printf("scan_path_parse_ok %d\n", int(e1.empty() && e2.empty() && e3.empty() && !bad.empty()));
  }
  return 0;
}
