/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: pair style slm/flow, weakly compressible SPH for the melt
   (SPEC 2.1, 2.2, 2.5): continuity, pressure P = c^2 (rho - rho0(T)),
   Morris viscosity and its dissipation into the enthalpy.  Solid particles
   are fixed walls with the boundary condition of Adami, Hu & Adams (2012):
   their pressure is extrapolated from the liquid (with the body force) and
   their velocity mirrors the liquid's for no-slip; solid-solid pairs are
   skipped.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_FLOW_H
#define LMP_PAIR_SLM_FLOW_H

#include "pair_slm.h"

namespace LAMMPS_NS {

class PairSLMFlow : public PairSLM {
 public:
  PairSLMFlow(class LAMMPS *);
  ~PairSLMFlow() override;
  void settings(int, char **) override;
  void init_style() override;
  void compute(int, int) override;
  double memory_usage() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;

  // per-atom data of the pair loop, owned + ghost, one row per atom;
  // VV: velocity in the viscous term (vest for liquid, the wall's mirror for solid)
  // EPS: P/c^2 (density excess over rho0(T)), C: sound speed
  enum { PA_VOL = 0, PA_P, PA_MU, PA_RHO, PA_LIQ, PA_IMASS, PA_VVX, PA_VVY, PA_VVZ, PA_EPS, PA_C,
         NPA };
  // wall sums: sum W, sum P W, sum rho (g.r_wf) W, sum v W (3)
  enum { WS_W = 0, WS_PW, WS_GW, WS_VX, WS_VY, WS_VZ, NWS };

 protected:
  double **pa, **ws;
  double delta;    // density diffusion coefficient (0: off)
  int nmax;
  void body_force(double *g);
  void wall_state();
};

}    // namespace LAMMPS_NS

#endif
