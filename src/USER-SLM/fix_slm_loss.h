/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: fix slm/loss, convection and radiation through the free
   surface (SPEC 1, 2.5; see doc/fix_slm_loss.md).
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_LOSS_H
#define LMP_FIX_SLM_LOSS_H

#include "fix_slm_source.h"

namespace LAMMPS_NS {

class FixSLMLoss : public FixSLMSource {
 public:
  FixSLMLoss(class LAMMPS *, int, char **);
  void init() override;
  double compute_scalar() override;
  double compute_vector(int) override;

 protected:
  void compute_power() override;

 private:
  double hconv;      // convection coefficient alpha_C (W/(m^2 K))
  double emiss;      // emissivity
  double tamb;       // ambient temperature T_inf (K)
};

}    // namespace LAMMPS_NS

#endif
