/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/conduction (see doc/pair_slm_conduction.md)
------------------------------------------------------------------------- */

#include "pair_slm_conduction.h"

#include "atom.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

PairSLMConduction::PairSLMConduction(LAMMPS *lmp) : Pair(lmp), hub(nullptr), cut_user(nullptr)
{
  restartinfo = 0;
  single_enable = 0;
}

PairSLMConduction::~PairSLMConduction()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(cut_user);
  }
}

void PairSLMConduction::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(cut_user, n, n, "pair:cut_user");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      cut_user[i][j] = 0.0;
    }
}

void PairSLMConduction::settings(int narg, char **arg)
{
  if (narg != 0)
    error->all(FLERR, "Pair style slm/conduction takes no arguments, got '{}'", arg[0]);
}

/* ----------------------------------------------------------------------
   pair_coeff * * [cutoff] ; the cutoff, if given, must equal 2h of fix slm
------------------------------------------------------------------------- */

void PairSLMConduction::coeff(int narg, char **arg)
{
  if (narg != 2 && narg != 3)
    error->all(FLERR, "Pair_coeff slm/conduction: expected 'pair_coeff * * [cutoff]'");
  if (!allocated) allocate();
  // the kernel and the materials are global, so every material type conducts
  if (strcmp(arg[0], "*") != 0 || strcmp(arg[1], "*") != 0)
    error->all(FLERR, "Pair_coeff slm/conduction: only 'pair_coeff * *' is supported "
               "(conductivities come from the materials of fix slm), got '{} {}'", arg[0], arg[1]);
  const int ilo = 1, ihi = atom->ntypes, jlo = 1, jhi = atom->ntypes;
  double cut = 0.0;
  if (narg == 3) {
    if (!utils::is_double(arg[2]))
      error->all(FLERR, "Pair_coeff slm/conduction: cutoff expects a number, got '{}'", arg[2]);
    cut = std::stod(arg[2]);
    if (!(cut > 0.0))
      error->all(FLERR, "Pair_coeff slm/conduction: cutoff {} must be > 0", arg[2]);
  }
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      setflag[i][j] = 1;
      cut_user[i][j] = cut;
    }
}

void PairSLMConduction::init_style()
{
  hub = FixSLM::find(lmp, "Pair style slm/conduction");
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (!setflag[i][j]) continue;
      const double support = hub->kernel.support();
      if (cut_user[i][j] > 0.0 && std::fabs(cut_user[i][j] - support) > 1e-12 * support)
        error->all(FLERR, "Pair_coeff slm/conduction {} {}: cutoff {} does not match the kernel "
                   "support 2h = {} of fix slm", i, j, cut_user[i][j], support);
    }
  neighbor->add_request(this);
}

double PairSLMConduction::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "Pair style slm/conduction: pair_coeff {} {} is not set", i, j);
  return hub->kernel.support();
}

/* ----------------------------------------------------------------------
   dH_i/dt += sum_j m_j/(rho_i rho_j) 4 chi_i chi_j/(chi_i+chi_j) (T_i-T_j) F_ij
   F_ij = r dW/dr / (r^2 + eta^2), eta = 0.1 h
------------------------------------------------------------------------- */

void PairSLMConduction::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  hub->ensure_ghosts();

  const double *tk = hub->tk[0];    // rows are contiguous: index by 4*i
  const double *xx = atom->x[0];
  double *dHdt = hub->dHdt;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;    // a local copy: no aliasing with dHdt
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // per pair: g = 4 chi_i chi_j (T_i - T_j) r W'(r) / ((chi_i + chi_j)(r^2 + eta^2)),
  // dH_i += g V_j / rho_i and dH_j -= g V_i / rho_j (V = m/rho): one division per pair
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *ti = tk + FixSLM::NTK * i;
    const double ki = ti[FixSLM::TK_K];
    if (ki == 0.0) continue;
    const double Ti = ti[FixSLM::TK_T];
    const double Vi = ti[FixSLM::TK_VOL];
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double acc = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double *tj = tk + FixSLM::NTK * j;
      const double kj = tj[FixSLM::TK_K];    // 0 without material: g = 0
      const double r = std::sqrt(rsq);
      const double g = 4.0 * ki * kj * (Ti - tj[FixSLM::TK_T]) * r * kern.dwdr(r) /
          ((ki + kj) * (rsq + eta2));
      acc += g * tj[FixSLM::TK_VOL];
      if (newton_pair || j < nlocal) dHdt[j] -= g * Vi * tj[FixSLM::TK_IRHO];
    }
    dHdt[i] += acc * ti[FixSLM::TK_IRHO];
  }
}
