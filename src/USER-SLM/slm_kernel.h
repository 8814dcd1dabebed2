/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: SPH model of selective laser melting for LAMMPS.
   Cubic spline (M4) kernel with support 2h, shared by every style and the
   unit tests, so the kernel exists in exactly one place.
------------------------------------------------------------------------- */

#ifndef SLM_KERNEL_H
#define SLM_KERNEL_H

#include <cmath>

namespace SLM {

class CubicSpline {
 public:
  CubicSpline() = default;
  CubicSpline(double h, int dim) { set(h, dim); }

  void set(double h_in, int dim)
  {
    h = h_in;
    inv_h = 1.0 / h;
    double sigma;
    if (dim == 3)
      sigma = 1.0 / M_PI;
    else if (dim == 2)
      sigma = 10.0 / (7.0 * M_PI);
    else
      sigma = 2.0 / 3.0;
    norm = sigma * std::pow(inv_h, dim);
    dnorm = norm * inv_h;
  }

  double support() const { return 2.0 * h; }

  // W(r)
  double w(double r) const
  {
    const double q = r * inv_h;
    if (q < 1.0) return norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const double s = 2.0 - q;
      return norm * 0.25 * s * s * s;
    }
    return 0.0;
  }

  // dW/dr (<= 0); grad_i W_ij = dwdr * r_ij / r
  double dwdr(double r) const
  {
    const double q = r * inv_h;
    if (q < 1.0) return dnorm * q * (-3.0 + 2.25 * q);
    if (q < 2.0) {
      const double s = 2.0 - q;
      return -0.75 * dnorm * s * s;
    }
    return 0.0;
  }

  // dW/dr for r < 2h (the caller has checked the cutoff) without branches, which
  // mispredict in pair loops: with s = 2-q, u = 1-q, w = |u|+u,
  // dW/dq / norm = 3 max(u,0)^2 - 0.75 s^2 = 0.75 (w-s)(w+s)
  double dwdr_inside(double r) const
  {
    const double q = r * inv_h;
    const double s = 2.0 - q, u = 1.0 - q;
    const double w = std::fabs(u) + u;
    return (0.75 * dnorm) * (w - s) * (w + s);
  }

  // W for r < 2h without branches: W/norm = s^3/4 - max(u,0)^3 = (2 s^3 - w^3)/8
  double w_inside(double r) const
  {
    const double q = r * inv_h;
    const double s = 2.0 - q, u = 1.0 - q;
    const double w = std::fabs(u) + u;
    return (0.125 * norm) * (2.0 * s * s * s - w * w * w);
  }

  // dW/dr / r, finite at r = 0: grad_i W_ij = dwdr_over_r * r_ij
  double dwdr_over_r(double r) const
  {
    const double q = r * inv_h;
    if (q < 1.0) return dnorm * inv_h * (-3.0 + 2.25 * q);
    if (q < 2.0) {
      const double s = 2.0 - q;
      return -0.75 * dnorm * s * s / r;
    }
    return 0.0;
  }

  double h = 1.0, inv_h = 1.0, norm = 0.0, dnorm = 0.0;
};

}    // namespace SLM

#endif
