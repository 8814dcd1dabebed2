/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: common base of the slm/... pair styles.  They take no style
   arguments, accept only 'pair_coeff * * [cutoff]' (the kernel and the
   materials are global, owned by fix slm) and use the kernel support 2h.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SLM_H
#define LMP_PAIR_SLM_H

#include "pair.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairSLM : public Pair {
 public:
  PairSLM(class LAMMPS *, const char *name);
  ~PairSLM() override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;

 protected:
  std::string name;         // style name for messages
  class FixSLM *hub;
  double cut_user;          // cutoff given to pair_coeff (0: none), checked against 2h
  // per material type, for styles that place particles below a free surface by
  // their colour: the colours of a flat lattice surface by layer, and the lattice
  // spacing (m/rho0)^(1/dim); filled by flat_surface_tables() in init_style
  std::vector<std::vector<double>> ctab;
  std::vector<double> dxt;
  void allocate();
  void flat_surface_tables();
};

}    // namespace LAMMPS_NS

#endif
