/* ----------------------------------------------------------------------
   USER-SLM: fix slm/temperature (see doc/fix_slm_temperature.md)
------------------------------------------------------------------------- */

#include "fix_slm_temperature.h"

#include "slm_restart.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_slm.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSLMTemperature::FixSLMTemperature(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), hub(nullptr), tbuf(nullptr), nmax(0), power(0.0), energy(0.0)
{
  if (narg != 4)
    error->all(FLERR, "Fix slm/temperature: expected 'fix ID group slm/temperature T|v_name', "
               "got {} arguments", narg - 3);
  target.parse(lmp, "Fix slm/temperature", arg[3]);
  if (target.kind == SLM::PerAtomValue::CONSTANT && target.value <= 0.0)
    error->all(FLERR, "Fix slm/temperature: temperature {} must be > 0 K", arg[3]);

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extscalar = 1;
  extvector = 1;
  restart_global = 1;
  nevery = 1;
}

FixSLMTemperature::~FixSLMTemperature()
{
  memory->destroy(tbuf);
}

// after the hub's enthalpy update of initial_integrate, before the forces
int FixSLMTemperature::setmask()
{
  return PRE_FORCE | INITIAL_INTEGRATE;
}

void FixSLMTemperature::init()
{
  hub = FixSLM::find(lmp, "Fix slm/temperature");
  target.init(lmp, "Fix slm/temperature");
  // the hub must come first: it initialises the state we overwrite in setup
  const auto &fixes = modify->get_fix_list();
  int ihub = -1, ime = -1;
  for (int i = 0; i < (int) fixes.size(); i++) {
    if (fixes[i] == hub) ihub = i;
    if (fixes[i] == this) ime = i;
  }
  if (ime < ihub) error->all(FLERR, "Fix slm/temperature {} must be defined after fix slm {}", id, hub->id);
  hub->check_subgroup(this, "Fix slm/temperature");
}

/* ----------------------------------------------------------------------
   the initial imposition is part of the initial condition: not counted
------------------------------------------------------------------------- */

void FixSLMTemperature::setup_pre_force(int)
{
  apply();
  power = 0.0;
}

void FixSLMTemperature::initial_integrate(int)
{
  const double dE = apply();
  energy += dE;
  power = dE / update->dt;
}

double FixSLMTemperature::apply()
{
  if (nmax < atom->nmax) {
    nmax = atom->nmax;
    memory->destroy(tbuf);
    memory->create(tbuf, nmax, "slm/temperature:tbuf");
  }
  target.evaluate(lmp, tbuf);
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *mass = atom->mass;
  double local = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double T = tbuf[i];
    if (!(T > 0.0) || !std::isfinite(T))
      error->one(FLERR, "Fix slm/temperature {}: {} gives temperature {} for atom {}", id,
                 target.text, T, atom->tag[i]);
    const double Hold = hub->state[i][FixSLM::COL_H];
    hub->set_temperature(i, T);
    if (!std::isnan(Hold)) local += mass[type[i]] * (hub->state[i][FixSLM::COL_H] - Hold);
  }
  double dE;
  MPI_Allreduce(&local, &dE, 1, MPI_DOUBLE, MPI_SUM, world);
  return dE;
}

double FixSLMTemperature::compute_scalar()
{
  return power;
}

double FixSLMTemperature::compute_vector(int n)
{
  return n == 0 ? power : energy;
}

void FixSLMTemperature::write_restart(FILE *fp)
{
  SLM::write_doubles(lmp, fp, &energy, 1);
}

void FixSLMTemperature::restart(char *buf)
{
  energy = reinterpret_cast<double *>(buf)[0];
}
