/* ----------------------------------------------------------------------
   USER-SLM: common base of the slm/... pair styles
------------------------------------------------------------------------- */

#include "pair_slm.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "fix_slm.h"
#include "memory.h"
#include "neighbor.h"
#include "slm_args.h"
#include "slm_surface.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

PairSLM::PairSLM(LAMMPS *lmp, const char *style_name) :
    Pair(lmp), name(style_name), hub(nullptr), cut_user(0.0)
{
  restartinfo = 0;
  single_enable = 0;
}

PairSLM::~PairSLM()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairSLM::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
}

void PairSLM::settings(int narg, char **arg)
{
  if (narg != 0) error->all(FLERR, "Pair style {} takes no arguments, got '{}'", name, arg[0]);
}

/* ----------------------------------------------------------------------
   pair_coeff * * [cutoff] ; the cutoff, if given, must equal 2h of fix slm
------------------------------------------------------------------------- */

void PairSLM::coeff(int narg, char **arg)
{
  if (narg != 2 && narg != 3)
    error->all(FLERR, "Pair_coeff {}: expected 'pair_coeff * * [cutoff]'", name);
  if (!allocated) allocate();
  // the kernel and the materials are global, so every material type interacts
  if (strcmp(arg[0], "*") != 0 || strcmp(arg[1], "*") != 0)
    error->all(FLERR, "Pair_coeff {}: only 'pair_coeff * *' is supported (properties come "
               "from the materials of fix slm), got '{} {}'", name, arg[0], arg[1]);
  cut_user = 0.0;
  if (narg == 3) {
    if (!utils::is_double(arg[2]))
      error->all(FLERR, "Pair_coeff {}: cutoff expects a number, got '{}'", name, arg[2]);
    if (!SLM::to_double(arg[2], cut_user))
      error->all(FLERR, "Pair_coeff {}: cutoff {} is out of range", name, arg[2]);
    if (!(cut_user > 0.0))
      error->all(FLERR, "Pair_coeff {}: cutoff {} must be > 0", name, arg[2]);
  }
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

void PairSLM::init_style()
{
  hub = FixSLM::find(lmp, fmt::format("Pair style {}", name).c_str());
  const double support = hub->kernel.support();
  if (cut_user > 0.0 && std::fabs(cut_user - support) > 1e-12 * support)
    error->all(FLERR, "Pair_coeff {}: cutoff {} does not match the kernel support 2h = {} of "
               "fix slm", name, cut_user, support);
  neighbor->add_request(this);
}

double PairSLM::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "Pair style {}: pair_coeff * * is not set", name);
  return hub->kernel.support();
}

/* ----------------------------------------------------------------------
   per material type: lattice spacing and the colours of a flat surface
------------------------------------------------------------------------- */

void PairSLM::flat_surface_tables()
{
  const int dim = domain->dimension;
  ctab.assign(atom->ntypes + 1, std::vector<double>());
  dxt.assign(atom->ntypes + 1, 0.0);
  for (int t = 1; t <= atom->ntypes; t++) {
    if (!hub->has_material(t)) continue;
    dxt[t] = std::pow(atom->mass[t] / hub->material(t).rho0, 1.0 / dim);
    ctab[t] = SLM::flat_colours(hub->kernel, dxt[t], dim);
  }
}
