/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: common part of the heat sources and sinks (fix slm/laser,
   fix slm/loss).  A source computes the power q_i (W) of every owned atom of
   its group after the forces (post_force), adds q_i/m_i to the hub's
   enthalpy rate, and accounts the energy when the hub applies that rate in
   the next step (initial_integrate), with the same dt: so the reported
   energy is exactly what entered the enthalpy.  Per-atom array, 2 columns:
   q_i (W) and the energy the atom received so far (J); both move with the
   atom and the energy is in the restart file, as is the global total.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SLM_SOURCE_H
#define LMP_FIX_SLM_SOURCE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSLMSource : public Fix {
 public:
  FixSLMSource(class LAMMPS *, int, char **, const char *style);
  ~FixSLMSource() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void post_force(int) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

  // the energy (J) this source put into the material so far (all ranks)
  double energy() const { return etotal; }

 protected:
  std::string ctx;        // "Fix slm/laser" etc. for messages
  class FixSLM *hub;
  double **qe;            // per atom: power (W), accumulated energy (J)
  double power;           // total of q_i at the last evaluation (W, all ranks)
  double etotal;          // accumulated energy (J)
  int registered;         // per-atom arrays registered with Atom
  void register_arrays();

  // fill qe[i][0] (W) for owned atoms of the group (zero elsewhere)
  virtual void compute_power() = 0;
  double current_time() const;
};

}    // namespace LAMMPS_NS

#endif
