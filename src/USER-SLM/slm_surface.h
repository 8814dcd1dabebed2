/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: small pieces of the surface model (SPEC 2.3-2.4) shared by
   pair slm/surface and the unit tests: the colour profile of a flat
   lattice surface (what the surface delta is measured against) and the
   kernel-gradient correction of grad T.
------------------------------------------------------------------------- */

#ifndef SLM_SURFACE_H
#define SLM_SURFACE_H

#include "slm_kernel.h"

#include <cmath>
#include <vector>

namespace SLM {

// colour and normal gradient of the particle at depth `layer` (0: the top
// layer) below a flat lattice surface, from all lattice sites not above it
inline void flat_layer(const CubicSpline &k, double dx, int dim, int layer, double &C,
                       double &gradC)
{
  const int n = static_cast<int>(std::ceil(k.support() / dx)) + 1;
  const double vol = std::pow(dx, dim);
  const double cut2 = k.support() * k.support();
  C = gradC = 0.0;
  const int ny = dim >= 2 ? n : 0, nz = dim >= 3 ? n : 0;
  // the normal is the last coordinate axis; sites at normal offset dz (layer
  // index above the particle <= layer, i.e. not above the surface)
  for (int a = -n; a <= n; a++) {
    const double dn = a * dx;    // site - particle along the normal
    if (a > layer) continue;     // above the top layer: no material
    for (int b = -ny; b <= ny; b++)
      for (int c = -nz; c <= nz; c++) {
        const double t1 = b * dx, t2 = c * dx;
        const double rsq = dn * dn + t1 * t1 + t2 * t2;
        if (rsq >= cut2) continue;
        const double r = std::sqrt(rsq);
        C += vol * k.w(r);
        // grad_i W_ij = W'(r) r_ij / r with r_ij = x_i - x_j, normal component -dn
        if (r > 0.0) gradC += vol * k.dwdr(r) * (-dn) / r;
      }
  }
}

// colours of the first layers under a flat lattice surface: C[k] at depth (k + 1/2) dx
inline std::vector<double> flat_colours(const CubicSpline &k, double dx, int dim)
{
  const int n = static_cast<int>(std::ceil(k.support() / dx)) + 1;
  std::vector<double> c(n);
  for (int layer = 0; layer < n; layer++) {
    double g;
    flat_layer(k, dx, dim, layer, c[layer], g);
  }
  return c;
}

// does |grad C| = g define a surface normal?  Not for a lone particle (g = 0), nor
// where grad C cancels to round-off (the middle layer of a sheet three particles
// thick): that vector points where the summation order, hence the ranks, say
inline bool has_normal(double g, double h)
{
  return g * h > 1e-6;
}

// depth below the free surface of a particle of colour C, by linear interpolation
// in the flat-surface colours (dx/2 at or below the top layer's colour)
inline double depth_from_colour(const std::vector<double> &c, double dx, double C)
{
  if (C <= c[0]) return 0.5 * dx;
  for (size_t k = 1; k < c.size(); k++)
    if (C < c[k]) return (k - 0.5 + (C - c[k - 1]) / (c[k] - c[k - 1])) * dx;
  return (c.size() - 0.5) * dx;
}

// solve the symmetric system M g = b of the kernel-gradient correction
// (M = -sum V_j W'/r r_ij r_ij, the identity for a full kernel support);
// returns false when M is too ill-conditioned to trust (then g = b)
inline bool solve_moment(int dim, const double *M6, const double *b, double *g)
{
  // M6: xx, yy, zz, xy, xz, yz
  const double xx = M6[0], yy = M6[1], zz = M6[2], xy = M6[3], xz = M6[4], yz = M6[5];
  g[0] = b[0];
  g[1] = b[1];
  g[2] = b[2];
  const double scale = std::fabs(xx) + std::fabs(yy) + std::fabs(zz);
  if (!(scale > 0.0)) return false;
  if (dim == 2) {
    const double det = xx * yy - xy * xy;
    if (!(std::fabs(det) > 1e-6 * scale * scale)) return false;
    g[0] = (yy * b[0] - xy * b[1]) / det;
    g[1] = (xx * b[1] - xy * b[0]) / det;
    g[2] = 0.0;
    return true;
  }
  const double c00 = yy * zz - yz * yz, c01 = xz * yz - xy * zz, c02 = xy * yz - xz * yy;
  const double c11 = xx * zz - xz * xz, c12 = xy * xz - xx * yz, c22 = xx * yy - xy * xy;
  const double det = xx * c00 + xy * c01 + xz * c02;
  if (!(std::fabs(det) > 1e-6 * scale * scale * scale)) return false;
  g[0] = (c00 * b[0] + c01 * b[1] + c02 * b[2]) / det;
  g[1] = (c01 * b[0] + c11 * b[1] + c12 * b[2]) / det;
  g[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det;
  return true;
}

// unit normal k along g, turned from the unit normal n by at most max_turn
// (radians): the kernel-gradient correction of a normal is a small turn where the
// lattice is merely strained; a larger one comes from an irregular, poorly
// supported neighbourhood, where it would feed back on the particles' positions
inline void limit_normal(const double *n, const double *g, double max_turn, double *k)
{
  const double gl = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const double nl = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  if (!(gl > 0.0) || !(nl > 0.0)) {
    for (int d = 0; d < 3; d++) k[d] = nl > 0.0 ? n[d] : 0.0;
    return;
  }
  for (int d = 0; d < 3; d++) k[d] = g[d] / gl;
  const double c = n[0] * k[0] + n[1] * k[1] + n[2] * k[2];
  if (c >= std::cos(max_turn)) return;
  // k = cos(max_turn) n + sin(max_turn) t, t the unit part of k normal to n
  double t[3] = {k[0] - c * n[0], k[1] - c * n[1], k[2] - c * n[2]};
  const double tl = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  if (!(tl > 0.0)) {    // k opposite to n: no direction to turn in, keep n
    for (int d = 0; d < 3; d++) k[d] = n[d];
    return;
  }
  const double cm = std::cos(max_turn), sm = std::sin(max_turn) / tl;
  for (int d = 0; d < 3; d++) k[d] = cm * n[d] + sm * t[d];
}

}    // namespace SLM

#endif
