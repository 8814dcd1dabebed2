/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/flow (see doc/pair_slm_flow.md)
------------------------------------------------------------------------- */

#include "pair_slm_flow.h"
#include "slm_rows.h"

#include "slm_args.h"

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

#include <algorithm>
#include <cmath>
#include <string>

using namespace LAMMPS_NS;


PairSLMFlow::PairSLMFlow(LAMMPS *lmp) :
    PairSLM(lmp, "slm/flow"), rowmem(nullptr), coldmem(nullptr), row(nullptr), cold(nullptr),
    ws(nullptr), delta(0.0), wall_floor(0), wall_peak(0), nmax(0), g{0.0, 0.0, 0.0}, onec(1),
    inv_c2(0.0)
{
  comm_forward = 5;
  comm_reverse = NWS;
}

PairSLMFlow::~PairSLMFlow()
{
  memory->destroy(rowmem);
  memory->destroy(coldmem);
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
   pair_style slm/flow [delta VALUE] [wall_pressure signed|nonnegative]
                       [wall_gradient spline|peak]
------------------------------------------------------------------------- */

void PairSLMFlow::settings(int narg, char **arg)
{
  delta = 0.0;
  wall_floor = 0;
  wall_peak = 0;
  const char *ctx = "Pair style slm/flow";
  int iarg = 0;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "wall_gradient") {
      wall_peak = SLM::choice(lmp, ctx, kw, v, {"spline", "peak"});
    } else if (kw == "wall_pressure") {
      wall_floor = SLM::choice(lmp, ctx, kw, v, {"signed", "nonnegative"});
    } else if (kw == "delta") {
      delta = SLM::number(lmp, ctx, kw, v);
      if (delta < 0.0 || delta > 1.0)
        error->all(FLERR, "{}: keyword delta value {} must be in [0,1]", ctx, v);
    } else {
      error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
    }
    iarg += 2;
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
    memory->destroy(rowmem);
    memory->destroy(coldmem);
    memory->destroy(ws);
    // 8 doubles of slack to start the rows on a cache line
    memory->create(rowmem, (bigint) nmax * NROW + 8, "slm/flow:row");
    memory->create(coldmem, (bigint) nmax * NQ + 8, "slm/flow:cold");
    memory->create(ws, nmax, NWS, "slm/flow:ws");
    row = SLM::cache_aligned(rowmem);
    cold = SLM::cache_aligned(coldmem);
  }
  const int *type = atom->type;
  const double *mass = atom->mass;
  const double *xx = atom->x[0];
  const double *ve = atom->vest[0];
  double **state = hub->state;

  // hot rows; atoms without material keep an all-zero row and drop out of the sums
  int nsolid = 0, nliquid = 0, nnone = 0;
  for (int i = 0; i < nall; i++) {
    double *r = row + (bigint) NROW * i;
    r[R_FX] = r[R_FY] = r[R_FZ] = r[R_CONT] = r[R_DISS] = r[R_DIFF] = 0.0;
    const int t = type[i];
    if (!hub->has_material(t)) {
      for (int k = 0; k < R_FX; k++) r[k] = 0.0;
      nnone++;
      continue;
    }
    const double rhoe = state[i][FixSLM::COL_RHOE];    // predicted density
    for (int d = 0; d < 3; d++) {
      r[R_X + d] = xx[3 * i + d];
      r[R_VX + d] = ve[3 * i + d];
    }
    r[R_VOL] = mass[t] / rhoe;
    r[R_P] = hub->material(t).pressure(rhoe, state[i][FixSLM::COL_T]);
    if (state[i][FixSLM::COL_PHASE] > 0.5)
      nliquid++;
    else
      nsolid++;
  }

  // the liquid-only loop needs no phase tests, no wall velocities and one viscosity
  bool onemu = true;
  double mu = 0.0;
  onec = 1;
  double c = 0.0;
  for (int t = 1, first = 1; t <= atom->ntypes; t++) {
    if (!hub->has_material(t)) continue;
    if (first) mu = hub->material(t).mu, c = hub->material(t).sound;
    onemu = onemu && hub->material(t).mu == mu;
    onec = onec && hub->material(t).sound == c;
    first = 0;
  }
  inv_c2 = onec && c > 0.0 ? 1.0 / (c * c) : 0.0;
  const int general = (nsolid > 0 || nnone > 0 || !onemu) ? 1 : 0;

  // the wall pass runs (on all ranks alike) only when some rank holds both phases
  int mixed = 0;
  const int local_mixed = (nsolid > 0 && nliquid > 0) ? 1 : 0;
  MPI_Allreduce(&local_mixed, &mixed, 1, MPI_INT, MPI_MAX, world);

  // cold rows: the general loop and diffusion read them, the wall pass too (on a
  // liquid-only rank it still reads the phases)
  if (general || delta > 0.0 || mixed) {
    if (liq.size() < static_cast<size_t>(nall)) liq.resize(nall);
    for (int i = 0; i < nall; i++) {
      double *c = cold + (bigint) NQ * i;
      const int t = type[i];
      if (!hub->has_material(t)) {
        for (int k = 0; k < NQ; k++) c[k] = 0.0;
        liq[i] = 0;
        continue;
      }
      const SLM::Material &m = hub->material(t);
      for (int d = 0; d < 3; d++) c[Q_WX + d] = ve[3 * i + d];
      c[Q_MU] = m.mu;
      c[Q_RHO] = state[i][FixSLM::COL_RHOE];
      c[Q_LIQ] = state[i][FixSLM::COL_PHASE];
      liq[i] = c[Q_LIQ] > 0.5;
      c[Q_EPS] = row[(bigint) NROW * i + R_P] / (m.sound * m.sound);
      c[Q_C] = m.sound;
    }
  }
  if (mixed || delta > 0.0) body_force(g);

  if (mixed) {
    for (int i = 0; i < nall; i++)
      for (int k = 0; k < NWS; k++) ws[i][k] = 0.0;
    wall_pass(nlocal, force->newton_pair);
    if (force->newton_pair) comm->reverse_comm(this);
    wall_state();
    comm->forward_comm(this);
  }

  loop(general, delta > 0.0 ? 1 : 0, mu);

  // the sums into the outputs: ghosts' only with newton (reverse comm brings them home),
  // the continuity only for the liquid (solids keep rho = rho0(T))
  const int nsum = force->newton_pair ? nall : nlocal;
  double **f = atom->f;
  double *drho = atom->drho;
  double *dHdt = hub->dHdt;
  for (int i = 0; i < nsum; i++) {
    const int t = type[i];
    if (!hub->has_material(t)) continue;
    const double *r = row + (bigint) NROW * i;
    f[i][0] += r[R_FX];
    f[i][1] += r[R_FY];
    f[i][2] += r[R_FZ];
    if (state[i][FixSLM::COL_PHASE] > 0.5)
      drho[i] += state[i][FixSLM::COL_RHOE] * r[R_CONT] + r[R_DIFF];
    dHdt[i] += r[R_DISS] * (1.0 / mass[t]);
  }
}

/* ----------------------------------------------------------------------
   the pair loop.  GENERAL = 0: every atom is liquid with material and all
   share one viscosity mu, so the hot row of j (one cache line) is all a
   pair reads.  GENERAL = 1: solids (walls), atoms without material, several
   viscosities.  DIFF: density diffusion between liquid particles.
   Sums go into the rows (j) and locals (i); compute() applies them.
------------------------------------------------------------------------- */

SLM_HOT void PairSLMFlow::loop(int general, int diff, double mu)
{
  if (general) {
    if (diff)
      eval<1, 1>(mu);
    else
      eval<1, 0>(mu);
  } else {
    if (diff)
      eval<0, 1>(mu);
    else
      eval<0, 0>(mu);
  }
}

template <int GENERAL, int DIFF> void PairSLMFlow::eval(double mu)
{
  double *const rw = row;    // locals: the compiler need not reload them after stores
  const double *const qw = cold;
  const SLM::CubicSpline kern = hub->kernel;
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();
  const double dfac = delta * kern.h;
  const double gx = g[0], gy = g[1], gz = g[2];
  // the hydrostatic part of the diffusion only under a body force; with one
  // sound speed its 1/c^2 is a constant (no division per pair)
  const bool grav = gx != 0.0 || gy != 0.0 || gz != 0.0;
  const bool one_c = onec;
  const double ic2 = inv_c2;
  const double mu2 = mu + mu;
  const double rpeak = 2.0 * kern.h / 3.0, dwpeak = kern.dwdr(rpeak);
  const int inum = list->inum;
  const int *const ilist = list->ilist;
  const int *const numneigh = list->numneigh;
  int **const firstneigh = list->firstneigh;
  double *const sdx = scratch.columns(inum, ilist, numneigh, NSCR);
  const int jmax = scratch.len;
  double *const sdy = sdx + jmax, *const sdz = sdy + jmax;
  double *const srsq = sdz + jmax, *const sr = srsq + jmax, *const sa = sr + jmax;
  double *const sj = sa + jmax;    // j, as a double (exact below 2^53)
  const unsigned char *const lq = liq.data();    // Q_LIQ > 0.5, a byte per atom

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    double *const ri = rw + (bigint) NROW * i;
    const double *const qi = qw + (bigint) NQ * i;
    const double Vi = ri[R_VOL];
    if (GENERAL && Vi == 0.0) continue;    // no material
    const bool liqi = GENERAL ? lq[i] != 0 : true;
    const double xi = ri[R_X], yi = ri[R_Y], zi = ri[R_Z];
    const double vxi = ri[R_VX], vyi = ri[R_VY], vzi = ri[R_VZ];
    const double Pi = ri[R_P];
    const double wxi = GENERAL ? qi[Q_WX] : 0.0, wyi = GENERAL ? qi[Q_WY] : 0.0,
                 wzi = GENERAL ? qi[Q_WZ] : 0.0, mui = GENERAL ? qi[Q_MU] : 0.0;
    const double epsi = DIFF ? qi[Q_EPS] : 0.0, ci = DIFF ? qi[Q_C] : 0.0,
                 rhoi = DIFF ? qi[Q_RHO] : 0.0;
    const int *const jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, drhoi = 0.0, dissi = 0.0, ddiffi = 0.0;

    // stage 1: the pairs that interact, without a branch on the distance (the
    // skin's pairs would mispredict)
    int n = 0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      // solid-solid: nothing moves (the byte, not j's rows: most of a powder
      // bed's pairs end here)
      if (GENERAL && !liqi && !lq[j]) continue;
      const double *const rj = rw + (bigint) NROW * j;
      if (GENERAL && rj[R_VOL] == 0.0) continue;
      const double dx = xi - rj[R_X], dy = yi - rj[R_Y], dz = zi - rj[R_Z];
      const double rsq = dx * dx + dy * dy + dz * dz;
      sdx[n] = dx;
      sdy[n] = dy;
      sdz[n] = dz;
      srsq[n] = rsq;
      sj[n] = j;
      n += (rsq < cut2) & (rsq > 0.0);    // coincident particles: no direction
    }
    // stage 2, no dependences between pairs (sqrt and division pipeline and
    // vectorise): every term of the pair is a = W'(r) / (r (r^2+eta^2)) times
    // factors known before W' (grad W = a (r^2+eta^2) r_ij, F = r W'/(r^2+eta^2)
    // = a r^2)
    for (int k = 0; k < n; k++) {
      const double rsq = srsq[k];
      const double d = 1.0 / (rsq * (rsq + eta2));
      const double r = std::sqrt(rsq);
      sr[k] = r;
      sa[k] = kern.dwdr_inside(r) * (r * d);
    }

    for (int k = 0; k < n; k++) {
      const int j = static_cast<int>(sj[k]);
      double *const rj = rw + (bigint) NROW * j;
      const double *const qj = qw + (bigint) NQ * j;
      const bool liqj = GENERAL ? lq[j] != 0 : true;
      const double dx = sdx[k], dy = sdy[k], dz = sdz[k];
      const double rsq = srsq[k], r = sr[k];
      const double Vj = rj[R_VOL];
      const double re = rsq + eta2;
      double a = sa[k];
      // wall_gradient peak: a liquid-solid pair closer than 2h/3 keeps the
      // spline's steepest gradient (Thomas & Couchman 1992), so a wall's push and
      // the compression that continuity registers do not fade as the liquid
      // closes in on a fixed particle; pairs at a lattice spacing or more (h <= 1.5
      // dx) are untouched
      if (GENERAL && wall_peak && liqi != liqj && r < rpeak) a = dwpeak * (r * (1.0 / (rsq * re)));
      // continuity with the walls' true velocity (0), viscosity with the mirror
      const double dvx = vxi - rj[R_VX], dvy = vyi - rj[R_VY], dvz = vzi - rj[R_VZ];
      const double dwx = GENERAL ? wxi - qj[Q_WX] : dvx;
      const double dwy = GENERAL ? wyi - qj[Q_WY] : dvy;
      const double dwz = GENERAL ? wzi - qj[Q_WZ] : dvz;
      const double VV = Vi * Vj;
      const double pre = -VV * (Pi + rj[R_P]) * re;                      // pressure: a pre r_ij
      const double vis = VV * (GENERAL ? mui + qj[Q_MU] : mu2) * rsq;    // viscous: a vis w_ij
      const double fx = a * (pre * dx + vis * dwx), fy = a * (pre * dy + vis * dwy),
                   fz = a * (pre * dz + vis * dwz);
      const double vdotg = a * (re * (dvx * dx + dvy * dy + dvz * dz));    // v_ij . grad W
      // dissipated power: the viscous force times the true relative velocity
      // (the mirror velocity of a wall only shapes the force)
      const double diss = a * (-0.5 * vis * (dwx * dvx + dwy * dvy + dwz * dvz));
      fxi += fx;
      fyi += fy;
      fzi += fz;
      drhoi += Vj * vdotg;
      dissi += diss;
      rj[R_FX] -= fx;
      rj[R_FY] -= fy;
      rj[R_FZ] -= fz;
      rj[R_CONT] += Vi * vdotg;
      rj[R_DISS] += diss;
      // density diffusion between liquid particles (delta-SPH, Molteni and
      // Colagrossi 2009) acting on the density excess P/c^2 less its hydrostatic
      // part, so that neither rho0(T) nor hydrostatic pressure is diffused away;
      // ddiff = 2 delta h c X (-W'/r) r^2/(r^2+eta^2)
      if (DIFF && liqi && liqj) {
        const double cij = 0.5 * (ci + qj[Q_C]);
        double hyd = 0.0;
        if (grav) {
          const double rgr = 0.5 * (rhoi + qj[Q_RHO]) * (gx * dx + gy * dy + gz * dz);
          hyd = one_c ? rgr * ic2 : rgr / (cij * cij);
        }
        const double excess = qj[Q_EPS] - epsi + hyd;
        const double ddiff = a * (-2.0 * dfac * cij * excess * rsq);
        ddiffi += Vj * ddiff;
        rj[R_DIFF] -= Vi * ddiff;
      }
    }
    ri[R_FX] += fxi;
    ri[R_FY] += fyi;
    ri[R_FZ] += fzi;
    ri[R_CONT] += drhoi;
    ri[R_DISS] += dissi;
    if (DIFF) ri[R_DIFF] += ddiffi;
  }
}

/* ----------------------------------------------------------------------
   wall sums of solid particles over their liquid neighbours
------------------------------------------------------------------------- */

SLM_HOT void PairSLMFlow::wall_pass(int nlocal, int newton_pair)
{
  const SLM::CubicSpline kern = hub->kernel;
  const double cut2 = kern.support() * kern.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  const unsigned char *const lq = liq.data();
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *ri = row + (bigint) NROW * i;
    if (ri[R_VOL] == 0.0) continue;
    const bool liqi = lq[i] != 0;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      // the phases from a byte per atom: j's rows only for liquid-solid pairs
      if ((lq[j] != 0) == liqi) continue;
      const double *rj = row + (bigint) NROW * j;
      if (rj[R_VOL] == 0.0) continue;
      const double dx = ri[R_X] - rj[R_X], dy = ri[R_Y] - rj[R_Y], dz = ri[R_Z] - rj[R_Z];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double W = kern.w(std::sqrt(rsq));
      // w: the solid, f: the liquid, r_wf = x_w - x_f
      const int w = liqi ? j : i, f = liqi ? i : j;
      if (w >= nlocal && !newton_pair) continue;
      const double sgn = liqi ? -1.0 : 1.0;    // r_wf = sgn * (x_i - x_j)
      const double grwf = sgn * (g[0] * dx + g[1] * dy + g[2] * dz);
      const double *rf = row + (bigint) NROW * f;
      double *s = ws[w];
      s[WS_W] += W;
      s[WS_PW] += rf[R_P] * W;
      s[WS_GW] += cold[(bigint) NQ * f + Q_RHO] * grwf * W;
      s[WS_VX] += rf[R_VX] * W;
      s[WS_VY] += rf[R_VY] * W;
      s[WS_VZ] += rf[R_VZ] * W;
    }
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
    double *r = row + (bigint) NROW * i;
    double *c = cold + (bigint) NQ * i;
    const double *s = ws[i];
    if (r[R_VOL] == 0.0 || c[Q_LIQ] > 0.5 || s[WS_W] <= 0.0) continue;
    const SLM::Material &m = hub->material(type[i]);
    const double inv = 1.0 / s[WS_W];
    double P = (s[WS_PW] + s[WS_GW]) * inv;
    // nonnegative: a wall pushes but never pulls (liquid in tension next to it,
    // e.g. contracting as it cools at a melt-pool wall, is not drawn into it)
    if (wall_floor && P < 0.0) P = 0.0;
    const double rho_w = m.rho_ref(state[i][FixSLM::COL_T]) + P / (m.sound * m.sound);
    r[R_P] = P;
    r[R_VOL] = mass[type[i]] / rho_w;
    c[Q_RHO] = rho_w;
    c[Q_WX] = -s[WS_VX] * inv;
    c[Q_WY] = -s[WS_VY] * inv;
    c[Q_WZ] = -s[WS_VZ] * inv;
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

// the wall state of solids: P, volume (it follows from rho), viscous velocity
int PairSLMFlow::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const double *r = row + (bigint) NROW * list[i];
    const double *c = cold + (bigint) NQ * list[i];
    buf[m++] = r[R_P];
    buf[m++] = r[R_VOL];
    buf[m++] = c[Q_WX];
    buf[m++] = c[Q_WY];
    buf[m++] = c[Q_WZ];
  }
  return m;
}

void PairSLMFlow::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    double *r = row + (bigint) NROW * i;
    double *c = cold + (bigint) NQ * i;
    r[R_P] = buf[m++];
    r[R_VOL] = buf[m++];
    c[Q_WX] = buf[m++];
    c[Q_WY] = buf[m++];
    c[Q_WZ] = buf[m++];
  }
}

double PairSLMFlow::memory_usage()
{
  return static_cast<double>(nmax) * (NROW + NQ + NWS) * sizeof(double);
}
