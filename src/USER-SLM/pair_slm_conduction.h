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
#include "slm_kernel.h"
#include "slm_rows.h"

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
  // the smoothing length of the exchange (keyword h, else fix slm's): the stiffness
  // that fix slm/dt's thermal limit follows
  double exchange_h() const { return kcond.h; }

  // per-atom rows, owned + ghost, 64-byte aligned: the first cache line holds
  // all a pair reads of j, the second the sums it adds to j (colour C, grad C,
  // fix slm/shift's tensile sum when it asks for it, dH/dt); the colour part
  // is published to the other styles (FixSLM::colour)
  enum { R_X = 0, R_Y, R_Z, R_T, R_K, R_V, R_IRHO,
         R_C = 8, R_GX, R_GY, R_GZ, R_TX, R_TY, R_TZ, R_DH, NROW };
  // the surface geometry (forward): depth below the free surface (-1: deeper
  // than the images reach) and outward unit normal
  enum { SG_S = 0, SG_NX, SG_NY, SG_NZ, NSG };

 protected:
  int image;                                  // mirror images at free surfaces
  double hcond;             // keyword h: the conduction kernel's smoothing length (0: fix slm's)
  int narrow;               // hcond < h of fix slm: conduction on a kernel of its own
  SLM::CubicSpline kcond;   // the kernel of the exchange (fix slm's unless narrow)
  double *rowmem, *row;    // row: NROW per owned + ghost atom, aligned in rowmem
  double *sg;              // NSG per owned + ghost atom
  std::vector<unsigned char> near;    // per owned + ghost atom: sg depth >= 0
  int ncs;                 // colour sums per atom in the reverse exchange
  int nmax;
  enum { NSCR = 9, NIMG = 14 };
  SLM::RowScratch scratch;    // NSCR columns of a neighbour row (eval), NIMG (images)
  void images();
  void loop(int tens);    // the eval variant for the step
  template <int IMAGE, int TENSILE, int NARROW> SLM_INLINE void eval();
};

}    // namespace LAMMPS_NS

#endif
