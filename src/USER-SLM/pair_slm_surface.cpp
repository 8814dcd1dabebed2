/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/surface (see doc/pair_slm_surface.md)
------------------------------------------------------------------------- */

#include "pair_slm_surface.h"
#include "slm_rows.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "slm_args.h"
#include "slm_surface.h"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
enum { STAGE_COLOUR = 0, STAGE_MOMENT, STAGE_SURFACE, STAGE_SPREAD, STAGE_DROPS };
constexpr int NFWD = 5;    // n (3), the surface flag and |grad C| (the curvature's normal: 3)

// a liquid surface particle: a reliable normal of the liquid's surface, and one that
// takes part in the curvature and its averages (a hub state row)
inline bool liquid_surface(const double *s)
{
  return s[FixSLM::COL_SURF] > 0.5 && s[FixSLM::COL_PHASE] > 0.5;
}
}    // namespace

PairSLMSurface::PairSLMSurface(LAMMPS *lmp) :
    PairSLM(lmp, "slm/surface"), threshold(0.95), balanced(1), corrected(1),
    tangent(1), normal_corrected(1), max_turn(0.0), drops(0), ca(nullptr), sb(nullptr),
    sd(nullptr), nmax(0), stage(STAGE_COLOUR)
{
  comm_forward = NFWD;
  comm_reverse = std::max<int>(std::max<int>(NSB, CA_KX - CA_MXX), NSD - SD_AW);
}

PairSLMSurface::~PairSLMSurface()
{
  memory->destroy(ca);
  memory->destroy(sb);
  memory->destroy(sd);
}

/* ----------------------------------------------------------------------
   pair_style slm/surface [threshold C] [delta balanced|plain]
                          [curvature tangent|morris] [gradient corrected|plain|surface]
                          [normal corrected|plain] [normal_turn DEG] [drops none|conserve]
                          [min_radius R]
------------------------------------------------------------------------- */

void PairSLMSurface::settings(int narg, char **arg)
{
  const std::string ctx = "Pair style slm/surface";
  threshold = 0.95;
  balanced = 1;
  corrected = 1;
  tangent = 1;
  normal_corrected = 1;
  max_turn = 1.0 * M_PI / 180.0;
  drops = 0;
  min_radius = 0.5;
  int iarg = 0;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "threshold") {
      threshold = SLM::number(lmp, ctx, kw, v);
      if (!(threshold > 0.0 && threshold <= 1.0))
        error->all(FLERR, "{}: keyword threshold value {} must be in (0,1]", ctx, v);
    } else if (kw == "delta") {
      balanced = SLM::choice(lmp, ctx, kw, v, {"plain", "balanced"});
    } else if (kw == "curvature") {
      tangent = SLM::choice(lmp, ctx, kw, v, {"morris", "tangent"});
    } else if (kw == "normal") {
      normal_corrected = SLM::choice(lmp, ctx, kw, v, {"plain", "corrected"});
    } else if (kw == "normal_turn") {
      const double deg = SLM::number(lmp, ctx, kw, v);
      if (!(deg >= 0.0 && deg <= 90.0))
        error->all(FLERR, "{}: keyword normal_turn value {} must be in [0,90] degrees", ctx, v);
      max_turn = deg * M_PI / 180.0;
    } else if (kw == "drops") {
      drops = SLM::choice(lmp, ctx, kw, v, {"none", "conserve"});
    } else if (kw == "min_radius") {
      min_radius = SLM::number(lmp, ctx, kw, v);
      if (!(min_radius > 0.0))
        error->all(FLERR, "{}: keyword min_radius value {} must be > 0 (lattice spacings)", ctx, v);
    } else if (kw == "gradient") {
      corrected = SLM::choice(lmp, ctx, kw, v, {"plain", "corrected", "surface"});
    } else {
      error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
    }
    iarg += 2;
  }
}

/* ----------------------------------------------------------------------
   per material type: the lattice spacing and the colours of a flat surface,
   to place each surface particle below the free surface (curvature shift)
------------------------------------------------------------------------- */

void PairSLMSurface::init_style()
{
  PairSLM::init_style();
  flat_surface_tables();
}

/* ----------------------------------------------------------------------
   pass 1 (all pairs): C_i = sum_j V_j W_ij (with j = i), grad C_i = sum_j V_j grad_i W_ij
   -> surface flag R_i = [C_i < threshold], n_i = grad C_i/|grad C_i|
   pass 2 (pairs with a surface particle):
     Morris: kappa_i = -sum_j R_j V_j (n_j - n_i).grad W / sum_j R_j V_j W_ij (with j = i)
     tangent: kappa_i = -(dim-1) sum_j R_j V_j (n_j - n_i).P_i grad W
                        / sum_j R_j V_j (x_j - x_i).P_i grad W,   P_i = I - n_i n_i
       (the divergence of n in the tangent plane, normalised by the first moment
       of the surface particles in that plane, so it does not depend on how many
       layers are flagged)
     grad T_i = M_i^-1 sum_j V_j (T_j - T_i) grad W,  M_i = sum_j V_j grad W (x) (x_j - x_i)
   force on liquid surface particles (V_i delta_i per unit of the per-mass force):
     f_i += V_i delta_i [sigma kappa n + dsigma/dT (I - n n) grad T],
   delta balanced (default): on every liquid particle with a flagged neighbour
     f_i += 2 V_i |grad C_i| [sigma_i <kappa>_i n_i + (I - n_i n_i) <grad_s sigma>_i]
   with <.> the Shepard average over the flagged neighbours (pass 3).  A uniform
   pressure P pushes particle i out of a free surface with exactly 2 P V_i |grad C_i|
   (the symmetric SPH pressure gradient with no particles outside), so this force
   holds P = sigma kappa particle by particle, and 2 |grad C| integrates to 1.01
   across a flat surface.  delta plain: the paper's CSF, delta = |grad C| on the
   flagged particles with their own kappa and grad_s sigma.
------------------------------------------------------------------------- */

// the pairs within the support with a liquid surface end (both with material);
// the first call of an evaluation scans the neighbour list and keeps them, the
// later ones run over that short list in the same order (the same sums)
template <class F> SLM_INLINE void PairSLMSurface::surface_pairs(const char *ls, bool coincident, F &&f)
{
  const double *tk = hub->tk[0];
  const double *xx = atom->x[0];
  auto vol = [tk](int i) { return tk[FixSLM::NTK * i + FixSLM::TK_VOL]; };
  if (pairs_kept) {
    const int np = static_cast<int>(spairs.size()) / 2;
    for (int k = 0; k < np; k++) {
      const int i = spairs[2 * k], j = spairs[2 * k + 1];
      const double dx = xx[3 * i] - xx[3 * j], dy = xx[3 * i + 1] - xx[3 * j + 1],
                   dz = xx[3 * i + 2] - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq == 0.0 && !coincident) continue;
      f(i, j, ls[i] != 0, ls[j] != 0, vol(i), vol(j), dx, dy, dz, rsq);
    }
    return;
  }
  spairs.clear();
  const double cut2 = hub->kernel.support() * hub->kernel.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double Vi = vol(i);
    if (Vi == 0.0) continue;
    const bool li = ls[i];
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const bool lj = ls[j];
      if (!li && !lj) continue;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double Vj = vol(j);
      if (Vj == 0.0) continue;
      spairs.push_back(i);
      spairs.push_back(j);
      if (rsq == 0.0 && !coincident) continue;
      f(i, j, li, lj, Vi, Vj, dx, dy, dz, rsq);
    }
  }
  pairs_kept = 1;
}

void PairSLMSurface::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  evaluate();
}

SLM_HOT void PairSLMSurface::evaluate()
{
  hub->ensure_ghosts();

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(ca);
    memory->destroy(sb);
    memory->create(ca, nmax, NCA, "slm/surface:ca");
    memory->create(sb, nmax, NSB, "slm/surface:sb");
    memory->destroy(sd);
    memory->create(sd, nmax, NSD, "slm/surface:sd");
  }
  for (int i = 0; i < nall; i++) {
    for (int k = 0; k < NCA; k++) ca[i][k] = 0.0;
    for (int k = 0; k < NSB; k++) sb[i][k] = 0.0;
    for (int k = 0; k < NSD; k++) sd[i][k] = 0.0;
  }

  const double *tk = hub->tk[0];
  double **state = hub->state;
  const double *xx = atom->x[0];
  const int *type = atom->type;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;
  const double cut2 = kern.support() * kern.support();
  const double w0 = kern.w(0.0);
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  auto vol = [&](int i) { return tk[FixSLM::NTK * i + FixSLM::TK_VOL]; };

  // --- pass 1: colour and its gradient, unless pair slm/conduction has summed
  // them over the same pairs in this evaluation (a copy of the same list)
  const NeighList *cl = hub->colour_list;
  const bool reuse = hub->colour && cl && cl->inum == inum && cl->ilist == ilist &&
      cl->numneigh == numneigh && cl->firstneigh == firstneigh;
  if (reuse) {
    const int nc = hub->colour_stride;
    for (int i = 0; i < nlocal; i++)
      if (vol(i) > 0.0)
        for (int k = 0; k <= CA_GZ; k++) ca[i][CA_C + k] = hub->colour[(bigint) nc * i + k];
  }
  for (int ii = 0; ii < (reuse ? 0 : inum); ii++) {
    const int i = ilist[ii];
    const double Vi = vol(i);
    if (Vi == 0.0) continue;
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    double *ci = ca[i];
    ci[CA_C] += Vi * w0;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double Vj = vol(j);
      if (Vj == 0.0) continue;
      const double r = std::sqrt(rsq);
      // a coincident partner counts in C but has no direction
      const double W = kern.w(r), wr = rsq > 0.0 ? kern.dwdr_over_r(r) : 0.0;
      ci[CA_C] += Vj * W;
      ci[CA_GX] += Vj * wr * dx;
      ci[CA_GY] += Vj * wr * dy;
      ci[CA_GZ] += Vj * wr * dz;
      if (newton_pair || j < nlocal) {
        double *cj = ca[j];
        cj[CA_C] += Vi * W;
        cj[CA_GX] -= Vi * wr * dx;
        cj[CA_GY] -= Vi * wr * dy;
        cj[CA_GZ] -= Vi * wr * dz;
      }
    }
  }
  stage = STAGE_COLOUR;
  if (newton_pair && !reuse) comm->reverse_comm(this);
  for (int i = 0; i < nlocal; i++) {
    double *s = state[i];
    const double *c = ca[i];
    const double g = std::sqrt(c[CA_GX] * c[CA_GX] + c[CA_GY] * c[CA_GY] + c[CA_GZ] * c[CA_GZ]);
    const bool material = vol(i) > 0.0;
    const bool surf = material && c[CA_C] < threshold;
    s[FixSLM::COL_C] = c[CA_C];
    s[FixSLM::COL_SURF] = surf ? 1.0 : 0.0;
    // no normal, and so no force, where grad C does not define one
    const double ig = SLM::has_normal(g, hub->h) ? 1.0 / g : 0.0;
    s[FixSLM::COL_NX] = c[CA_GX] * ig;
    s[FixSLM::COL_NY] = c[CA_GY] * ig;
    s[FixSLM::COL_NZ] = c[CA_GZ] * ig;
    s[FixSLM::COL_DELTA] = g;    // |grad C| until the force loop turns it into the delta
    s[FixSLM::COL_KAPPA] = 0.0;
  }
  comm->forward_comm(this);
  // the later passes test both ends of every pair: a flat flag array, not the rows
  lsf.resize(nall);
  for (int i = 0; i < nall; i++) lsf[i] = liquid_surface(state[i]);
  const char *ls = lsf.data();
  pairs_kept = 0;    // the flags are new: the next surface_pairs() collects the pairs

  // --- pass 1b: the moment matrix M = -sum_j V_j W'/r r_ij r_ij of the liquid
  // surface particles (over all their neighbours), for their corrected normals and
  // grad T
  const int dim = domain->dimension;
  surface_pairs(ls, false, [&](int i, int j, bool li, bool lj, double Vi, double Vj,
                               double dx, double dy, double dz, double rsq) {
    const double wr = kern.dwdr_over_r(std::sqrt(rsq));
    // the moment term is the same seen from either end
    const double m[6] = {-wr * dx * dx, -wr * dy * dy, -wr * dz * dz,
                         -wr * dx * dy, -wr * dx * dz, -wr * dy * dz};
    if (li)
      for (int k = 0; k < 6; k++) ca[i][CA_MXX + k] += Vj * m[k];
    if (lj && (newton_pair || j < nlocal))
      for (int k = 0; k < 6; k++) ca[j][CA_MXX + k] += Vi * m[k];
  });
  stage = STAGE_MOMENT;
  if (newton_pair) comm->reverse_comm(this);
  // the curvature's normal (normal corrected): along M^-1 grad C, the first-order
  // consistent gradient, whose direction does not lean toward the lattice axes when
  // the lattice under the surface is strained (an oscillating drop's is, by about
  // 10 %: the plain normals then miss 10-20 % of the mode-2 curvature).  The force
  // keeps the direction of grad C: that is the direction in which the pressure pushes
  // a surface particle out, which the force must balance.
  for (int i = 0; i < nlocal; i++) {
    const double *c = ca[i];
    const double *s = state[i];
    double gn[3] = {c[CA_GX], c[CA_GY], c[CA_GZ]};
    if (normal_corrected && liquid_surface(s)) SLM::solve_moment(dim, c + CA_MXX, c + CA_GX, gn);
    SLM::limit_normal(s + FixSLM::COL_NX, gn, max_turn, ca[i] + CA_KX);
  }
  comm->forward_comm(this);

  // --- pass 2: curvature, temperature gradient and its moment matrix; only
  // liquid surface particles use these sums (solid surface particles need no
  // curvature or grad T: no force acts on them)
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (ls[i]) sb[i][SB_KDEN] += vol(i) * w0;
  }
  // (always_inline: GCC would call it out of line, from the baseline code)
  surface_pairs(ls, false, [&](int i, int j, bool li, bool lj, double Vi, double Vj,
                               double dx, double dy, double dz, double rsq)
                               __attribute__((always_inline)) {
    const double r = std::sqrt(rsq);
    const double W = kern.w(r), wr = kern.dwdr_over_r(r);
    // (n_j - n_i).grad_i W and (T_j - T_i) grad_i W serve both ends of the pair
    const double *ni = ca[i] + CA_KX, *nj = ca[j] + CA_KX;
    const double dn = wr * ((nj[0] - ni[0]) * dx + (nj[1] - ni[1]) * dy + (nj[2] - ni[2]) * dz);
    const double dT = (tk[FixSLM::NTK * j + FixSLM::TK_T] - tk[FixSLM::NTK * i + FixSLM::TK_T]) * wr;
    // tangential parts P r_ij = r_ij - (n.r_ij) n seen from either end
    double qi = 0.0, pri = 0.0, qj = 0.0, prj = 0.0;
    if (li && lj && (tangent || corrected == 2)) {
      const double dnx = nj[0] - ni[0], dny = nj[1] - ni[1], dnz = nj[2] - ni[2];
      const double dnr = dnx * dx + dny * dy + dnz * dz;
      const double nir = ni[0] * dx + ni[1] * dy + ni[2] * dz;
      const double njr = nj[0] * dx + nj[1] * dy + nj[2] * dz;
      const double dnni = dnx * ni[0] + dny * ni[1] + dnz * ni[2];
      const double dnnj = dnx * nj[0] + dny * nj[1] + dnz * nj[2];
      qi = wr * (dnr - dnni * nir);
      qj = wr * (dnr - dnnj * njr);
      pri = -wr * (rsq - nir * nir);
      prj = -wr * (rsq - njr * njr);
    }
    // one end's sums with the other end's volume V; seen from j, grad_j W_ji =
    // -grad_i W_ij and x_i - x_j = -r_ij, so every term keeps its sign
    auto add = [&](double *b, double V, double q, double pr) {
      if (li && lj) {
        b[SB_KNUM] += V * dn;
        b[SB_KDEN] += V * W;
        b[SB_QNUM] += V * q;
        b[SB_QDEN] += V * pr;
        // grad T from the neighbours on the surface: their temperatures differ
        // by the tangential gradient only, not by the steep normal one below a
        // heated surface
        b[SB_UX] += V * dT * dx;
        b[SB_UY] += V * dT * dy;
        b[SB_UZ] += V * dT * dz;
      }
      b[SB_TX] += V * dT * dx;
      b[SB_TY] += V * dT * dy;
      b[SB_TZ] += V * dT * dz;
    };
    if (li) add(sb[i], Vj, qi, pri);
    if (lj && (newton_pair || j < nlocal)) add(sb[j], Vi, qj, prj);
  });
  stage = STAGE_SURFACE;
  if (newton_pair) comm->reverse_comm(this);

  // --- curvature and surface gradient of sigma of the flagged particles
  for (int i = 0; i < nlocal; i++) {
    double *s = state[i];
    double *e = sd[i];
    if (!liquid_surface(s)) continue;
    const double *b = sb[i];
    // KDEN = sum_j R_j V_j W_ij > 0: it holds the particle itself
    double kappa = -b[SB_KNUM] / b[SB_KDEN];
    // tangent: the estimate is the curvature of the parallel surface through the
    // particle centre, a depth s inside the free surface (read from the colour, see
    // init_style): k_surface = k / (1 + k s) per principal curvature (equal ones
    // assumed; radii below dx, unresolved, are not amplified further)
    if (tangent) {
      kappa = b[SB_QDEN] > 0.0 ? -(dim - 1) * b[SB_QNUM] / b[SB_QDEN] : 0.0;
      const double depth = SLM::depth_from_colour(ctab[type[i]], dxt[type[i]], s[FixSLM::COL_C]);
      kappa /= std::max(0.5, 1.0 + kappa / (dim - 1) * depth);
    }
    // the lattice resolves no radius below about dx/2 (min_radius, in dx), but a
    // degenerate neighbourhood (two nearly coincident flagged particles in a thin
    // sheet of melt) gives a curvature of any size: -2.6e8 1/m, a radius of 4 nm, at
    // dx = 2 um in the powder track, which threw its neighbours out at 240 m/s
    const double kmax = (dim - 1) / (min_radius * dxt[type[i]]);
    kappa = std::max(-kmax, std::min(kmax, kappa));
    e[SD_K] = kappa;
    const SLM::Material &mat = hub->material(type[i]);
    const double dsdT = mat.dsigma_dT(s[FixSLM::COL_T]);
    if (dsdT == 0.0) continue;
    const double plain[3] = {b[SB_TX], b[SB_TY], b[SB_TZ]};
    double gT[3] = {plain[0], plain[1], plain[2]};
    if (corrected == 1) SLM::solve_moment(dim, ca[i] + CA_MXX, plain, gT);
    if (corrected == 2) {
      // sum_j V_j (T_j - T_i) grad W over surface neighbours = QDEN/(dim-1) grad_s T
      // for a tangential gradient (QDEN = sum_j V_j |P r_ij|^2 (-W'/r), isotropic in
      // the tangent plane); the projection below removes the normal part
      const double f = b[SB_QDEN] > 0.0 ? (dim - 1) / b[SB_QDEN] : 0.0;
      for (int d = 0; d < 3; d++) gT[d] = f * b[SB_UX + d];
    }
    const double *n = s + FixSLM::COL_NX;
    const double ndT = n[0] * gT[0] + n[1] * gT[1] + n[2] * gT[2];
    for (int d = 0; d < 3; d++) e[SD_GX + d] = dsdT * (gT[d] - n[d] * ndT);
  }

  // --- pass 3 (balanced): Shepard averages of kappa and grad_s sigma over the
  // flagged neighbours, for every particle near the surface
  if (balanced) {
    stage = STAGE_SPREAD;
    comm->forward_comm(this);
    for (int i = 0; i < nlocal; i++)
      if (ls[i]) {
        const double Vw = vol(i) * w0;
        sd[i][SD_AW] += Vw;
        for (int k = 0; k < 4; k++) sd[i][SD_AK + k] += Vw * sd[i][SD_K + k];
      }
    // a coincident flagged neighbour counts with W(0), as in the Shepard sum
    surface_pairs(ls, true, [&](int i, int j, bool ri, bool rj, double Vi, double Vj,
                                double, double, double, double rsq) {
      const double W = kern.w(std::sqrt(rsq));
      if (rj) {
        sd[i][SD_AW] += Vj * W;
        for (int k = 0; k < 4; k++) sd[i][SD_AK + k] += Vj * W * sd[j][SD_K + k];
      }
      if (ri && (newton_pair || j < nlocal)) {
        sd[j][SD_AW] += Vi * W;
        for (int k = 0; k < 4; k++) sd[j][SD_AK + k] += Vi * W * sd[i][SD_K + k];
      }
    });
    if (newton_pair) comm->reverse_comm(this);
  }

  // --- the force on owned liquid particles: flagged ones (plain), or all with a
  // flagged neighbour (balanced)
  double **f = atom->f;
  if (drops) fsurf.assign(3 * (size_t) nlocal, 0.0);
  for (int i = 0; i < nlocal; i++) {
    double *s = state[i];
    const double *e = sd[i];
    const bool surf = s[FixSLM::COL_SURF] > 0.5;
    double kappa = 0.0, gs[3] = {0.0, 0.0, 0.0};
    if (balanced && e[SD_AW] > 0.0) {
      const double iw = 1.0 / e[SD_AW];
      kappa = e[SD_AK] * iw;
      const double *n = s + FixSLM::COL_NX;
      const double g[3] = {e[SD_AGX] * iw, e[SD_AGY] * iw, e[SD_AGZ] * iw};
      const double ng = n[0] * g[0] + n[1] * g[1] + n[2] * g[2];
      for (int d = 0; d < 3; d++) gs[d] = g[d] - n[d] * ng;
    } else if (!balanced && surf) {
      kappa = e[SD_K];
      for (int d = 0; d < 3; d++) gs[d] = e[SD_GX + d];
    }
    // the delta of every particle, solid ones included (fix slm/loss uses it);
    // a liquid particle without a flagged neighbour has kappa = grad_s sigma = 0
    const double delta = balanced ? 2.0 * s[FixSLM::COL_DELTA] : (surf ? s[FixSLM::COL_DELTA] : 0.0);
    s[FixSLM::COL_KAPPA] = kappa;
    s[FixSLM::COL_DELTA] = delta;
    const SLM::Material &mat = hub->material(type[i]);
    if (delta == 0.0 || s[FixSLM::COL_PHASE] < 0.5 || mat.sigma_law == SLM::SIGMA_NONE) continue;
    const double sk = mat.surface_tension(s[FixSLM::COL_T]) * kappa;
    const double scale = vol(i) * delta;
    const double *n = s + FixSLM::COL_NX;
    for (int d = 0; d < 3; d++) f[i][d] += scale * (sk * n[d] + gs[d]);
    if (drops)
      for (int d = 0; d < 3; d++) fsurf[3 * i + d] = scale * (sk * n[d] + gs[d]);
  }
  if (drops) conserve_drops();
}

/* ----------------------------------------------------------------------
   drops conserve: on a closed surface the surface forces sum to zero, but the
   CSF force, with its particle-by-particle errors of curvature and grad sigma,
   does not: a free drop of a few particles propels itself (a resting 63-particle
   drop reaches 0.25 m/s in 0.1 ms, drops thrown off a powder track accelerate at
   1e5 m/s^2).  The bodies are the connected sets of material particles (pairs
   within the kernel's support); a body that holds a solid particle rests on it,
   which takes the net force.  Every free body (liquid only) loses the mean of its
   surface forces: f_i -= m_i sum F / sum m, a uniform acceleration that leaves its
   shape and internal flow alone.  Bodies: union-find over the local pairs, then
   labels (the smallest tag; 0 for solid) exchanged with the ghosts' owners until no
   label changes.  The sums run in tag order over all ranks' free particles, so they
   do not depend on the decomposition.
------------------------------------------------------------------------- */

void PairSLMSurface::conserve_drops()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const double *tk = hub->tk[0];
  double **state = hub->state;
  const tagint *tag = atom->tag;
  const double *xx = atom->x[0];
  auto vol = [tk](int i) { return tk[FixSLM::NTK * i + FixSLM::TK_VOL]; };
  root.resize(nall);
  for (int i = 0; i < nall; i++) root[i] = i;
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  // one byte per atom (0 no material, 1 solid, 2 liquid): the scan of a solid row,
  // most rows of a powder bed, then touches no atom's state
  dkind.resize(nall);
  for (int i = 0; i < nall; i++)
    dkind[i] = vol(i) == 0.0 ? 0 : (state[i][FixSLM::COL_PHASE] < 0.5 ? 1 : 2);
  const unsigned char *kind = dkind.data();
  const double cut2 = hub->kernel.support() * hub->kernel.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (kind[i] == 0) continue;
    // a solid atom links only to liquid ones, a liquid atom to any material
    const unsigned char need = kind[i] == 1 ? 2 : 1;
    const int *jlist = firstneigh[i];
    for (int jj = 0; jj < numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (kind[j] < need) continue;
      const double dx = xx[3 * i] - xx[3 * j], dy = xx[3 * i + 1] - xx[3 * j + 1],
                   dz = xx[3 * i + 2] - xx[3 * j + 2];
      if (dx * dx + dy * dy + dz * dz >= cut2) continue;
      const int a = find(i), b = find(j);
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    }
  }
  // the label of each local body: the smallest of its atoms' (tag; 0 if solid)
  std::vector<double> &body = dbody;
  body.assign(nall, std::numeric_limits<double>::max());
  for (int i = 0; i < nall; i++) {
    const double l = kind[i] != 2 ? 0.0 : static_cast<double>(tag[i]);
    double &b = body[find(i)];
    b = std::min(b, l);
  }
  // exchange with the owners of the ghosts until no body's label changes
  dlab.resize(nall);
  drecv.resize(nall);
  stage = STAGE_DROPS;
  for (int changed = 1; changed;) {
    int local = 0;
    for (int i = 0; i < nall; i++) dlab[i] = body[find(i)];
    for (int i = 0; i < nall; i++) drecv[i] = dlab[i];
    // ghosts learn their owners' labels; owners the ghosts' (min). Without newton
    // every pair with a ghost is also held by the ghost's owner: forward suffices
    comm->forward_comm(this);
    if (force->newton_pair) comm->reverse_comm(this);
    for (int i = 0; i < nall; i++) {
      double &b = body[find(i)];
      if (drecv[i] < b) b = drecv[i], local = 1;
    }
    MPI_Allreduce(&local, &changed, 1, MPI_INT, MPI_MAX, world);
  }

  // the free particles (owned, in a body without solid): label, tag, mass, F
  const double *mass = atom->mass;
  const int *type = atom->type;
  std::vector<double> mine;
  for (int i = 0; i < nlocal; i++) {
    const double l = body[find(i)];
    if (l == 0.0 || vol(i) == 0.0) continue;
    mine.insert(mine.end(), {l, static_cast<double>(tag[i]), mass[type[i]], fsurf[3 * i],
                             fsurf[3 * i + 1], fsurf[3 * i + 2]});
  }
  int nme = static_cast<int>(mine.size()), nprocs = comm->nprocs;
  std::vector<int> counts(nprocs), displs(nprocs, 0);
  MPI_Allgather(&nme, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int p = 1; p < nprocs; p++) displs[p] = displs[p - 1] + counts[p - 1];
  const int ntot = displs[nprocs - 1] + counts[nprocs - 1];
  if (ntot == 0) return;
  std::vector<double> all(ntot);
  MPI_Allgatherv(mine.data(), nme, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                 MPI_DOUBLE, world);
  const int n = ntot / 6;
  std::vector<int> order(n);
  for (int k = 0; k < n; k++) order[k] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return all[6 * a] < all[6 * b] || (all[6 * a] == all[6 * b] && all[6 * a + 1] < all[6 * b + 1]);
  });
  // per body (label): the mean acceleration of its surface forces
  std::vector<std::pair<double, std::array<double, 3>>> mean;
  for (int k = 0; k < n;) {
    const double l = all[6 * order[k]];
    double m = 0.0, F[3] = {0.0, 0.0, 0.0};
    for (; k < n && all[6 * order[k]] == l; k++) {
      const double *e = &all[6 * order[k]];
      m += e[2];
      for (int d = 0; d < 3; d++) F[d] += e[3 + d];
    }
    mean.push_back({l, {F[0] / m, F[1] / m, F[2] / m}});
  }
  double **f = atom->f;
  for (int i = 0; i < nlocal; i++) {
    const double l = body[find(i)];
    if (l == 0.0 || vol(i) == 0.0) continue;
    const auto it = std::lower_bound(mean.begin(), mean.end(), l,
                                     [](const auto &e, double v) { return e.first < v; });
    for (int d = 0; d < 3; d++) f[i][d] -= mass[type[i]] * it->second[d];
  }
}

/* ---------------------------------------------------------------------- */

int PairSLMSurface::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  if (stage == STAGE_DROPS) {
    for (int i = first; i < first + n; i++) buf[m++] = dlab[i];
    return m;
  }
  if (stage == STAGE_SPREAD) {
    for (int i = first; i < first + n; i++)
      for (int k = SD_AW; k < NSD; k++) buf[m++] = sd[i][k];
  } else if (stage == STAGE_COLOUR) {
    for (int i = first; i < first + n; i++)
      for (int k = CA_C; k < CA_MXX; k++) buf[m++] = ca[i][k];
  } else if (stage == STAGE_MOMENT) {
    for (int i = first; i < first + n; i++)
      for (int k = CA_MXX; k < CA_KX; k++) buf[m++] = ca[i][k];
  } else {
    for (int i = first; i < first + n; i++)
      for (int k = 0; k < NSB; k++) buf[m++] = sb[i][k];
  }
  return m;
}

void PairSLMSurface::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  if (stage == STAGE_DROPS) {
    for (int i = 0; i < n; i++) {
      double &r = drecv[list[i]];
      r = std::min(r, buf[m++]);
    }
    return;
  }
  if (stage == STAGE_SPREAD) {
    for (int i = 0; i < n; i++)
      for (int k = SD_AW; k < NSD; k++) sd[list[i]][k] += buf[m++];
  } else if (stage == STAGE_COLOUR) {
    for (int i = 0; i < n; i++)
      for (int k = CA_C; k < CA_MXX; k++) ca[list[i]][k] += buf[m++];
  } else if (stage == STAGE_MOMENT) {
    for (int i = 0; i < n; i++)
      for (int k = CA_MXX; k < CA_KX; k++) ca[list[i]][k] += buf[m++];
  } else {
    for (int i = 0; i < n; i++)
      for (int k = 0; k < NSB; k++) sb[list[i]][k] += buf[m++];
  }
}

// ghosts need the normal, the surface flag and |grad C| of their owners for
// pass 2, and the scatter weight for pass 3
int PairSLMSurface::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  double **state = hub->state;
  int m = 0;
  if (stage == STAGE_DROPS) {
    for (int i = 0; i < n; i++) buf[m++] = dlab[list[i]];
    return m;
  }
  if (stage == STAGE_SPREAD) {
    for (int i = 0; i < n; i++)
      for (int k = SD_K; k < SD_AW; k++) buf[m++] = sd[list[i]][k];
    return m;
  }
  if (stage == STAGE_MOMENT) {
    for (int i = 0; i < n; i++)
      for (int d = 0; d < 3; d++) buf[m++] = ca[list[i]][CA_KX + d];
    return m;
  }
  for (int i = 0; i < n; i++) {
    const double *s = state[list[i]];
    buf[m++] = s[FixSLM::COL_NX];
    buf[m++] = s[FixSLM::COL_NY];
    buf[m++] = s[FixSLM::COL_NZ];
    buf[m++] = s[FixSLM::COL_SURF];
    buf[m++] = s[FixSLM::COL_DELTA];
  }
  return m;
}

void PairSLMSurface::unpack_forward_comm(int n, int first, double *buf)
{
  double **state = hub->state;
  int m = 0;
  if (stage == STAGE_DROPS) {
    for (int i = first; i < first + n; i++) drecv[i] = std::min(drecv[i], buf[m++]);
    return;
  }
  if (stage == STAGE_SPREAD) {
    for (int i = first; i < first + n; i++)
      for (int k = SD_K; k < SD_AW; k++) sd[i][k] = buf[m++];
    return;
  }
  if (stage == STAGE_MOMENT) {
    for (int i = first; i < first + n; i++)
      for (int d = 0; d < 3; d++) ca[i][CA_KX + d] = buf[m++];
    return;
  }
  for (int i = first; i < first + n; i++) {
    double *s = state[i];
    s[FixSLM::COL_NX] = buf[m++];
    s[FixSLM::COL_NY] = buf[m++];
    s[FixSLM::COL_NZ] = buf[m++];
    s[FixSLM::COL_SURF] = buf[m++];
    s[FixSLM::COL_DELTA] = buf[m++];
  }
}

double PairSLMSurface::memory_usage()
{
  return static_cast<double>(nmax) * (NCA + NSB + NSD) * sizeof(double);
}
