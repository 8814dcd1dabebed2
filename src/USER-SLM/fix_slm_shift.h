/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: fix slm/shift, particle shifting of the liquid (Lind et al.
   2012; Sun et al. 2017, delta+-SPH) with the free-surface projection, to
   keep the particle distribution regular in fast melt flow
   (see doc/fix_slm_shift.md).
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_SHIFT_H
#define LMP_FIX_SLM_SHIFT_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixSLMShift : public Fix {
 public:
  FixSLMShift(class LAMMPS *, int, char **);
  ~FixSLMShift() override;
  int setmask() override;
  void init() override;
  void init_list(int, class NeighList *) override;
  void post_integrate() override;
  void end_of_step() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

 private:
  class FixSLM *hub;
  class NeighList *list;
  double coef;       // A: shift = A h |v| dt (gradient sum)
  double tensile;    // R of the anti-clustering term R (W/W(dp))^4
  double cap;        // largest shift per step, in particle spacings
  double csurf;      // colour below which a particle is on a free surface
  int speed_max;     // 1: the largest liquid speed (Sun et al.), 0: the particle's own
  double **dr;       // per-atom shift found at the end of the last step
  int registered;    // atom callbacks added
  // per-atom sums, owned + ghost: the gradient sum (3), the smallest colour
  // over the atom and its neighbours
  enum { NG = 4 };
  double *g;         // NG per atom
  // per-atom rows, owned + ghost, 64-byte aligned: what a pair reads of j
  // (R_IW: 1/W(dp) for the particles that move, else 0; R_DP: their dp)
  enum { R_X = 0, R_Y, R_Z, R_V, R_IW, R_C, R_DP, NR = 8 };
  double *rowmem;    // the allocation behind row
  double *row;
  double *colour;    // per atom colour C, owned + ghost
  int nmax;
  int nrev;          // values per atom in the reverse exchange: NG, or 1 (the min)
  std::vector<unsigned char> flags;    // surface_min: material, near the surface
  void gradient_sums();
  void surface_min();
  double last_max;    // largest shift of the last step (m)
  bigint last_count;  // liquid particles shifted in the last step
  bigint last_capped; // of which limited by the cap
};

}    // namespace LAMMPS_NS

#endif
