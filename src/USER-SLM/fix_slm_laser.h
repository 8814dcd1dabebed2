/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: fix slm/laser, the Gaussian Beer-Lambert laser of SPEC 1 and
   2.5, moving with a scan velocity, along a scan path, or driven by
   variables (see doc/fix_slm_laser.md).
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_LASER_H
#define LMP_FIX_SLM_LASER_H

#include "fix_slm_source.h"
#include "slm_laser.h"
#include "slm_value.h"

#include <vector>

namespace LAMMPS_NS {

class FixSLMLaser : public FixSLMSource {
 public:
  FixSLMLaser(class LAMMPS *, int, char **);
  void init() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 protected:
  void compute_power() override;

 private:
  SLM::Beam beam;
  SLM::PerAtomValue pvalue, xvalue, yvalue;    // power, beam position
  double vx, vy;                 // scan velocity (m/s)
  double tstart, tstop;          // the laser is on for tstart <= t < tstop
  int use_path;
  SLM::ScanPath path;
  int depth_surface;             // 1: from the top of the material under the beam
  double zplane;                 // depth plane (depth_surface = 0)
  int exact;                     // 1: rescale to the absorbed power (SPEC 2.5)
  double cell;                   // column width of the footprint grid (m)
  // the last evaluation
  double bx, by, pbeam, footprint;
  std::vector<double> colmax;    // per column: top of the material (-inf: empty)
  // the window's bounds in x and y where the box is shrink-wrapped: the box of
  // the first run, kept in the restart file (the box itself moves at every
  // reneighboring, and write_restart resets it)
  double clip[4];
  int have_clip;
  int warned_miss;               // this run has warned of a beam that heats nothing

  void warn_miss();

  void read_path(const char *file);
  void beam_at(double t);
};

}    // namespace LAMMPS_NS

#endif
