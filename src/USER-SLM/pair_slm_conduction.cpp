/* ----------------------------------------------------------------------
   USER-SLM: pair style slm/conduction (see doc/pair_slm_conduction.md)
------------------------------------------------------------------------- */

#include "pair_slm_conduction.h"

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

#include <cmath>
#include <string>

using namespace LAMMPS_NS;

PairSLMConduction::PairSLMConduction(LAMMPS *lmp) :
    PairSLM(lmp, "slm/conduction"), image(1), cs(nullptr), sg(nullptr), nmax(0)
{
  comm_forward = NSG;
  comm_reverse = NCS;
}

PairSLMConduction::~PairSLMConduction()
{
  memory->destroy(cs);
  memory->destroy(sg);
}

/* ----------------------------------------------------------------------
   pair_style slm/conduction [surface image|none]
------------------------------------------------------------------------- */

void PairSLMConduction::settings(int narg, char **arg)
{
  const std::string ctx = "Pair style slm/conduction";
  image = 1;
  int iarg = 0;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "surface") {
      image = SLM::choice(lmp, ctx, kw, v, {"none", "image"});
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
  if (!image) {
    eval<0>();
    return;
  }
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(cs);
    memory->destroy(sg);
    memory->create(cs, (bigint) nmax * NCS, "slm/conduction:cs");
    memory->create(sg, (bigint) nmax * NSG, "slm/conduction:sg");
  }
  for (bigint k = 0; k < (bigint) nall * NCS; k++) cs[k] = 0.0;
  eval<1>();
  if (force->newton_pair) comm->reverse_comm(this);
  // the same sums as pass 1 of pair slm/surface: it need not repeat them
  hub->colour = cs;
  hub->colour_stride = NCS;
  hub->colour_list = list;
  const double *tk = hub->tk[0];
  const int *type = atom->type;
  for (int i = 0; i < nlocal; i++) {
    const double *c = cs + (bigint) NCS * i;
    double *s = sg + (bigint) NSG * i;
    s[SG_S] = -1.0;
    s[SG_NX] = s[SG_NY] = s[SG_NZ] = 0.0;
    const int t = type[i];
    if (tk[FixSLM::NTK * i + FixSLM::TK_VOL] == 0.0 || ctab[t].size() < 3) continue;
    if (!(c[CS_C] < ctab[t][2])) continue;
    const double g = std::sqrt(c[CS_GX] * c[CS_GX] + c[CS_GY] * c[CS_GY] + c[CS_GZ] * c[CS_GZ]);
    if (!(g > 0.0)) continue;    // a lone particle: no surface plane
    s[SG_S] = SLM::depth_from_colour(ctab[t], dxt[t], c[CS_C]);
    // grad C points into the material: the outward normal is its opposite
    s[SG_NX] = -c[CS_GX] / g;
    s[SG_NY] = -c[CS_GY] / g;
    s[SG_NZ] = -c[CS_GZ] / g;
  }
  comm->forward_comm(this);
  images();
}

template <int IMAGE> void PairSLMConduction::eval()
{
  const double *tk = hub->tk[0];    // rows are contiguous: index by NTK*i
  const double *xx = atom->x[0];
  double *dHdt = hub->dHdt;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;    // a local copy: no aliasing with dHdt
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();
  const double w0 = kern.w(0.0);
  double *const csw = cs;    // a local: the compiler need not reload it after stores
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
    const double Vi = ti[FixSLM::TK_VOL];
    // no conductivity: no exchange, but the particle's material still counts in
    // the colour of its neighbours
    if (ki == 0.0 && (!IMAGE || Vi == 0.0)) continue;
    const double Ti = ti[FixSLM::TK_T];
    const double xi = xx[3 * i], yi = xx[3 * i + 1], zi = xx[3 * i + 2];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double acc = 0.0, Ci = 0.0, gxi = 0.0, gyi = 0.0, gzi = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      const double *tj = tk + FixSLM::NTK * j;
      const double kj = tj[FixSLM::TK_K];    // 0 without material: g = 0
      const double Vj = tj[FixSLM::TK_VOL];
      const double r = std::sqrt(rsq);
      const double dw = kern.dwdr_inside(r);
      const double g = ki == 0.0 ? 0.0 : 4.0 * ki * kj * (Ti - tj[FixSLM::TK_T]) * r * dw /
          ((ki + kj) * (rsq + eta2));
      acc += g * Vj;
      const bool jown = newton_pair || j < nlocal;
      if (jown) dHdt[j] -= g * Vi * tj[FixSLM::TK_IRHO];
      if (IMAGE) {
        // (a particle without material has V = 0 and adds nothing; coincident
        // particles have no direction)
        const double W = kern.w_inside(r), wr = rsq > 0.0 ? dw / r : 0.0;
        Ci += Vj * W;
        gxi += Vj * wr * dx;
        gyi += Vj * wr * dy;
        gzi += Vj * wr * dz;
        if (jown) {
          double *cj = csw + (bigint) NCS * j;
          cj[CS_C] += Vi * W;
          cj[CS_GX] -= Vi * wr * dx;
          cj[CS_GY] -= Vi * wr * dy;
          cj[CS_GZ] -= Vi * wr * dz;
        }
      }
    }
    dHdt[i] += acc * ti[FixSLM::TK_IRHO];
    if (IMAGE) {
      double *ci = csw + (bigint) NCS * i;
      ci[CS_C] += Vi * w0 + Ci;
      ci[CS_GX] += gxi;
      ci[CS_GY] += gyi;
      ci[CS_GZ] += gzi;
    }
  }
}

// the image exchanges: rows of near-surface particles only (both ends of an
// image pair are near the surface, so its row is one of theirs)
void PairSLMConduction::images()
{
  const double *tk = hub->tk[0];
  const double *xx = atom->x[0];
  double *dHdt = hub->dHdt;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;
  const double eta2 = 0.01 * kern.h * kern.h;
  const double cut2 = kern.support() * kern.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *gi = sg + (bigint) NSG * i;
    if (gi[SG_S] < 0.0) continue;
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
      const double *gj = sg + (bigint) NSG * j;
      if (gj[SG_S] < 0.0) continue;
      const double dx = xi - xx[3 * j], dy = yi - xx[3 * j + 1], dz = zi - xx[3 * j + 2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2) continue;
      double nx = gi[SG_NX] + gj[SG_NX], ny = gi[SG_NY] + gj[SG_NY], nz = gi[SG_NZ] + gj[SG_NZ];
      const double nl = std::sqrt(nx * nx + ny * ny + nz * nz);
      // normals more than 120 degrees apart (the faces of a thin sheet): no common plane
      if (!(nl > 1.0)) continue;
      const double rn = (dx * nx + dy * ny + dz * nz) / nl, sn = gi[SG_S] + gj[SG_S];
      const double isq = rsq - rn * rn + sn * sn;
      if (isq >= cut2) continue;
      const double *tj = tk + FixSLM::NTK * j;
      const double kj = tj[FixSLM::TK_K];
      const double ri = std::sqrt(isq);
      const double g = 4.0 * ki * kj * (Ti - tj[FixSLM::TK_T]) * ri * kern.dwdr(ri) /
          ((ki + kj) * (isq + eta2));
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
    for (int k = 0; k < NCS; k++) buf[m++] = cs[(bigint) NCS * i + k];
  return m;
}

void PairSLMConduction::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < NCS; k++) cs[(bigint) NCS * list[i] + k] += buf[m++];
}

double PairSLMConduction::memory_usage()
{
  return static_cast<double>(nmax) * (NCS + NSG) * sizeof(double);
}
