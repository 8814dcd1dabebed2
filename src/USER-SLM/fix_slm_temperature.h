/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: fix slm/temperature, a Dirichlet temperature on a group
   (number, equal- or atom-style variable), reporting the heat it injects.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_TEMPERATURE_H
#define LMP_FIX_SLM_TEMPERATURE_H

#include "fix.h"
#include "slm_value.h"

namespace LAMMPS_NS {

class FixSLMTemperature : public Fix {
 public:
  FixSLMTemperature(class LAMMPS *, int, char **);
  ~FixSLMTemperature() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void initial_integrate(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  class FixSLM *hub;
  SLM::PerAtomValue target;
  double *tbuf;
  int nmax;
  double power;     // heat flow into the material over the last step (W)
  double energy;    // accumulated heat (J) since the fix was defined
  double apply();   // impose the target; returns the enthalpy added (J), all ranks
};

}    // namespace LAMMPS_NS

#endif
