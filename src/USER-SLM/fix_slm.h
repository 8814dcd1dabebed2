/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: hub fix "slm".  Owns the materials, the per-atom thermal state
   (specific enthalpy H, temperature T, liquid fraction, phase), its
   communication, exchange and restart, and the explicit enthalpy update.
   Satellite styles (pair slm/conduction, fix slm/temperature, ...) find it
   with FixSLM::find() and read or write its arrays.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_H
#define LMP_FIX_SLM_H

#include "atom.h"
#include "fix.h"
#include "slm_kernel.h"
#include "slm_material.h"
#include "slm_value.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixSLM : public Fix {
 public:
  // columns of the per-atom array (also f_ID[1..13] in dumps, 1-based);
  // RHOE: the density predicted at the force evaluation (see initial_integrate).
  // The first NTHERM columns are the state (communicated, exchanged, restarted);
  // the surface columns are written by pair slm/surface at every force
  // evaluation (0 without it): colour C, unit normal n, curvature kappa,
  // surface flag R (1: C < threshold) and the surface delta; PEAK: the largest
  // liquid fraction of every step since the fix was defined (exchanged and
  // restarted, not communicated: what has melted, without a dump every step)
  enum { COL_H = 0, COL_T, COL_FL, COL_PHASE, COL_RHOE, NTHERM = COL_RHOE + 1,
         COL_C = NTHERM, COL_NX, COL_NY, COL_NZ, COL_KAPPA, COL_SURF, COL_DELTA, COL_PEAK,
         NCOL };

  FixSLM(class LAMMPS *, int, char **);
  ~FixSLM() override;
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void post_run() override;
  void pre_force(int) override;
  void setup_pre_reverse(int, int) override;
  void pre_reverse(int, int) override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void reset_dt() override {}

  double compute_scalar() override;
  double compute_vector(int) override;
  int modify_param(int, char **) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // --- interface for satellite styles ---
  static FixSLM *find(class LAMMPS *, const char *who);
  static void check_types(class LAMMPS *, const std::string &ctx, const char *arg);
  void check_subgroup(class Fix *f, const std::string &ctx);    // f's atoms all in the hub's group
  void ensure_ghosts();    // forward T (and derived chi) to ghosts if stale
  void set_temperature(int i, double T);
  void set_enthalpy(int i, double H);
  const SLM::Material &material(int itype) const { return mat[itype]; }
  bool has_material(int itype) const { return mat[itype].law != SLM::LAW_NONE; }
  // the total enthalpy (J) of the group now, and the reference it is balanced
  // against (compute slm/energy): the enthalpy at the first run's setup plus
  // every change made between runs (new atoms, fix_modify temperature)
  // the volume m/rho_e of owned atom i at this force evaluation (rho_e: the
  // density the forces use, the same after a restart as in the step)
  double volume(int i) const { return atom->mass[atom->type[i]] / state[i][COL_RHOE]; }
  double total_enthalpy() { return compute_vector(0); }
  double energy_reference() const { return e_ref; }
  // what the atoms of the group lost through a fixed (f) box face carried out,
  // summed over all ranks since the fix was defined (LOST_*)
  enum { LOST_H = 0, LOST_KE, LOST_MASS, LOST_N, NLOST };
  double lost(int k) const { return lost_sum[k]; }

  double h;                   // smoothing length (kernel support 2h)
  SLM::CubicSpline kernel;
  double **state;             // per-atom H, T, f_L, phase, rho_e (COL_*)
  double *dHdt;               // per-atom enthalpy rate (J/(kg s)), owned + ghost
  // per-atom conduction data, owned + ghost, refreshed by ensure_ghosts():
  // T, chi(T), volume m/rho, 1/rho (one row per atom for the pair loop)
  enum { TK_T = 0, TK_K, TK_VOL, TK_IRHO, NTK };
  double **tk;
  double phase_threshold;
  // the colour sums of this force evaluation, published by the first pair style
  // that completes them (pair slm/conduction with surface images) for the others
  // (pair slm/surface): rows of colour_stride doubles, C then grad C, owned rows
  // complete; valid for pairs of colour_list only.  Cleared before each evaluation.
  enum { CR_C = 0, CR_GX, CR_GY, CR_GZ };    // the first columns of a colour row
  const double *colour = nullptr;
  int colour_stride = 0;
  class NeighList *colour_list = nullptr;
  // set by fix slm/shift: the colour rows also carry its anti-clustering sum
  // sum_j V_j W_ij^4 grad_i W_ij at colour_tensile (offset in the row), so that
  // its own pass need not repeat the kernel sums; -1 when the rows lack it
  int want_tensile = 0;
  int colour_tensile = -1;

 private:
  std::vector<SLM::Material> mat;    // indexed by atom type, 1..ntypes
  SLM::PerAtomValue tinit;           // initial temperature
  int ghosts_stale;
  double e_ref, e_last;    // enthalpy reference; total at the end of the last run
  double lost_sum[NLOST];    // see lost()
  double lost_setup_h;       // enthalpy of the atoms lost in this run's setup exchange
  double *tbuf;
  int nmax_tbuf;

  void parse_material(int, int, char **, int &);
  void update_derived(int i);
  void apply_initial_state();
  double book_lost();
  void check_materials();
};

}    // namespace LAMMPS_NS

#endif
