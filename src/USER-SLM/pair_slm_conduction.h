/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: pair style slm/conduction, Cleary-Monaghan heat conduction
   with the harmonic mean of temperature-dependent conductivities
   (SPEC 2.5).  Adds to the enthalpy rate owned by fix slm.  At free
   surfaces it adds, by default, the pairs' mirror images (an adiabatic
   surface by the method of images), which the kernel cut by the surface
   otherwise lacks.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_CONDUCTION_H
#define LMP_PAIR_SLM_CONDUCTION_H

#include "pair_slm.h"

#include <vector>

namespace LAMMPS_NS {

class PairSLMConduction : public PairSLM {
 public:
  PairSLMConduction(class LAMMPS *);
  ~PairSLMConduction() override;
  void settings(int, char **) override;
  void init_style() override;
  void compute(int, int) override;
  double memory_usage() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;

  // colour sums (reverse) and the surface geometry (forward): depth below the
  // free surface (-1: deeper than the images reach) and outward unit normal
  enum { CS_C = 0, CS_GX, CS_GY, CS_GZ, NCS };
  enum { SG_S = 0, SG_NX, SG_NY, SG_NZ, NSG };

 protected:
  int image;                                  // mirror images at free surfaces
  double *cs, *sg;    // rows of NCS and NSG per owned + ghost atom
  int nmax;
  void images();
  template <int IMAGE> void eval();
};

}    // namespace LAMMPS_NS

#endif
