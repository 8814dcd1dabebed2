/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: pair style slm/conduction, Cleary-Monaghan heat conduction
   with the harmonic mean of temperature-dependent conductivities
   (SPEC 2.5).  Adds to the enthalpy rate owned by fix slm.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_CONDUCTION_H
#define LMP_PAIR_SLM_CONDUCTION_H

#include "pair_slm.h"

namespace LAMMPS_NS {

class PairSLMConduction : public PairSLM {
 public:
  PairSLMConduction(class LAMMPS *lmp) : PairSLM(lmp, "slm/conduction") {}
  void compute(int, int) override;
};

}    // namespace LAMMPS_NS

#endif
