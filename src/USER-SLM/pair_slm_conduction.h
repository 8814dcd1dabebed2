/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: pair style slm/conduction, Cleary-Monaghan heat conduction
   with the harmonic mean of temperature-dependent conductivities
   (SPEC 2.5).  Adds to the enthalpy rate owned by fix slm.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_CONDUCTION_H
#define LMP_PAIR_SLM_CONDUCTION_H

#include "pair.h"

namespace LAMMPS_NS {

class PairSLMConduction : public Pair {
 public:
  PairSLMConduction(class LAMMPS *);
  ~PairSLMConduction() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;

 protected:
  class FixSLM *hub;
  double **cut_user;    // optional per-pair cutoff from pair_coeff, checked against 2h
  void allocate();
};

}    // namespace LAMMPS_NS

#endif
