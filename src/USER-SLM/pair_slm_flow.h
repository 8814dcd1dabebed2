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
#include "slm_rows.h"

#include <vector>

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

  // per-atom rows of the pair loop, owned + ghost, 64-byte aligned so that a
  // pair reads one cache line of j (hot) and updates the next one (the sums);
  // V: volume m/rho_e, v: vest (0 for solids), P: pressure
  enum { R_X = 0, R_Y, R_Z, R_VOL, R_VX, R_VY, R_VZ, R_P,
         R_FX, R_FY, R_FZ, R_CONT, R_DISS, R_DIFF, NROW = 16 };
  // cold rows, only for walls, mixed materials or density diffusion;
  // W: velocity in the viscous term (vest for liquid, the wall's mirror for solid)
  // EPS: P/c^2 (density excess over rho0(T)), C: sound speed
  enum { Q_WX = 0, Q_WY, Q_WZ, Q_MU, Q_RHO, Q_LIQ, Q_EPS, Q_C, NQ = 8 };
  // wall sums: sum W, sum P W, sum rho (g.r_wf) W, sum v W (3)
  enum { WS_W = 0, WS_PW, WS_GW, WS_VX, WS_VY, WS_VZ, NWS };

 protected:
  double *rowmem, *coldmem;    // allocations behind the aligned row and cold
  double *row, *cold;
  std::vector<unsigned char> liq;    // per owned + ghost atom: cold Q_LIQ > 0.5
  double **ws;
  double delta;    // density diffusion coefficient (0: off)
  int wall_floor;  // 1: wall pressures below 0 are set to 0 (keyword wall_pressure)
  int wall_peak;   // 1: liquid-solid pairs inside 2h/3 use the peak W' (keyword wall_gradient)
  int nmax;
  double g[3];     // body force per unit mass, for walls and diffusion
  int onec;        // every material has the same sound speed c ...
  double inv_c2;   // ... and this is 1/c^2 (diffusion's hydrostatic term)
  enum { NSCR = 7 };
  SLM::RowScratch scratch;    // NSCR columns of a neighbour row (eval)
  void body_force(double *g);
  void wall_pass(int, int);
  void wall_state();
  void loop(int general, int diff, double mu);    // the eval variant for the step
  template <int GENERAL, int DIFF> SLM_INLINE void eval(double mu);
};

}    // namespace LAMMPS_NS

#endif
