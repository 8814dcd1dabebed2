/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/conduction (see doc/pair_slm_conduction.md)
------------------------------------------------------------------------- */

#include "pair_slm_conduction.h"

#include "atom.h"
#include "fix_slm.h"
#include "force.h"
#include "neigh_list.h"

#include <cmath>

using namespace LAMMPS_NS;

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
