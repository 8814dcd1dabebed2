/* ----------------------------------------------------------------------
   USER-SLM: common part of fix slm/laser and fix slm/loss
------------------------------------------------------------------------- */

#include "fix_slm_source.h"

#include "slm_restart.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_slm.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSLMSource::FixSLMSource(LAMMPS *lmp, int narg, char **arg, const char *style) :
    Fix(lmp, narg, arg), ctx(std::string("Fix ") + style), hub(nullptr), qe(nullptr),
    power(0.0), etotal(0.0), registered(0)
{
  scalar_flag = 1;
  vector_flag = 1;
  global_freq = 1;
  extscalar = 1;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  nevery = 1;
}

// called at the end of the derived constructor: a constructor that stops with
// an error must not leave callbacks behind (the destructor would fail on them)
void FixSLMSource::register_arrays()
{
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
  registered = 1;
}

FixSLMSource::~FixSLMSource()
{
  if (registered) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(qe);
}

int FixSLMSource::setmask()
{
  return INITIAL_INTEGRATE | POST_FORCE;
}

void FixSLMSource::init()
{
  hub = FixSLM::find(lmp, ctx.c_str());
  hub->check_subgroup(this, ctx);
}

void FixSLMSource::setup(int vflag)
{
  post_force(vflag);
}

/* ----------------------------------------------------------------------
   the hub's initial_integrate has just applied H += dt dH/dt with the
   q_i of the last evaluation: account for them with the same dt
------------------------------------------------------------------------- */

void FixSLMSource::initial_integrate(int)
{
  const double dt = update->dt;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) qe[i][1] += dt * qe[i][0];
  etotal += dt * power;
}

void FixSLMSource::post_force(int)
{
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) qe[i][0] = 0.0;
  compute_power();
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *mass = atom->mass;
  double local = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || qe[i][0] == 0.0) continue;
    hub->dHdt[i] += qe[i][0] / mass[type[i]];
    local += qe[i][0];
  }
  MPI_Allreduce(&local, &power, 1, MPI_DOUBLE, MPI_SUM, world);
}

// the time of the current state (as the thermo keyword and variables see it)
double FixSLMSource::current_time() const
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

/* ---------------------------------------------------------------------- */

void FixSLMSource::grow_arrays(int nmax)
{
  memory->grow(qe, nmax, 2, "slm/source:qe");
  array_atom = qe;
}

void FixSLMSource::copy_arrays(int i, int j, int)
{
  qe[j][0] = qe[i][0];
  qe[j][1] = qe[i][1];
}

void FixSLMSource::set_arrays(int i)
{
  qe[i][0] = qe[i][1] = 0.0;
}

int FixSLMSource::pack_exchange(int i, double *buf)
{
  buf[0] = qe[i][0];
  buf[1] = qe[i][1];
  return 2;
}

int FixSLMSource::unpack_exchange(int nlocal, double *buf)
{
  qe[nlocal][0] = buf[0];
  qe[nlocal][1] = buf[1];
  return 2;
}

int FixSLMSource::pack_restart(int i, double *buf)
{
  buf[0] = 3;
  buf[1] = qe[i][0];
  buf[2] = qe[i][1];
  return 3;
}

void FixSLMSource::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  const int m = SLM::extra_start(extra, nlocal, nth);
  qe[nlocal][0] = extra[nlocal][m];
  qe[nlocal][1] = extra[nlocal][m + 1];
}

int FixSLMSource::size_restart(int)
{
  return 3;
}

int FixSLMSource::maxsize_restart()
{
  return 3;
}

void FixSLMSource::write_restart(FILE *fp)
{
  SLM::write_doubles(lmp, fp, &etotal, 1);
}

void FixSLMSource::restart(char *buf)
{
  etotal = reinterpret_cast<double *>(buf)[0];
}

double FixSLMSource::memory_usage()
{
  return static_cast<double>(atom->nmax) * 2 * sizeof(double);
}
