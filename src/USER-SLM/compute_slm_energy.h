/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: compute slm/energy, the energy balance of the material (SPEC
   3.5; see doc/compute_slm_energy.md).
------------------------------------------------------------------------- */

#ifndef LMP_COMPUTE_SLM_ENERGY_H
#define LMP_COMPUTE_SLM_ENERGY_H

#include "compute.h"

#include <vector>

namespace LAMMPS_NS {

class ComputeSLMEnergy : public Compute {
 public:
  enum { DH = 0, LASER, LOSS, BOUNDARY, KINETIC, RESIDUAL, RELATIVE, LOST, LOST_KINETIC, NVEC };
  ComputeSLMEnergy(class LAMMPS *, int, char **);
  ~ComputeSLMEnergy() override;
  void init() override;
  void compute_vector() override;

 private:
  class FixSLM *hub;
  std::vector<class FixSLMSource *> lasers, losses;
  std::vector<class Fix *> dirichlet;
};

}    // namespace LAMMPS_NS

#endif
