/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/conduction (see doc/pair_slm_conduction.md)
------------------------------------------------------------------------- */

#include "pair_slm_conduction.h"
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
#include <cmath>
#include <string>

using namespace LAMMPS_NS;

PairSLMConduction::PairSLMConduction(LAMMPS *lmp) :
    PairSLM(lmp, "slm/conduction"), image(1), hcond(0.0), narrow(0), rowmem(nullptr), row(nullptr),
    sg(nullptr), ncs(0), nmax(0)
{
  comm_forward = NSG;
  comm_reverse = R_TZ - R_C + 1;
  kcond.h = 0.0;    // set by init_style
}

PairSLMConduction::~PairSLMConduction()
{
  memory->destroy(rowmem);
  memory->destroy(sg);
}

/* ----------------------------------------------------------------------
   pair_style slm/conduction [surface image|none] [h H]
------------------------------------------------------------------------- */

void PairSLMConduction::settings(int narg, char **arg)
{
  const std::string ctx = "Pair style slm/conduction";
  image = 1;
  hcond = 0.0;
  int iarg = 0;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "surface") {
      image = SLM::choice(lmp, ctx, kw, v, {"none", "image"});
    } else if (kw == "h") {
      if (!v) error->all(FLERR, "{}: keyword h needs a value", ctx);
      hcond = SLM::number(lmp, ctx, kw, v);
      if (!(hcond > 0.0)) error->all(FLERR, "{}: keyword h {} must be > 0", ctx, v);
    } else {
      error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
    }
    iarg += 2;
  }
}

void PairSLMConduction::init_style()
{
  PairSLM::init_style();
  flat_surface_tables();
  // a narrower kernel for the exchange only: the colour, the surface geometry and
  // the neighbour list stay those of fix slm's h (so the colour sums are still
  // shared with pair slm/surface and fix slm/shift)
  const double h = hub->kernel.h;
  if (hcond > h * (1.0 + 1e-12))
    error->all(FLERR, "Pair style slm/conduction: keyword h {} must not exceed the smoothing "
               "length h = {} of fix slm (the neighbour list's support)", hcond, h);
  narrow = hcond > 0.0 && hcond < h * (1.0 - 1e-12);
  kcond = hub->kernel;
  if (narrow) kcond.set(hcond, domain->dimension);
}

/* ----------------------------------------------------------------------
   dH_i/dt += sum_j m_j/(rho_i rho_j) 4 chi_i chi_j/(chi_i+chi_j) (T_i-T_j) F_ij
   F_ij = r dW/dr / (r^2 + eta^2), eta = 0.1 h
   surface image: a pair of near-surface particles also exchanges F(r'), r' the
   distance from i to the mirror image of j in the free surface: r'^2 =
   |r_ij|^2 - (r_ij.n)^2 + (s_i + s_j)^2 with n the mean outward normal of the
   two and s their depths.  On a flat surface this is the conduction sum of the
   even (adiabatic) continuation of T, the image of j having j's temperature; it
   is a symmetric exchange between i and j, so energy is conserved exactly.
   Depth and normal come from the colour C = sum_j V_j W_ij over all material
   (as pair slm/surface), summed in the same loop as the plain exchange; a
   particle is "near" while C is below the colour of the third layer of a flat
   lattice surface (depth < 2.5 dx: an image lies 2s above its particle and the
   support is 3 dx at h = 1.5 dx).  The images then need a second loop over the
   rows of near-surface particles only.
------------------------------------------------------------------------- */

void PairSLMConduction::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  hub->ensure_ghosts();
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(rowmem);
    memory->destroy(sg);
    // 8 doubles of slack to start the rows on a cache line
    memory->create(rowmem, (bigint) nmax * NROW + 8, "slm/conduction:row");
    memory->create(sg, (bigint) nmax * NSG, "slm/conduction:sg");
    row = SLM::cache_aligned(rowmem);
  }
  const double *tk = hub->tk[0];
  const double *xx = atom->x[0];
  for (int i = 0; i < nall; i++) {
    double *r = row + (bigint) NROW * i;
    const double *t = tk + FixSLM::NTK * i;
    r[R_X] = xx[3 * i];
    r[R_Y] = xx[3 * i + 1];
    r[R_Z] = xx[3 * i + 2];
    r[R_T] = t[FixSLM::TK_T];
    r[R_K] = t[FixSLM::TK_K];
    r[R_V] = t[FixSLM::TK_VOL];
    r[R_IRHO] = t[FixSLM::TK_IRHO];
    for (int k = R_C; k < NROW; k++) r[k] = 0.0;
  }
  const int tens = image && hub->want_tensile;
  loop(tens);
  // the exchanges owned by ghosts go home with the hub's reverse exchange of dH/dt
  double *dHdt = hub->dHdt;
  const int nsum = force->newton_pair ? nall : nlocal;
  for (int i = 0; i < nsum; i++) dHdt[i] += row[(bigint) NROW * i + R_DH];
  if (!image) return;

  ncs = tens ? R_TZ - R_C + 1 : R_GZ - R_C + 1;
  if (force->newton_pair) comm->reverse_comm(this);
  // the same sums as pass 1 of pair slm/surface and as fix slm/shift's: they
  // need not repeat them
  hub->colour = row + R_C;
  hub->colour_stride = NROW;
  hub->colour_list = list;
  hub->colour_tensile = tens ? R_TX - R_C : -1;
  const int *type = atom->type;
  for (int i = 0; i < nlocal; i++) {
    const double *c = row + (bigint) NROW * i;
    double *s = sg + (bigint) NSG * i;
    s[SG_S] = -1.0;
    s[SG_NX] = s[SG_NY] = s[SG_NZ] = 0.0;
    const int t = type[i];
    if (c[R_V] == 0.0 || ctab[t].size() < 3) continue;
    if (!(c[R_C] < ctab[t][2])) continue;
    const double g = std::sqrt(c[R_GX] * c[R_GX] + c[R_GY] * c[R_GY] + c[R_GZ] * c[R_GZ]);
    if (!SLM::has_normal(g, hub->h)) continue;    // no surface plane
    s[SG_S] = SLM::depth_from_colour(ctab[t], dxt[t], c[R_C]);
    // grad C points into the material: the outward normal is its opposite
    s[SG_NX] = -c[R_GX] / g;
    s[SG_NY] = -c[R_GY] / g;
    s[SG_NZ] = -c[R_GZ] / g;
  }
  comm->forward_comm(this);
  images();
}

/* ----------------------------------------------------------------------
   the pair loop: all it reads of j is the first cache line of j's row, all it
   adds to j the second.  Per pair, with kbar = 4 chi_i chi_j / (chi_i + chi_j),
   g = kbar (T_i - T_j) r W'(r) / (r^2 + eta^2); dH_i += g V_j / rho_i and
   dH_j -= g V_i / rho_j.  One division per pair serves both 1/(r ((chi_i +
   chi_j)(r^2 + eta^2))) terms: W'/r for the colour gradient and the exchange.
------------------------------------------------------------------------- */

SLM_HOT void PairSLMConduction::loop(int tens)
{
  if (narrow) {
    if (!image)
      eval<0, 0, 1>();
    else if (tens)
      eval<1, 1, 1>();
    else
      eval<1, 0, 1>();
  } else if (!image)
    eval<0, 0, 0>();
  else if (tens)
    eval<1, 1, 0>();
  else
    eval<1, 0, 0>();
}

template <int IMAGE, int TENSILE, int NARROW> void PairSLMConduction::eval()
{
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;    // a local copy: no aliasing with the rows
  // NARROW: the exchange on kernel kc (support inside kern's); the colour on kern
  const SLM::CubicSpline kc = kcond;
  const double eta2 = 0.01 * kc.h * kc.h;
  const double cutc2 = kc.support() * kc.support();
  // without images nothing beyond the exchange's support is summed
  const double cut2 = IMAGE ? kern.support() * kern.support() : cutc2;
  const double w0 = kern.w(0.0);
  double *const rw = row;    // a local: the compiler need not reload it after stores
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  // per row, the neighbours inside the support in three stages: select them,
  // then their kernel values and the pair's one division in a loop without
  // dependences between pairs (sqrt and division pipeline, and vectorise),
  // then the sums
  double *const sdx = scratch.columns(inum, ilist, numneigh, NSCR);
  const int jmax = scratch.len;
  double *const sdy = sdx + jmax, *const sdz = sdy + jmax;
  double *const sr = sdz + jmax, *const sk = sr + jmax, *const sw = sk + jmax;
  double *const swr = sw + jmax, *const sgk = swr + jmax;
  double *const sj = sgk + jmax;    // j, as a double (exact below 2^53)

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    double *const ri = rw + (bigint) NROW * i;
    const double ki = ri[R_K];
    const double Vi = ri[R_V];
    // no conductivity: no exchange, but the particle's material still counts in
    // the colour of its neighbours
    if (ki == 0.0 && (!IMAGE || Vi == 0.0)) continue;
    const double Ti = ri[R_T];
    const double xi = ri[R_X], yi = ri[R_Y], zi = ri[R_Z];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    int n = 0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *rj = rw + (bigint) NROW * j;
      const double dx = xi - rj[R_X], dy = yi - rj[R_Y], dz = zi - rj[R_Z];
      const double rsq = dx * dx + dy * dy + dz * dz;
      sdx[n] = dx;
      sdy[n] = dy;
      sdz[n] = dz;
      sr[n] = rsq;
      sk[n] = rj[R_K];    // 0 without material: no exchange
      sj[n] = j;
      n += rsq < cut2;    // no branch to mispredict in the skin
    }
    // gk = 4 chi_i chi_j r W' / ((chi_i + chi_j)(r^2 + eta^2)), the exchange per
    // unit temperature difference; wr = W'/r for the colour gradient
    for (int k = 0; k < n; k++) {
      const double rsq = sr[k];
      const double r = std::sqrt(rsq);
      const double dw = kern.dwdr_inside(r);
      const double kj = sk[k];
      if (!IMAGE) {
        const double dwc = NARROW ? kc.dwdr_inside(r) : dw;
        sgk[k] = 4.0 * ki * kj * r * dwc / ((ki + kj) * (rsq + eta2));
        continue;
      }
      // coincident particles have no direction, and two without conductivity
      // exchange nothing: safe factors keep the one division finite
      const double rs = r > 0.0 ? r : 1.0;
      const double ks = ki + kj > 0.0 ? ki + kj : 1.0;
      if (NARROW) {
        // two divisions: W'/r of kern for the colour, the exchange on kc (zero
        // outside its support)
        const double dwc = rsq < cutc2 ? kc.dwdr_inside(r) : 0.0;
        swr[k] = dw / rs;
        sgk[k] = 4.0 * ki * kj * r * dwc / (ks * (rsq + eta2));
      } else {
        const double kr = ks * (rsq + eta2);
        const double inv = 1.0 / (rs * kr);
        swr[k] = dw * kr * inv;
        sgk[k] = 4.0 * ki * kj * r * dw * rs * inv;
      }
      sw[k] = kern.w_inside(r);
    }
    double acc = 0.0, Ci = 0.0, gxi = 0.0, gyi = 0.0, gzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
    for (int k = 0; k < n; k++) {
      const int j = static_cast<int>(sj[k]);
      double *const rj = rw + (bigint) NROW * j;
      const double dx = sdx[k], dy = sdy[k], dz = sdz[k];
      const double Vj = rj[R_V];
      const bool jown = newton_pair || j < nlocal;
      const double g = sgk[k] * (Ti - rj[R_T]);
      acc += g * Vj;
      if (!IMAGE) {
        if (jown) rj[R_DH] -= g * Vi * rj[R_IRHO];
        continue;
      }
      const double W = sw[k], wr = swr[k];
      Ci += Vj * W;
      gxi += Vj * wr * dx;
      gyi += Vj * wr * dy;
      gzi += Vj * wr * dz;
      if (TENSILE) {
        const double W2 = W * W, vw = Vj * wr * W2 * W2;
        txi += vw * dx;
        tyi += vw * dy;
        tzi += vw * dz;
      }
      if (jown) {
        const double vi = Vi * wr;
        rj[R_DH] -= g * Vi * rj[R_IRHO];
        rj[R_C] += Vi * W;
        rj[R_GX] -= vi * dx;
        rj[R_GY] -= vi * dy;
        rj[R_GZ] -= vi * dz;
        if (TENSILE) {
          const double W2 = W * W, vw = vi * W2 * W2;
          rj[R_TX] -= vw * dx;
          rj[R_TY] -= vw * dy;
          rj[R_TZ] -= vw * dz;
        }
      }
    }
    ri[R_DH] += acc * ri[R_IRHO];
    if (IMAGE) {
      ri[R_C] += Vi * w0 + Ci;
      ri[R_GX] += gxi;
      ri[R_GY] += gyi;
      ri[R_GZ] += gzi;
      if (TENSILE) {
        ri[R_TX] += txi;
        ri[R_TY] += tyi;
        ri[R_TZ] += tzi;
      }
    }
  }
}

// the image exchanges: rows of near-surface particles only (both ends of an
// image pair are near the surface, so its row is one of theirs).  Staged like
// the pair loop: select the image pairs (a byte per atom says "near"), then
// their square roots, kernel values and divisions without dependences between
// pairs, then the sums.  Pairs that exchange exactly nothing (equal
// temperatures, as in a cold powder bed, or no conductivity) are left out: the
// sums are the same to the bit, but for the sign of a zero
SLM_HOT void PairSLMConduction::images()
{
  const double *tk = hub->tk[0];
  const double *xx = atom->x[0];
  double *dHdt = hub->dHdt;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = kcond;    // the exchange's kernel
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  if (near.size() < static_cast<size_t>(nall)) near.resize(nall);
  unsigned char *const nr = near.data();
  for (int i = 0; i < nall; i++) nr[i] = !(sg[(bigint) NSG * i + SG_S] < 0.0);
  double *const sj = scratch.columns(inum, ilist, numneigh, NIMG);
  const int jmax = scratch.len;
  double *const sdx = sj + jmax, *const sdy = sdx + jmax, *const sdz = sdy + jmax;
  double *const srsq = sdz + jmax, *const snx = srsq + jmax, *const sny = snx + jmax;
  double *const snz = sny + jmax, *const ssn = snz + jmax, *const stj = ssn + jmax;
  double *const skj = stj + jmax, *const sisq = skj + jmax, *const skeep = sisq + jmax;
  double *const sgk = skeep + jmax;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (!nr[i]) continue;
    const double *gi = sg + (bigint) NSG * i;
    const double *ti = tk + FixSLM::NTK * i;
    const double ki = ti[FixSLM::TK_K];
    if (ki == 0.0) continue;
    const double Ti = ti[FixSLM::TK_T];
    const double Vi = ti[FixSLM::TK_VOL];
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const double si = gi[SG_S], nxi = gi[SG_NX], nyi = gi[SG_NY], nzi = gi[SG_NZ];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    // near-surface partners inside the support that exchange heat (no branch on
    // the distance: the skin's pairs would mispredict)
    int n = 0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!nr[j]) continue;
      const double *gj = sg + (bigint) NSG * j;
      const double *tj = tk + FixSLM::NTK * j;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double Tj = tj[FixSLM::TK_T], kj = tj[FixSLM::TK_K];
      sj[n] = j;
      sdx[n] = dx;
      sdy[n] = dy;
      sdz[n] = dz;
      srsq[n] = rsq;
      snx[n] = nxi + gj[SG_NX];
      sny[n] = nyi + gj[SG_NY];
      snz[n] = nzi + gj[SG_NZ];
      ssn[n] = si + gj[SG_S];
      stj[n] = Tj;
      skj[n] = kj;
      n += (rsq < cut2) & (Tj != Ti) & (kj != 0.0);
    }
    // the image distance: r'^2 = r^2 - (r.n)^2 + (s_i + s_j)^2 along the mean
    // normal, never below r^2: where the depths are shorter than the pair's
    // separation along n (curved surfaces, grains) the mirror image would come
    // closer than j itself, and a pair just outside the support (on a lattice,
    // exactly at it, kept or not by round-off) would exchange heat through its
    // image; normals more than 120 degrees apart (the faces of a thin sheet) have
    // no common plane
    for (int k = 0; k < n; k++) {
      const double nx = snx[k], ny = sny[k], nz = snz[k];
      const double nl = std::sqrt(nx * nx + ny * ny + nz * nz);
      const double rn = (sdx[k] * nx + sdy[k] * ny + sdz[k] * nz) / nl, sn = ssn[k];
      const double isq = std::max(srsq[k], srsq[k] - rn * rn + sn * sn);
      sisq[k] = isq;
      skeep[k] = (nl > 1.0) & (isq < cut2);
    }
    int m = 0;
    for (int k = 0; k < n; k++) {
      sj[m] = sj[k];
      sisq[m] = sisq[k];
      stj[m] = stj[k];
      skj[m] = skj[k];
      m += skeep[k] != 0.0;
    }
    n = m;
    for (int k = 0; k < n; k++) {
      const double isq = sisq[k], kj = skj[k];
      const double r = std::sqrt(isq);
      sgk[k] = 4.0 * ki * kj * (Ti - stj[k]) * r * kern.dwdr(r) / ((ki + kj) * (isq + eta2));
    }
    double acc = 0.0;
    for (int k = 0; k < n; k++) {
      const int j = static_cast<int>(sj[k]);
      const double *tj = tk + FixSLM::NTK * j;
      const double g = sgk[k];
      acc += g * tj[FixSLM::TK_VOL];
      if (newton_pair || j < nlocal) dHdt[j] -= g * Vi * tj[FixSLM::TK_IRHO];
    }
    dHdt[i] += acc * ti[FixSLM::TK_IRHO];
  }
}

/* ---------------------------------------------------------------------- */

int PairSLMConduction::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < NSG; k++) buf[m++] = sg[(bigint) NSG * list[i] + k];
  return m;
}

void PairSLMConduction::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < NSG; k++) sg[(bigint) NSG * i + k] = buf[m++];
}

int PairSLMConduction::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < ncs; k++) buf[m++] = row[(bigint) NROW * i + R_C + k];
  return m;
}

void PairSLMConduction::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < ncs; k++) row[(bigint) NROW * list[i] + R_C + k] += buf[m++];
}

double PairSLMConduction::memory_usage()
{
  return static_cast<double>(nmax) * (NROW + NSG) * sizeof(double);
}
