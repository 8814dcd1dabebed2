/* ----------------------------------------------------------------------
   USER-SLM: fix slm/shift (see doc/fix_slm_shift.md)
------------------------------------------------------------------------- */

#include "fix_slm_shift.h"

#include "slm_args.h"
#include "slm_restart.h"
#include "slm_rows.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr const char *CTX = "Fix slm/shift";

/* ----------------------------------------------------------------------
   fix ID group slm/shift [coefficient A] [tensile R] [limit L] [surface C]
                              [speed local|max]
------------------------------------------------------------------------- */

FixSLMShift::FixSLMShift(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), hub(nullptr), list(nullptr), coef(4.0), tensile(0.5), cap(0.1),
    csurf(0.85), speed_max(0), dr(nullptr), registered(0), g(nullptr), rowmem(nullptr),
    row(nullptr), colour(nullptr), nmax(0), nrev(NG), last_max(0.0), last_count(0), last_capped(0)
{
  int iarg = 3;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "speed") {
      speed_max = SLM::choice(lmp, CTX, kw, v, {"local", "max"});
      iarg += 2;
      continue;
    }
    if (kw != "coefficient" && kw != "tensile" && kw != "limit" && kw != "surface")
      error->all(FLERR, "{}: unknown keyword '{}'", CTX, kw);
    const double val = SLM::number(lmp, CTX, kw, v);
    if (kw == "coefficient") {
      if (!(val > 0.0)) error->all(FLERR, "{}: keyword coefficient value {} must be > 0", CTX, v);
      coef = val;
    } else if (kw == "tensile") {
      if (val < 0.0) error->all(FLERR, "{}: keyword tensile value {} must be >= 0", CTX, v);
      tensile = val;
    } else if (kw == "limit") {
      if (!(val > 0.0 && val <= 0.5))
        error->all(FLERR, "{}: keyword limit value {} must be in (0,0.5] particle spacings",
                   CTX, v);
      cap = val;
    } else {
      if (!(val > 0.0 && val < 1.0))
        error->all(FLERR, "{}: keyword surface value {} (a colour) must be in (0,1)", CTX, v);
      csurf = val;
    }
    iarg += 2;
  }
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  comm_reverse = NG;
  comm_forward = 1;
  peratom_flag = 1;
  size_peratom_cols = 3;
  peratom_freq = 1;
  restart_peratom = 1;
  hub = FixSLM::find(lmp, CTX);
  hub->check_subgroup(this, CTX);
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
  registered = 1;
}

FixSLMShift::~FixSLMShift()
{
  if (registered) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(dr);
  memory->destroy(g);
  memory->destroy(rowmem);
  memory->destroy(colour);
}

int FixSLMShift::setmask()
{
  return POST_INTEGRATE | END_OF_STEP;
}

void FixSLMShift::init()
{
  // the free-surface projection needs the colour and normal of pair slm/surface
  if (!force->pair || !force->pair_match("^slm/surface", 0))
    error->all(FLERR, "{} requires pair style slm/surface (alone or in hybrid/overlay): "
               "it provides the colour and the surface normal", CTX);
  // the pair's half list (a copy of it), built when the pair's is
  neighbor->add_request(this);
  // pair slm/conduction then sums the tensile term with the colour (the hub
  // clears the request in its own init, which comes first)
  if (tensile > 0.0) hub->want_tensile = 1;
}

void FixSLMShift::init_list(int, NeighList *ptr)
{
  list = ptr;
}

/* ----------------------------------------------------------------------
   the shift found at the end of the last step, applied after this step's
   drift and before its force evaluation: every force evaluation then sees
   positions of one time level, as without shifting, so run N; run M and a
   restart in between (dr is per-atom restart data) give run N+M exactly.
   A particle that froze in this step's integration stays where it is.
------------------------------------------------------------------------- */

void FixSLMShift::post_integrate()
{
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double **state = hub->state;
  for (int i = 0; i < nlocal; i++) {
    if ((mask[i] & groupbit) && state[i][FixSLM::COL_PHASE] > 0.5)
      for (int k = 0; k < 3; k++) x[i][k] += dr[i][k];
    dr[i][0] = dr[i][1] = dr[i][2] = 0.0;
  }
}

/* ----------------------------------------------------------------------
   after the step, with the positions and volumes of its force evaluation
   (ghosts current), the shift of every liquid particle i of the group,
     dr_i = -A h U dt sum_j V_j [1 + R (W_ij/W(dp_i))^4] grad_i W_ij,
   dp_i = V_i^(1/dim) (Sun et al. 2017).  U = |v_i| by default; the largest
   liquid speed with speed max, which lets one fast particle shift the whole
   melt.  R = 0.5 rather than their 0.2: with the cubic spline at h = 1.5 dx
   liquid pairs up with the solid at the pool's walls and freezes there,
   doubly dense (the coarse spot-melting pool became a crater).  The
   component along n_i is removed where the smallest colour over i and its
   neighbours is below C_s - 0.05, and in part up to C_s + 0.05: a free
   surface is not a concentration gradient to be levelled (C_s = 0.85 sits
   between the 0.735 of a flat surface's top layer and the 0.9 a disordered
   interior reaches).  |dr_i| <= L dp_i.  Velocities, masses and enthalpies
   stay: momentum, energy and mass are untouched.
------------------------------------------------------------------------- */

void FixSLMShift::end_of_step()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton_pair = force->newton_pair;
  if (atom->nmax > nmax) {
    memory->destroy(rowmem);
    memory->destroy(g);
    memory->destroy(colour);
    nmax = atom->nmax;
    memory->create(colour, nmax, "slm/shift:colour");
    memory->create(g, (bigint) nmax * NG, "slm/shift:g");
    // 8 doubles of slack to start the rows on a cache line
    memory->create(rowmem, (bigint) nmax * NR + 8, "slm/shift:row");
    row = SLM::cache_aligned(rowmem);
  }

  const int dim = domain->dimension;
  const SLM::CubicSpline kern = hub->kernel;
  const double *xx = atom->x[0];
  const double *tk = hub->tk[0];
  double **state = hub->state;
  const int *mask = atom->mask;
  // dr is zero here: post_integrate consumed it, new and migrated atoms bring 0
  auto spacing = [dim](double vol) {
    return dim == 3 ? std::cbrt(vol) : (dim == 2 ? std::sqrt(vol) : vol);
  };
  // the colour of pair slm/surface, owned -> ghost: the free-surface test
  for (int i = 0; i < nlocal; i++) colour[i] = state[i][FixSLM::COL_C];
  comm->forward_comm(this);
  // one cache line per atom, owned and ghost, with all a pair reads of j:
  // position, volume, colour and 1/W(dp) for the movers (liquid atoms of the
  // group), 0 for the others, which only contribute to the sums
  for (int i = 0; i < nall; i++) {
    double *r = row + (bigint) NR * i;
    const double vol = tk[FixSLM::NTK * i + FixSLM::TK_VOL];
    const bool mover = vol > 0.0 && (mask[i] & groupbit) && state[i][FixSLM::COL_PHASE] > 0.5;
    for (int k = 0; k < 3; k++) r[R_X + k] = xx[3 * i + k];
    r[R_V] = vol;
    r[R_DP] = mover ? spacing(vol) : 0.0;
    r[R_IW] = mover ? 1.0 / kern.w(r[R_DP]) : 0.0;
    r[R_C] = colour[i];
    double *gi = g + (bigint) NG * i;
    gi[0] = gi[1] = gi[2] = 0.0;
    gi[3] = colour[i];    // min over self and neighbours
  }

  // pair slm/conduction (surface images) has summed grad C, and with the
  // tensile term sum_j V_j W_ij^4 grad_i W_ij, over the pairs of this force
  // evaluation: g_i = grad C_i + R W(dp_i)^-4 T_i needs no kernel sums here
  const bool shared = hub->colour && (tensile == 0.0 || hub->colour_tensile >= 0);
  nrev = shared ? 1 : NG;
  if (shared)
    surface_min();
  else
    gradient_sums();
  if (newton_pair) comm->reverse_comm(this);

  const double dt = update->dt;
  double **v = atom->v;
  auto speed_of = [&](int i) {
    return std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
  };
  double umax = 0.0;
  if (speed_max) {
    for (int i = 0; i < nlocal; i++)
      if (row[(bigint) NR * i + R_IW] != 0.0) umax = std::max(umax, speed_of(i));
    MPI_Allreduce(MPI_IN_PLACE, &umax, 1, MPI_DOUBLE, MPI_MAX, world);
  }
  double local_max = 0.0;
  bigint count = 0, capped = 0;
  const double *cr = hub->colour;
  const int nc = hub->colour_stride, ct = hub->colour_tensile;
  for (int i = 0; i < nlocal; i++) {
    const double wi = row[(bigint) NR * i + R_IW];
    if (wi == 0.0) continue;    // solids stay put
    double *gi = g + (bigint) NG * i;
    if (shared) {
      const double *c = cr + (bigint) nc * i;
      const double w2 = wi * wi, rw4 = tensile * w2 * w2;
      for (int k = 0; k < 3; k++)
        gi[k] = c[FixSLM::CR_GX + k] + (tensile == 0.0 ? 0.0 : rw4 * c[ct + k]);
    }
    const double *s = state[i];
    const double fac = -coef * kern.h * (speed_max ? umax : speed_of(i)) * dt;
    double d[3] = {fac * gi[0], fac * gi[1], fac * gi[2]};
    // the projection ramps in over a colour band of 0.1 around C_s, so that
    // round-off in C cannot flip it
    const double wproj = std::min(1.0, std::max(0.0, (csurf + 0.05 - gi[3]) * 10.0));
    if (wproj > 0.0) {
      const double *n = s + FixSLM::COL_NX;
      const double dn = wproj * (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
      for (int k = 0; k < 3; k++) d[k] -= dn * n[k];
    }
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len == 0.0) continue;
    // an overflowed or undefined sum would put NaN into x (LAMMPS then only says
    // "Non-numeric atom coords"): name the particle where the flow broke down
    if (!std::isfinite(len))
      error->one(FLERR,
                 "{}: shift of atom {} is not finite (speed {} m/s, dt {} s, "
                 "gradient sum {} {} {}): the flow has blown up",
                 CTX, atom->tag[i], speed_of(i), dt, gi[0], gi[1], gi[2]);
    const double lim = cap * row[(bigint) NR * i + R_DP];
    double scale = 1.0;
    if (len > lim) {
      scale = lim / len;
      capped++;
    }
    for (int k = 0; k < dim; k++) dr[i][k] = scale * d[k];
    local_max = std::max(local_max, scale * len);
    count++;
  }
  MPI_Allreduce(&local_max, &last_max, 1, MPI_DOUBLE, MPI_MAX, world);
  bigint loc[2] = {count, capped}, tot[2];
  MPI_Allreduce(loc, tot, 2, MPI_LMP_BIGINT, MPI_SUM, world);
  last_count = tot[0];
  last_capped = tot[1];
}

// the kernel sums g_i of the shift, over this fix's own list
SLM_HOT void FixSLMShift::gradient_sums()
{
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const SLM::CubicSpline kern = hub->kernel;
  const double cut2 = kern.support() * kern.support();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  const double *const rw = row;
  double *const gw = g;    // locals: the compiler need not reload them after stores
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double *ri = rw + (bigint) NR * i;
    const double Vi = ri[R_V];
    if (Vi == 0.0) continue;    // no material
    const double wi = ri[R_IW], Ci = ri[R_C];
    const double xi = ri[R_X], yi = ri[R_Y], zi = ri[R_Z];
    double gxi = 0.0, gyi = 0.0, gzi = 0.0, cmin = gw[(bigint) NG * i + 3];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *rj = rw + (bigint) NR * j;
      const double wj = (j < nlocal || newton_pair) ? rj[R_IW] : 0.0;
      if (wi == 0.0 && wj == 0.0) continue;    // neither moves (solid-solid)
      const double Vj = rj[R_V];
      if (Vj == 0.0) continue;
      const double dx = xi - rj[R_X], dy = yi - rj[R_Y], dz = zi - rj[R_Z];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2 || rsq == 0.0) continue;
      const double r = std::sqrt(rsq);
      const double W = kern.w_inside(r);
      const double a = kern.dwdr_inside(r) / r;    // grad_i W_ij = a r_ij
      if (wi != 0.0) {
        const double q = W * wi, q2 = q * q;
        const double si = a * Vj * (1.0 + tensile * q2 * q2);
        gxi += si * dx;
        gyi += si * dy;
        gzi += si * dz;
        cmin = std::min(cmin, rj[R_C]);
      }
      if (wj != 0.0) {
        const double q = W * wj, q2 = q * q;
        const double sj = a * Vi * (1.0 + tensile * q2 * q2);
        double *gj = gw + (bigint) NG * j;
        gj[0] -= sj * dx;
        gj[1] -= sj * dy;
        gj[2] -= sj * dz;
        gj[3] = std::min(gj[3], Ci);
      }
    }
    double *gi = gw + (bigint) NG * i;
    gi[0] += gxi;
    gi[1] += gyi;
    gi[2] += gzi;
    gi[3] = std::min(gi[3], cmin);
  }
}

// with the sums shared: the smallest colour over each atom and its
// neighbours, needed only below C_s + 0.05 (where the projection starts), so
// only pairs with a colour below that are looked at
SLM_HOT void FixSLMShift::surface_min()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton_pair = force->newton_pair;
  const double cut2 = hub->kernel.support() * hub->kernel.support();
  const double cmax = csurf + 0.05;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  const double *const rw = row;
  double *const gw = g;
  // only pairs with an end below cmax change a minimum: one byte per atom
  // (material, near the surface) lets an interior row skip its interior
  // neighbours without touching their rows; a min is exact in any order
  enum { MAT = 1, NEAR = 2 };
  flags.resize(nall);
  for (int i = 0; i < nall; i++) {
    const double *r = rw + (bigint) NR * i;
    flags[i] = r[R_V] == 0.0 ? 0 : (r[R_C] < cmax ? MAT | NEAR : MAT);
  }
  const unsigned char *const fl = flags.data();
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    if (!fl[i]) continue;    // no material
    const unsigned char need = fl[i] & NEAR ? MAT : MAT | NEAR;
    const double *ri = rw + (bigint) NR * i;
    const double Ci = ri[R_C];
    const bool movi = ri[R_IW] != 0.0;
    double cmin = gw[(bigint) NG * i + 3];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if ((fl[j] & need) != need) continue;    // changes no projection
      const double *rj = rw + (bigint) NR * j;
      const double dx = ri[R_X] - rj[R_X], dy = ri[R_Y] - rj[R_Y], dz = ri[R_Z] - rj[R_Z];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cut2 || rsq == 0.0) continue;
      if (movi) cmin = std::min(cmin, rj[R_C]);
      if ((j < nlocal || newton_pair) && rj[R_IW] != 0.0) {
        double *gj = gw + (bigint) NG * j + 3;
        *gj = std::min(*gj, Ci);
      }
    }
    gw[(bigint) NG * i + 3] = cmin;
  }
}

// 1 largest shift of the last step (m), 2 liquid particles shifted, 3 of them capped
double FixSLMShift::compute_scalar()
{
  return last_max;
}

double FixSLMShift::compute_vector(int n)
{
  if (n == 0) return last_max;
  return static_cast<double>(n == 1 ? last_count : last_capped);
}

int FixSLMShift::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int i = 0; i < n; i++) buf[i] = colour[list[i]];
  return n;
}

void FixSLMShift::unpack_forward_comm(int n, int first, double *buf)
{
  for (int i = 0; i < n; i++) colour[first + i] = buf[i];
}

int FixSLMShift::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = NG - nrev; k < NG; k++) buf[m++] = g[(bigint) NG * i + k];
  return m;
}

void FixSLMShift::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    double *gi = g + (bigint) NG * list[i];
    if (nrev == NG) {
      gi[0] += buf[m++];
      gi[1] += buf[m++];
      gi[2] += buf[m++];
    }
    gi[3] = std::min(gi[3], buf[m++]);
  }
}

double FixSLMShift::memory_usage()
{
  return (NG + NR + 1.0) * nmax * sizeof(double) + 3.0 * atom->nmax * sizeof(double);
}

/* ----------------------------------------------------------------------
   per-atom shift dr (also f_ID[1..3] in dumps): migrates and restarts
------------------------------------------------------------------------- */

void FixSLMShift::grow_arrays(int n)
{
  memory->grow(dr, n, 3, "slm/shift:dr");
  array_atom = dr;
}

void FixSLMShift::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 3; k++) dr[j][k] = dr[i][k];
}

void FixSLMShift::set_arrays(int i)
{
  dr[i][0] = dr[i][1] = dr[i][2] = 0.0;
}

int FixSLMShift::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 3; k++) buf[k] = dr[i][k];
  return 3;
}

int FixSLMShift::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 3; k++) dr[nlocal][k] = buf[k];
  return 3;
}

int FixSLMShift::pack_restart(int i, double *buf)
{
  buf[0] = 4;
  for (int k = 0; k < 3; k++) buf[k + 1] = dr[i][k];
  return 4;
}

void FixSLMShift::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  const int m = SLM::extra_start(extra, nlocal, nth);
  for (int k = 0; k < 3; k++) dr[nlocal][k] = extra[nlocal][m + k];
}

int FixSLMShift::size_restart(int)
{
  return 4;
}

int FixSLMShift::maxsize_restart()
{
  return 4;
}
