/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: the laser source of SPEC 1 (Gaussian beam, Beer-Lambert
   absorption) and scan paths, header-only so that fix slm/laser and the unit
   tests share them.

     Q_L = (1 - K) 2 alpha P / (pi r_L^2) exp(-2 r^2 / r_L^2) exp(-alpha d)

   The beam is vertical (along -z); r is the distance from its axis in the
   xy plane and d the depth below the irradiated surface.
------------------------------------------------------------------------- */

#ifndef SLM_LASER_H
#define SLM_LASER_H

#include <cmath>
#include <string>
#include <vector>

namespace SLM {

struct Beam {
  double radius = 0.0;         // 1/e^2 radius r_L (m)
  double reflectance = 0.0;    // K
  double alpha = 0.0;          // absorption coefficient (1/m)

  // the Gaussian factor exp(-2 r^2/r_L^2) at squared distance r2
  double gauss(double r2) const { return std::exp(-2.0 * r2 / (radius * radius)); }

  // the absorbed volumetric power (W/m^3) at squared distance r2 and depth d
  double q(double P, double r2, double d) const
  {
    const double pi = 3.14159265358979323846;
    return (1.0 - reflectance) * 2.0 * alpha * P / (pi * radius * radius) * gauss(r2) *
        std::exp(-alpha * d);
  }

  // the fraction of the beam's power falling on [x0,x1] x [y0,y1], the beam axis
  // at (bx, by): the Gaussian separates, each factor an erf difference
  double fraction(double x0, double x1, double y0, double y1, double bx, double by) const
  {
    const double s = std::sqrt(2.0) / radius;
    return 0.25 * (std::erf(s * (x1 - bx)) - std::erf(s * (x0 - bx))) *
        (std::erf(s * (y1 - by)) - std::erf(s * (y0 - by)));
  }
};

/* ----------------------------------------------------------------------
   scan path: consecutive segments in time, from the path's start time on.
     line  x0 y0 x1 y1 speed power   the beam moves from (x0,y0) to (x1,y1)
     dwell x y duration power        the beam stays at (x,y)
   power 0 moves the beam with the laser off.  After the last segment the
   laser is off (the beam stays at the end point).
------------------------------------------------------------------------- */

struct Segment {
  double x0, y0, x1, y1;
  double ux, uy;         // velocity (m/s)
  double duration;       // s
  double power;          // W
};

class ScanPath {
 public:
  // parse one line (without the comment); returns "" on success or the error
  std::string add_line(const std::vector<std::string> &w, const std::vector<double> &num)
  {
    Segment s{};
    if (w[0] == "line") {
      if (num.size() != 6) return "'line' needs x0 y0 x1 y1 speed power";
      const double dx = num[2] - num[0], dy = num[3] - num[1];
      const double len = std::sqrt(dx * dx + dy * dy);
      if (!(num[4] > 0.0)) return "speed must be > 0";
      if (!(len > 0.0)) return "a line needs distinct end points (use dwell to stay)";
      s = {num[0], num[1], num[2], num[3], dx / len * num[4], dy / len * num[4], len / num[4],
           num[5]};
    } else if (w[0] == "dwell") {
      if (num.size() != 4) return "'dwell' needs x y duration power";
      if (!(num[2] > 0.0)) return "duration must be > 0";
      s = {num[0], num[1], num[0], num[1], 0.0, 0.0, num[2], num[3]};
    } else {
      return "unknown segment '" + w[0] + "' (line or dwell)";
    }
    if (!(s.power >= 0.0)) return "power must be >= 0";
    seg.push_back(s);
    return "";
  }

  // the beam at time tau since the start of the path: position and power
  void at(double tau, double &x, double &y, double &power) const
  {
    power = 0.0;
    if (seg.empty()) return;
    if (tau < 0.0) {
      x = seg[0].x0, y = seg[0].y0;
      return;
    }
    double t0 = 0.0;
    for (const Segment &s : seg) {
      if (tau < t0 + s.duration) {
        // x0 + u (tau - t0): along an axis u is the speed itself, so a path
        // reproduces the variable x0 + v*(time - t0) bit for bit
        const double dt = tau - t0;
        x = s.x0 + s.ux * dt;
        y = s.y0 + s.uy * dt;
        power = s.power;
        return;
      }
      t0 += s.duration;
    }
    x = seg.back().x1, y = seg.back().y1;
  }

  double duration() const
  {
    double t = 0.0;
    for (const Segment &s : seg) t += s.duration;
    return t;
  }

  std::vector<Segment> seg;
};

}    // namespace SLM

#endif
