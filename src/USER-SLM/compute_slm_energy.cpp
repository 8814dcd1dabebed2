/* ----------------------------------------------------------------------
   USER-SLM: compute slm/energy (see doc/compute_slm_energy.md)
------------------------------------------------------------------------- */

#include "compute_slm_energy.h"

#include "atom.h"
#include "error.h"
#include "fix_slm.h"
#include "fix_slm_source.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputeSLMEnergy::ComputeSLMEnergy(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), hub(nullptr)
{
  if (narg != 3)
    error->all(FLERR, "Compute slm/energy: expected 'compute ID group slm/energy', got {} "
               "extra argument(s)", narg - 3);
  vector_flag = 1;
  size_vector = NVEC;
  extvector = -1;
  extlist = new int[NVEC]{1, 1, 1, 1, 1, 1, 0, 1, 1};
  vector = new double[NVEC];
}

ComputeSLMEnergy::~ComputeSLMEnergy()
{
  delete[] vector;
}

void ComputeSLMEnergy::init()
{
  hub = FixSLM::find(lmp, "Compute slm/energy");
  if (igroup != hub->igroup)
    error->all(FLERR, "Compute slm/energy {}: group {} must be the group of fix slm {} ({}): "
               "the balance is that of all the material", id, group->names[igroup], hub->id,
               group->names[hub->igroup]);
  lasers.clear();
  losses.clear();
  dirichlet.clear();
  for (auto *f : modify->get_fix_by_style("^slm/laser$"))
    lasers.push_back(dynamic_cast<FixSLMSource *>(f));
  for (auto *f : modify->get_fix_by_style("^slm/loss$"))
    losses.push_back(dynamic_cast<FixSLMSource *>(f));
  dirichlet = modify->get_fix_by_style("^slm/temperature$");
}

/* ----------------------------------------------------------------------
   1 enthalpy change (J) since the reference of fix slm, 2 laser energy,
   3 energy lost through the surface (> 0 when heat leaves), 4 heat put in
   by Dirichlet temperatures, 5 kinetic energy, 6 residual 1 + 8 - (2 - 3 + 4),
   7 residual relative to the laser energy (0 without laser energy),
   8 enthalpy and 9 kinetic energy carried out of the box by lost atoms
   (booked by fix slm).
   Viscous dissipation turns kinetic energy into enthalpy, so a run with
   flow closes the balance to within the kinetic energy it produced.
------------------------------------------------------------------------- */

void ComputeSLMEnergy::compute_vector()
{
  invoked_vector = update->ntimestep;
  double ekin_local = 0.0;
  double **v = atom->v;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit)
      ekin_local += mass[type[i]] * (v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
  double ekin;
  MPI_Allreduce(&ekin_local, &ekin, 1, MPI_DOUBLE, MPI_SUM, world);

  const double dh = hub->total_enthalpy() - hub->energy_reference();
  double laser = 0.0, loss = 0.0, boundary = 0.0;
  for (auto *f : lasers) laser += f->energy();
  for (auto *f : losses) loss -= f->energy();
  for (auto *f : dirichlet) boundary += f->compute_vector(1);
  vector[DH] = dh;
  vector[LASER] = laser;
  vector[LOSS] = loss;
  vector[BOUNDARY] = boundary;
  vector[KINETIC] = 0.5 * force->mvv2e * ekin;
  vector[LOST] = hub->lost(FixSLM::LOST_H);
  vector[LOST_KINETIC] = hub->lost(FixSLM::LOST_KE);
  vector[RESIDUAL] = dh + vector[LOST] - (laser - loss + boundary);
  vector[RELATIVE] = laser != 0.0 ? vector[RESIDUAL] / laser : 0.0;
}
