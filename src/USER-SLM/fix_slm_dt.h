/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: fix slm/dt, the adaptive time step of SPEC 2.7: the smallest
   of the acoustic, viscous, capillary, thermal, velocity and acceleration
   limits, recomputed every N steps, with the liquid's largest Mach number
   and density deviation (the weakly compressible model's validity); and,
   when asked, a heating limit: the largest temperature change per step.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_DT_H
#define LMP_FIX_SLM_DT_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSLMDt : public Fix {
 public:
  // HEATING: off unless keyword heating is given (its vector value comes last)
  enum { ACOUSTIC = 0, VISCOUS, CAPILLARY, THERMAL, VELOCITY, ACCELERATION, HEATING, NLIMIT };
  enum { MACH = 0, COMPRESSION, NCHECK };

  FixSLMDt(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  double compute_scalar() override;
  double compute_vector(int) override;

 private:
  class FixSLM *hub;
  double coef[NLIMIT];     // coef[HEATING]: the largest temperature change per step (K), 0: off
  double limit[NLIMIT];    // last computed limits (0: not active)
  double check[NCHECK];    // largest |v|/c_s and |rho/rho0(T) - 1| of the liquid
  int active;              // index of the smallest limit
  int held;                // group bits of fix slm/temperature (no heating limit there)
  double dtmin, dtmax;
  void reset();
};

}    // namespace LAMMPS_NS

#endif
