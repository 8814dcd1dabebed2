/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: pair style slm/surface (SPEC 2.3, 2.4): colour function over
   all material particles, surface flag, unit normal, Morris (2000)
   curvature from reliable normals, and the continuum surface force with
   the Marangoni term on liquid surface particles.  The per-atom results
   go to the surface columns of fix slm (dumps, Python, fix slm/loss).
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_SURFACE_H
#define LMP_PAIR_SLM_SURFACE_H

#include "pair_slm.h"
#include "slm_rows.h"

#include <vector>

namespace LAMMPS_NS {

class PairSLMSurface : public PairSLM {
 public:
  PairSLMSurface(class LAMMPS *);
  ~PairSLMSurface() override;
  void settings(int, char **) override;
  void init_style() override;
  void compute(int, int) override;
  double memory_usage() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;

  // colour sums (pass 1) and surface sums (pass 2), owned + ghost
  // (CA_M*: the moment matrix M = -sum_j V_j W'/r r_ij r_ij of liquid surface
  // particles over all neighbours; CA_K*: the unit normal the curvature is taken of)
  enum { CA_C = 0, CA_GX, CA_GY, CA_GZ, CA_MXX, CA_MYY, CA_MZZ, CA_MXY, CA_MXZ, CA_MYZ, CA_KX,
         CA_KY, CA_KZ, NCA };
  enum { SB_KNUM = 0, SB_KDEN, SB_QNUM, SB_QDEN, SB_TX, SB_TY, SB_TZ, SB_UX, SB_UY, SB_UZ, NSB };
  // kappa and grad_s sigma of flagged particles (forward), and their Shepard sums
  // over the flagged neighbours (reverse): weight, kappa, grad_s sigma
  enum { SD_K = 0, SD_GX, SD_GY, SD_GZ, SD_AW, SD_AK, SD_AGX, SD_AGY, SD_AGZ, NSD };

 protected:
  double threshold;          // surface flag: C < threshold
  int balanced;              // delta 2 |grad C| on all near-surface particles (else plain CSF)
  int corrected;             // grad T on surface particles: 0 plain, 1 corrected (moment
                             // matrix), 2 surface (from the surface particles only)
  int tangent;               // curvature: tangential moment, moved to the surface (else Morris)
  int normal_corrected;      // curvature of the normal along M^-1 grad C (else grad C)
  double max_turn;           // largest turn of the corrected normal from grad C (rad)
  double min_radius;         // smallest radius of curvature, in lattice spacings
  int drops;                 // make the surface forces on every free drop sum to zero
  double **ca, **sb, **sd;
  // drops conserve: the surface force of each owned atom, the bodies of liquid
  // (union-find roots of owned + ghost atoms), their labels (the smallest tag of a
  // body, 0 if a solid particle supports it) and the labels received by comm
  std::vector<double> fsurf;
  std::vector<int> root;
  std::vector<double> dbody, dlab, drecv;
  std::vector<unsigned char> dkind;    // per atom: 0 no material, 1 solid, 2 liquid
  std::vector<char> lsf;    // liquid surface flag of owned + ghost atoms (passes 1b-3)
  std::vector<int> spairs;  // i, j of the pairs surface_pairs() runs over
  int pairs_kept = 0;       // spairs holds this evaluation's pairs
  int nmax, stage;
  // visit the pairs within the support with a liquid surface particle at one end
  // (both with material; coincident pairs only if asked): f(i, j, li, lj, Vi, Vj,
  // dx, dy, dz, rsq)
  template <class F> SLM_INLINE void surface_pairs(const char *ls, bool coincident, F &&f);
  void evaluate();    // the passes of compute()
  void conserve_drops();    // drops conserve: remove the mean surface force of free drops
};

}    // namespace LAMMPS_NS

#endif
