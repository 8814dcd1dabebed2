/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/flow (see doc/pair_slm_flow.md)
------------------------------------------------------------------------- */

#include "pair_slm_flow.h"

#include "atom.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "comm.h"
#include "fix.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

PairSLMFlow::PairSLMFlow(LAMMPS *lmp) :
    PairSLM(lmp, "slm/flow"), pa(nullptr), ws(nullptr), delta(0.0), nmax(0)
{
  comm_forward = 5;
  comm_reverse = NWS;
}

PairSLMFlow::~PairSLMFlow()
{
  memory->destroy(pa);
  memory->destroy(ws);
}

/* ----------------------------------------------------------------------
   the body force per unit mass acting on the liquid: the sum over fix
   gravity instances (their "gvec"); enters the wall pressure extrapolation
------------------------------------------------------------------------- */

void PairSLMFlow::body_force(double *g)
{
  g[0] = g[1] = g[2] = 0.0;
  for (auto &ifix : modify->get_fix_by_style("^gravity")) {
    int dim = 0;
    auto gv = static_cast<double *>(ifix->extract("gvec", dim));
    if (gv)
      for (int d = 0; d < 3; d++) g[d] += gv[d];
  }
}

/* ----------------------------------------------------------------------
   pair_style slm/flow [delta VALUE]
------------------------------------------------------------------------- */

void PairSLMFlow::settings(int narg, char **arg)
{
  delta = 0.0;
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "delta") == 0) {
      if (iarg + 1 >= narg) error->all(FLERR, "Pair style slm/flow: keyword delta needs a value");
      if (!utils::is_double(arg[iarg + 1]))
        error->all(FLERR, "Pair style slm/flow: keyword delta expects a number, got '{}'",
                   arg[iarg + 1]);
      delta = std::stod(arg[iarg + 1]);
      if (delta < 0.0 || delta > 1.0)
        error->all(FLERR, "Pair style slm/flow: keyword delta value {} must be in [0,1]",
                   arg[iarg + 1]);
      iarg += 2;
    } else {
      error->all(FLERR, "Pair style slm/flow: unknown keyword '{}'", arg[iarg]);
    }
  }
}

void PairSLMFlow::init_style()
{
  PairSLM::init_style();
  for (int t = 1; t <= atom->ntypes; t++)
    if (hub->has_material(t) && !hub->material(t).flow)
      error->all(FLERR, "Pair style slm/flow: the material of type {} has no flow properties "
                 "(material keywords viscosity, sound_speed, beta, T_ref)", t);
}

/* ----------------------------------------------------------------------
   per pair, V = m/rho, grad W = W'(r)/r r_ij, F = r W'(r)/(r^2+eta^2):
     f_ij        = V_i V_j [-(P_i + P_j) grad W + (mu_i + mu_j) F v_ij]  (f_i += f, f_j -= f)
     drho_i/dt  += rho_i V_j v_ij.grad W,  drho_j/dt += rho_j V_i v_ij.grad W
     dissipation e = -1/2 V_i V_j (mu_i + mu_j) F w_ij.v_ij >= 0, half to each
     (w_ij: velocity difference with the walls' mirror velocity, = v_ij in the liquid)
   v is vest, the velocity estimate at the force evaluation (0 for solids)
------------------------------------------------------------------------- */

void PairSLMFlow::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  hub->ensure_ghosts();

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(pa);
    memory->destroy(ws);
    memory->create(pa, nmax, NPA, "slm/flow:pa");
    memory->create(ws, nmax, NWS, "slm/flow:ws");
  }
  const int *type = atom->type;
  const double *mass = atom->mass;
  const double *ve = atom->vest[0];
  double **state = hub->state;
  for (int i = 0; i < nall; i++) {
    double *row = pa[i];
    const int t = type[i];
    for (int k = 0; k < NWS; k++) ws[i][k] = 0.0;
    if (!hub->has_material(t)) {
      for (int k = 0; k < NPA; k++) row[k] = 0.0;
      continue;
    }
    const SLM::Material &m = hub->material(t);
    const double rhoe = state[i][FixSLM::COL_RHOE];    // predicted density
    row[PA_VOL] = mass[t] / rhoe;
    row[PA_P] = m.pressure(rhoe, state[i][FixSLM::COL_T]);
    row[PA_MU] = m.mu;
    row[PA_RHO] = rhoe;
    row[PA_LIQ] = state[i][FixSLM::COL_PHASE];
    row[PA_IMASS] = 1.0 / mass[t];
    for (int d = 0; d < 3; d++) row[PA_VVX + d] = ve[3 * i + d];
    row[PA_EPS] = row[PA_P] / (m.sound * m.sound);
    row[PA_C] = m.sound;
  }

  const double *xx = atom->x[0];
  const double *paf = pa[0];
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;    // local copy: no aliasing with outputs
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // --- pass 1: wall sums of solid particles over their liquid neighbours,
  // skipped (on all ranks alike) when no rank holds both phases
  int mixed = 0, nsolid = 0, nliquid = 0;
  for (int i = 0; i < nall; i++) {
    if (pa[i][PA_VOL] == 0.0) continue;
    if (pa[i][PA_LIQ] > 0.5)
      nliquid++;
    else
      nsolid++;
  }
  const int local_mixed = (nsolid > 0 && nliquid > 0) ? 1 : 0;
  MPI_Allreduce(&local_mixed, &mixed, 1, MPI_INT, MPI_MAX, world);
  double g[3];
  body_force(g);
  for (int ii = 0; ii < (mixed ? inum : 0); ii++) {
    const int i = ilist[ii];
    const double *pi = paf + NPA * i;
    if (pi[PA_VOL] == 0.0) continue;
    const bool liqi = pi[PA_LIQ] > 0.5;
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *pj = paf + NPA * j;
      const bool liqj = pj[PA_LIQ] > 0.5;
      if (liqi == liqj || pj[PA_VOL] == 0.0) continue;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double W = kern.w(std::sqrt(rsq));
      // w: the solid, f: the liquid, r_wf = x_w - x_f
      const int w = liqi ? j : i, f = liqi ? i : j;
      if (w >= nlocal && !newton_pair) continue;
      const double sgn = liqi ? -1.0 : 1.0;    // r_wf = sgn * (x_i - x_j)
      const double grwf = sgn * (g[0] * dx + g[1] * dy + g[2] * dz);
      const double *pf = paf + NPA * f;
      double *s = ws[w];
      s[WS_W] += W;
      s[WS_PW] += pf[PA_P] * W;
      s[WS_GW] += pf[PA_RHO] * grwf * W;
      s[WS_VX] += ve[3 * f] * W;
      s[WS_VY] += ve[3 * f + 1] * W;
      s[WS_VZ] += ve[3 * f + 2] * W;
    }
  }
  if (mixed) {
    if (newton_pair) comm->reverse_comm(this);
    wall_state();
    comm->forward_comm(this);
  }

  // --- pass 2: continuity, pressure, viscosity, dissipation
  const double dfac = delta * kern.h;
  double **f = atom->f;
  double *drho = atom->drho;
  double *dHdt = hub->dHdt;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *pi = paf + NPA * i;
    const double Vi = pi[PA_VOL];
    if (Vi == 0.0) continue;    // no material
    const bool liqi = pi[PA_LIQ] > 0.5;
    const double Pi = pi[PA_P], mui = pi[PA_MU];
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const double vxi = ve[3 * i], vyi = ve[3 * i + 1], vzi = ve[3 * i + 2];
    const double wxi = pi[PA_VVX], wyi = pi[PA_VVY], wzi = pi[PA_VVZ];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, drhoi = 0.0, dissi = 0.0, ddiffi = 0.0;
    const double epsi = pi[PA_EPS], ci = pi[PA_C], rhoi = pi[PA_RHO];

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *pj = paf + NPA * j;
      const bool liqj = pj[PA_LIQ] > 0.5;
      if (!liqi && !liqj) continue;    // solid-solid: nothing moves
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double Vj = pj[PA_VOL];
      if (Vj == 0.0) continue;
      if (rsq == 0.0) continue;    // coincident particles: no direction
      const double r = std::sqrt(rsq);
      // one division for both 1/r and 1/(r^2 + eta^2)
      const double dw = kern.dwdr(r);
      const double d = 1.0 / (r * (rsq + eta2));
      const double wr = dw * (rsq + eta2) * d;    // grad_i W = wr * r_ij
      // continuity with the walls' true velocity (0), viscosity with the mirror
      const double dvx = vxi - ve[3 * j], dvy = vyi - ve[3 * j + 1], dvz = vzi - ve[3 * j + 2];
      const double dwx = wxi - pj[PA_VVX], dwy = wyi - pj[PA_VVY], dwz = wzi - pj[PA_VVZ];
      const double vdotg = wr * (dvx * dx + dvy * dy + dvz * dz);
      const double VV = Vi * Vj;
      const double fp = -VV * (Pi + pj[PA_P]) * wr;
      const double fv = VV * (mui + pj[PA_MU]) * dw * rsq * d;    // r W'/(r^2+eta^2)
      const double fx = fp * dx + fv * dwx, fy = fp * dy + fv * dwy, fz = fp * dz + fv * dwz;
      // dissipated power: the viscous force times the true relative velocity
      // (the mirror velocity of a wall only shapes the force)
      const double diss = -0.5 * fv * (dwx * dvx + dwy * dvy + dwz * dvz);
      fxi += fx;
      fyi += fy;
      fzi += fz;
      // density diffusion between liquid particles (delta-SPH, Molteni and
      // Colagrossi 2009) acting on the density excess P/c^2 less its hydrostatic
      // part, so that neither rho0(T) nor hydrostatic pressure is diffused away
      double ddiff = 0.0;
      if (dfac > 0.0 && liqi && liqj) {
        const double cij = 0.5 * (ci + pj[PA_C]);
        const double rhoij = 0.5 * (rhoi + pj[PA_RHO]);
        const double excess = pj[PA_EPS] - epsi +
            rhoij * (g[0] * dx + g[1] * dy + g[2] * dz) / (cij * cij);
        ddiff = -2.0 * dfac * cij * excess * dw * rsq * d;    // = 2 delta h c X (-W'/r) r^2/(r^2+eta^2)
      }
      drhoi += Vj * vdotg;
      ddiffi += Vj * ddiff;
      dissi += diss;
      if (newton_pair || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
        if (liqj) drho[j] += pj[PA_RHO] * Vi * vdotg - Vi * ddiff;
        dHdt[j] += diss * pj[PA_IMASS];
      }
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    f[i][2] += fzi;
    if (liqi) drho[i] += pi[PA_RHO] * drhoi + ddiffi;
    dHdt[i] += dissi * pi[PA_IMASS];
  }
}

/* ----------------------------------------------------------------------
   Adami et al. (2012) wall state of owned solid particles with liquid
   neighbours: P_w = (sum P_f W + sum rho_f (g.r_wf) W) / sum W,
   rho_w from the equation of state, viscous velocity -sum v_f W / sum W
------------------------------------------------------------------------- */

void PairSLMFlow::wall_state()
{
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  const double *mass = atom->mass;
  double **state = hub->state;
  for (int i = 0; i < nlocal; i++) {
    double *row = pa[i];
    const double *s = ws[i];
    if (row[PA_VOL] == 0.0 || row[PA_LIQ] > 0.5 || s[WS_W] <= 0.0) continue;
    const SLM::Material &m = hub->material(type[i]);
    const double inv = 1.0 / s[WS_W];
    const double P = (s[WS_PW] + s[WS_GW]) * inv;
    const double rho_w = m.rho_ref(state[i][FixSLM::COL_T]) + P / (m.sound * m.sound);
    row[PA_P] = P;
    row[PA_RHO] = rho_w;
    row[PA_VOL] = mass[type[i]] / rho_w;
    row[PA_VVX] = -s[WS_VX] * inv;
    row[PA_VVY] = -s[WS_VY] * inv;
    row[PA_VVZ] = -s[WS_VZ] * inv;
  }
}

int PairSLMFlow::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < NWS; k++) buf[m++] = ws[i][k];
  return m;
}

void PairSLMFlow::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < NWS; k++) ws[list[i]][k] += buf[m++];
}

// the wall state of solids: P, rho, volume... (volume follows from rho), viscous velocity
int PairSLMFlow::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const double *row = pa[list[i]];
    buf[m++] = row[PA_P];
    buf[m++] = row[PA_VOL];
    buf[m++] = row[PA_VVX];
    buf[m++] = row[PA_VVY];
    buf[m++] = row[PA_VVZ];
  }
  return m;
}

void PairSLMFlow::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    double *row = pa[i];
    row[PA_P] = buf[m++];
    row[PA_VOL] = buf[m++];
    row[PA_VVX] = buf[m++];
    row[PA_VVY] = buf[m++];
    row[PA_VVZ] = buf[m++];
  }
}

double PairSLMFlow::memory_usage()
{
  return static_cast<double>(nmax) * NPA * sizeof(double);
}
