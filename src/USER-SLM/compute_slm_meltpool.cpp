/* ----------------------------------------------------------------------
   USER-SLM: compute slm/meltpool (see compute_slm_meltpool.h and
   doc/compute_slm_meltpool.md)
------------------------------------------------------------------------- */

#include "compute_slm_meltpool.h"

#include "slm_args.h"
#include "slm_restart.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>

using namespace LAMMPS_NS;

namespace {
constexpr double BIG = std::numeric_limits<double>::max();
constexpr int SETTINGS_VERSION = 2;    // 2: pool and link
const char *CTX = "Compute slm/meltpool";

// per-rank maxima reduced in one MPI_MAX (minima enter negated; the count is summed)
enum { M_XHI = 0, M_NXLO, M_YHI, M_NYLO, M_NZLO, M_R, M_COUNT, M_VMAX, M_MMAX, NM };

/* ----------------------------------------------------------------------
   sum of the positive values v_i, independent of their order and so of the
   rank count: each value becomes an integer number of quanta vmax/2^k, with
   k = 62 - bits(count), so that the integer sum cannot overflow and is exact.
   Its relative error is at most 2^(bits-63) vmax/vmin: 1e-13 for 10^6 equal
   terms, no worse than a plain double sum of them.
------------------------------------------------------------------------- */

double quantum_scale(double count, double vmax)
{
  int bits = 0;
  while (std::ldexp(1.0, bits) <= count) bits++;
  return std::ldexp(1.0, 62 - bits) / vmax;
}

long long quanta(double v, double scale)
{
  return static_cast<long long>(std::floor(v * scale + 0.5));
}
}    // namespace

/* ---------------------------------------------------------------------- */

ComputeSLMMeltpool::ComputeSLMMeltpool(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), hub(nullptr), list(nullptr), peaks(nullptr), criterion(LIQUID),
    top_auto(1), ztop(0.0), axis_flag(0), axis{0.0, 0.0}, pool(ALL), link(-1.0), nmax(0),
    label(nullptr)
{
  int iarg = 3;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    if (kw == "criterion") {
      criterion = SLM::choice(lmp, CTX, kw, v, {"liquid", "isotherm"});
      iarg += 2;
    } else if (kw == "top") {
      if (!v) error->all(FLERR, "{}: keyword top needs a value", CTX);
      if (strcmp(v, "auto") == 0) {
        top_auto = 1;
      } else {
        if (!utils::is_double(v))
          error->all(FLERR, "{}: keyword top expects auto or a number, got '{}'", CTX, v);
        ztop = SLM::number(lmp, CTX, kw, v);
        top_auto = 0;
      }
      iarg += 2;
    } else if (kw == "axis") {
      axis[0] = SLM::number(lmp, CTX, "axis X", v);
      axis[1] = SLM::number(lmp, CTX, "axis Y", iarg + 2 < narg ? arg[iarg + 2] : nullptr);
      axis_flag = 1;
      iarg += 3;
    } else if (kw == "pool") {
      pool = SLM::choice(lmp, CTX, kw, v, {"all", "connected"});
      iarg += 2;
    } else if (kw == "link") {
      link = SLM::number(lmp, CTX, kw, v);
      if (link <= 0.0) error->all(FLERR, "{}: keyword link must be positive, got {}", CTX, v);
      iarg += 2;
    } else {
      error->all(FLERR, "{}: unknown keyword '{}'", CTX, kw);
    }
  }

  if (link > 0.0 && pool != CONNECTED)
    error->all(FLERR, "{}: keyword link applies to pool connected only (pool is all)", CTX);
  comm_forward = 1;

  vector_flag = 1;
  size_vector = NVEC;
  extvector = 0;
  vector = vec;
  for (double &v : vec) v = 0.0;

  // the peaks: a fix with restart, re-created with the same ID (and so given the
  // restart file's peaks) when the compute is defined again after read_restart
  id_peaks = std::string(id) + "_PEAKS";
  Fix *f = modify->add_fix(fmt::format("{} {} SLM/MELTPOOL/PEAKS", id_peaks, group->names[igroup]));
  peaks = dynamic_cast<FixSLMMeltpoolPeaks *>(f);
  if (!peaks) error->all(FLERR, "{} {}: could not create its internal fix {}", CTX, id, id_peaks);
  peaks->settings = settings();
  const auto &st = peaks->stored;
  if (!st.empty()) {
    const size_t ns = peaks->settings.size();
    if (st.size() == ns + FixSLMMeltpoolPeaks::NPEAK &&
        std::equal(st.begin(), st.begin() + ns, peaks->settings.begin())) {
      for (int k = 0; k < FixSLMMeltpoolPeaks::NPEAK; k++) peaks->committed[k] = st[ns + k];
      if (comm->me == 0)
        utils::logmesg(lmp, "{} {}: peak values restored from the restart file\n", CTX, id);
    } else if (comm->me == 0) {
      error->warning(FLERR, "{} {}: the restart file's peaks were measured with other settings "
                     "(criterion, pool, link, top, axis or dimension); the peaks start from "
                     "the current state", CTX, id);
    }
    peaks->stored.clear();
  }
}

/* ---------------------------------------------------------------------- */

ComputeSLMMeltpool::~ComputeSLMMeltpool()
{
  if (modify && !id_peaks.empty() && modify->get_fix_by_id(id_peaks)) modify->delete_fix(id_peaks);
  memory->destroy(label);
}

/* ---------------------------------------------------------------------- */

std::vector<double> ComputeSLMMeltpool::settings() const
{
  return {static_cast<double>(SETTINGS_VERSION), static_cast<double>(criterion),
          static_cast<double>(top_auto), ztop, static_cast<double>(axis_flag), axis[0], axis[1],
          static_cast<double>(domain->dimension), static_cast<double>(pool), link};
}

/* ---------------------------------------------------------------------- */

void ComputeSLMMeltpool::init()
{
  hub = FixSLM::find(lmp, CTX);

  // the compute reads the hub's state: every atom of its group needs one
  const int *mask = atom->mask;
  int bad = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((mask[i] & groupbit) && !(mask[i] & hub->groupbit)) bad = 1;
  int anybad;
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "{} {}: group {} has atoms outside the group of fix slm {}", CTX, id,
               group->names[igroup], hub->id);

  int melts = 0;
  for (int t = 1; t <= atom->ntypes; t++)
    if (hub->has_material(t) && hub->material(t).has_phase_change()) melts = 1;
  if (!melts)
    error->all(FLERR, "{} {}: no material of fix slm {} melts (law mushy or smooth), so there is "
               "no melt pool to measure", CTX, id, hub->id);

  // the default link is the smoothing length: 1.5 dx with the paper's h, which
  // joins lattice neighbours along the edges and face diagonals but not across
  // a gap of one spacing
  if (pool == CONNECTED && link <= 0.0) link = hub->h;
  if (criterion == ISOTHERM || pool == CONNECTED) {
    // the neighbours of the occasional list come from the pair cutoff (+ skin)
    const double cut = std::max(criterion == ISOTHERM ? 2.0 * hub->h : 0.0,
                                pool == CONNECTED ? link : 0.0);
    const std::string need = criterion == ISOTHERM && 2.0 * hub->h >= link
        ? fmt::format("criterion isotherm needs the pair cutoff to be at least 2h = {}", cut)
        : fmt::format("pool connected needs the pair cutoff to be at least link = {}", cut);
    if (!force->pair)
      error->all(FLERR, "{} {}: {} (e.g. pair_style slm/conduction) for its neighbour list; "
                 "there is no pair style", CTX, id, need);
    for (int i = 1; i <= atom->ntypes; i++)
      for (int j = 1; j <= atom->ntypes; j++)
        if (force->pair->cutsq[i][j] < cut * cut * (1.0 - 1e-12))
          error->all(FLERR, "{} {}: {}; it is {} for types {} {}", CTX, id, need,
                     std::sqrt(force->pair->cutsq[i][j]), i, j);
    neighbor->add_request(this, NeighConst::REQ_FULL | NeighConst::REQ_OCCASIONAL);
  }
}

void ComputeSLMMeltpool::init_list(int, NeighList *ptr)
{
  list = ptr;
}

/* ----------------------------------------------------------------------
   liquid:   pool = particles of a melting material with phase liquid; each
             extends half its spacing s = (m/rho)^(1/dim) beyond its centre
   isotherm: pool = particles with T >= T_L of their type; its boundary is
             where T crosses T_L by linear interpolation between a pool
             particle and each neighbour outside (closer than 2h), plus the pool
             particles themselves (where no neighbour is outside, e.g. at a
             free surface)
   Depth is measured down from the top plane along z (y in 2-D).  Every
   reduction is a max, min or integer sum, so the result does not depend on
   the number of ranks.
------------------------------------------------------------------------- */

void ComputeSLMMeltpool::compute_vector()
{
  invoked_vector = update->ntimestep;
  // the user may have deleted the internal fix (unfix ID_PEAKS)
  if (modify->get_fix_by_id(id_peaks) != peaks)
    error->all(FLERR, "{} {}: its internal fix {} was deleted", CTX, id, id_peaks);

  const int dim = domain->dimension;
  const int vz = dim == 3 ? 2 : 1;    // the vertical direction
  double **x = atom->x;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const double *rho = atom->rho;
  const double *mass = atom->mass;
  const int nlocal = atom->nlocal;

  if (criterion == ISOTHERM) hub->ensure_ghosts();    // T of the ghosts, for the neighbours
  if (list) neighbor->build_one(list);
  double **st = hub->state;

  auto melts = [&](int i) {
    return (mask[i] & groupbit) && hub->material(type[i]).has_phase_change();
  };
  auto inside = [&](int i) {
    if (criterion == LIQUID) return st[i][FixSLM::COL_PHASE] > 0.5;
    return st[i][FixSLM::COL_T] >= hub->material(type[i]).Tl;
  };
  auto spacing = [&](int i) {
    const double v = mass[type[i]] / rho[i];
    return dim == 3 ? std::cbrt(v) : std::sqrt(v);
  };

  // pass 1: the hottest particle (the lowest atom ID among equal maxima) and the top
  double tmax_local = -BIG;
  tagint tag_local = MAXTAGINT;
  int itmax = -1;
  double l2[2] = {-BIG, -BIG}, g2[2];
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double T = st[i][FixSLM::COL_T];
    if (T > tmax_local || (T == tmax_local && tag[i] < tag_local)) {
      tmax_local = T;
      tag_local = tag[i];
      itmax = i;
    }
    l2[1] = std::max(l2[1], x[i][vz] + 0.5 * spacing(i));
  }
  l2[0] = tmax_local;
  MPI_Allreduce(l2, g2, 2, MPI_DOUBLE, MPI_MAX, world);
  const double tmax = g2[0];
  const tagint mytag = (itmax >= 0 && tmax_local == tmax) ? tag_local : MAXTAGINT;
  tagint wintag;
  MPI_Allreduce(&mytag, &wintag, 1, MPI_LMP_TAGINT, MPI_MIN, world);
  double pos[3] = {0.0, 0.0, 0.0}, gpos[3];
  if (itmax >= 0 && mytag == wintag)
    for (int d = 0; d < 3; d++) pos[d] = x[itmax][d];
  MPI_Allreduce(pos, gpos, 3, MPI_DOUBLE, MPI_SUM, world);

  // the pool: the particles inside, or their largest cluster
  std::vector<char> in(nlocal);
  for (int i = 0; i < nlocal; i++) in[i] = melts(i) && inside(i);
  if (pool == CONNECTED) largest_cluster(in);

  // pass 2: the boundary of the pool.  Along periodic directions each point is
  // taken as the image nearest to the hottest particle, so that a pool cut by a
  // periodic face is measured whole
  double lmax[NM], gmax[NM];
  for (double &m : lmax) m = -BIG;
  lmax[M_COUNT] = 0.0;
  const int *periodic = domain->periodicity;
  const double *prd = domain->prd;
  auto add_point = [&](const double *p0, double ext) {
    double p[3] = {p0[0], p0[1], p0[2]};
    for (int d = 0; d < dim; d++)
      if (periodic[d]) p[d] -= prd[d] * std::nearbyint((p[d] - gpos[d]) / prd[d]);
    lmax[M_XHI] = std::max(lmax[M_XHI], p[0] + ext);
    lmax[M_NXLO] = std::max(lmax[M_NXLO], -(p[0] - ext));
    if (dim == 3) {
      lmax[M_YHI] = std::max(lmax[M_YHI], p[1] + ext);
      lmax[M_NYLO] = std::max(lmax[M_NYLO], -(p[1] - ext));
    }
    lmax[M_NZLO] = std::max(lmax[M_NZLO], -(p[vz] - ext));
    if (axis_flag) {
      const double dx = p[0] - axis[0];
      const double dy = dim == 3 ? p[1] - axis[1] : 0.0;
      lmax[M_R] = std::max(lmax[M_R], std::sqrt(dx * dx + dy * dy) + ext);
    }
  };

  // neighbours strictly inside the support: lattice pairs at exactly 2h (no
  // kernel weight; common with h = 1.5 dx) are left out whatever the round-off of h
  const double cutsq = 4.0 * hub->h * hub->h * (1.0 - 1e-10);
  for (int i = 0; i < nlocal; i++) {
    if (!in[i]) continue;
    lmax[M_COUNT] += 1.0;
    lmax[M_VMAX] = std::max(lmax[M_VMAX], mass[type[i]] / rho[i]);
    lmax[M_MMAX] = std::max(lmax[M_MMAX], mass[type[i]]);
    if (criterion == LIQUID) {
      add_point(x[i], 0.5 * spacing(i));
      continue;
    }
    add_point(x[i], 0.0);
    const double T = st[i][FixSLM::COL_T];
    const double Tl = hub->material(type[i]).Tl;
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!melts(j) || inside(j)) continue;
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= cutsq) continue;
      // j is outside by its own liquidus; if that is above T_i there is no
      // crossing of T_L(i) between them and the boundary stays at i
      const double Tj = st[j][FixSLM::COL_T];
      const double theta = T > Tj ? std::min(1.0, (T - Tl) / (T - Tj)) : 0.0;
      const double p[3] = {x[i][0] + theta * d[0], x[i][1] + theta * d[1], x[i][2] + theta * d[2]};
      add_point(p, 0.0);
    }
  }
  MPI_Allreduce(lmax, gmax, NM, MPI_DOUBLE, MPI_MAX, world);

  // volume and mass of the pool, order-independent (see quanta())
  double ncount;
  MPI_Allreduce(&lmax[M_COUNT], &ncount, 1, MPI_DOUBLE, MPI_SUM, world);
  double volume = 0.0, pmass = 0.0;
  if (ncount > 0.0) {
    const double sv = quantum_scale(ncount, gmax[M_VMAX]);
    const double sm = quantum_scale(ncount, gmax[M_MMAX]);
    long long q[2] = {0, 0}, gq[2];
    for (int i = 0; i < nlocal; i++) {
      if (!in[i]) continue;
      q[0] += quanta(mass[type[i]] / rho[i], sv);
      q[1] += quanta(mass[type[i]], sm);
    }
    MPI_Allreduce(q, gq, 2, MPI_LONG_LONG, MPI_SUM, world);
    volume = static_cast<double>(gq[0]) / sv;
    pmass = static_cast<double>(gq[1]) / sm;
  }

  for (double &v : vec) v = 0.0;
  const bool any = tmax > -BIG;
  vec[TMAX] = any ? tmax : 0.0;
  for (int d = 0; d < 3; d++) vec[XT + d] = any ? gpos[d] : 0.0;
  if (ncount > 0.0) {
    vec[LENGTH] = gmax[M_XHI] + gmax[M_NXLO];
    vec[WIDTH] = dim == 3 ? gmax[M_YHI] + gmax[M_NYLO] : 0.0;
    const double top = top_auto ? g2[1] : ztop;
    vec[DEPTH] = std::max(0.0, top + gmax[M_NZLO]);
    if (axis_flag)
      vec[RADIUS] = gmax[M_R];
    else
      vec[RADIUS] = dim == 3 ? 0.25 * (vec[LENGTH] + vec[WIDTH]) : 0.5 * vec[LENGTH];
    vec[VOLUME] = volume;
    vec[MASS] = pmass;
  }
  const double now[FixSLMMeltpoolPeaks::NPEAK] = {vec[TMAX],   vec[LENGTH], vec[WIDTH],
                                                  vec[DEPTH],  vec[RADIUS], vec[VOLUME]};
  peaks->update(update->ntimestep, now, &vec[PTMAX]);
}

/* ----------------------------------------------------------------------
   pool connected: keep in[] only for the largest cluster of the particles
   inside, two of them linked when no farther apart than link.  Each cluster
   is labelled with its smallest atom ID, a label that does not depend on
   the ranks: every sweep unites the owned particles with their neighbours
   (ghosts carry their owners' labels) and gives each cluster the smallest
   label among its members; it repeats until no label changes on any rank,
   one sweep per rank boundary a cluster crosses.  Largest = most particles,
   ties to the smaller label.
------------------------------------------------------------------------- */

void ComputeSLMMeltpool::largest_cluster(std::vector<char> &in)
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (atom->nmax > nmax) {
    memory->destroy(label);
    nmax = atom->nmax;
    memory->create(label, nmax, "slm/meltpool:label");
  }
  const tagint *tag = atom->tag;
  for (int i = 0; i < nlocal; i++) label[i] = in[i] ? static_cast<double>(tag[i]) : 0.0;

  double **x = atom->x;
  const double link2 = link * link;
  std::vector<int> parent(nall);
  std::vector<double> low(nall);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  int changed = 1;
  while (changed) {
    comm->forward_comm(this);
    std::iota(parent.begin(), parent.end(), 0);
    for (int i = 0; i < nlocal; i++) {
      if (label[i] == 0.0) continue;
      const int *jlist = list->firstneigh[i];
      const int jnum = list->numneigh[i];
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (label[j] == 0.0) continue;
        const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > link2) continue;
        const int a = root(i), b = root(j);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    std::fill(low.begin(), low.end(), BIG);
    for (int k = 0; k < nall; k++)
      if (label[k] != 0.0) low[root(k)] = std::min(low[root(k)], label[k]);
    int mine = 0;
    for (int i = 0; i < nlocal; i++) {
      if (label[i] == 0.0) continue;
      const double l = low[root(i)];
      if (l < label[i]) {
        label[i] = l;
        mine = 1;
      }
    }
    MPI_Allreduce(&mine, &changed, 1, MPI_INT, MPI_MAX, world);
  }

  // the particle count of every cluster, summed over the ranks
  std::map<double, double> count;
  for (int i = 0; i < nlocal; i++)
    if (label[i] != 0.0) count[label[i]] += 1.0;
  std::vector<double> mine;
  for (const auto &c : count) {
    mine.push_back(c.first);
    mine.push_back(c.second);
  }
  int n = static_cast<int>(mine.size());
  std::vector<int> sizes(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, world);
  for (int p = 1; p < comm->nprocs; p++) offsets[p] = offsets[p - 1] + sizes[p - 1];
  std::vector<double> all(offsets.back() + sizes.back());
  MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), sizes.data(), offsets.data(),
                 MPI_DOUBLE, world);
  count.clear();
  for (size_t k = 0; k < all.size(); k += 2) count[all[k]] += all[k + 1];
  double best = 0.0, most = 0.0;
  for (const auto &c : count)    // ascending labels: the first of equal counts stays
    if (c.second > most) {
      best = c.first;
      most = c.second;
    }
  for (int i = 0; i < nlocal; i++) in[i] = in[i] && label[i] == best;
}

int ComputeSLMMeltpool::pack_forward_comm(int n, int *list_, double *buf, int, int *)
{
  for (int k = 0; k < n; k++) buf[k] = label[list_[k]];
  return n;
}

void ComputeSLMMeltpool::unpack_forward_comm(int n, int first, double *buf)
{
  for (int k = 0; k < n; k++) label[first + k] = buf[k];
}

double ComputeSLMMeltpool::memory_usage()
{
  return static_cast<double>(nmax) * sizeof(double);
}

/* ====================================================================== */

FixSLMMeltpoolPeaks::FixSLMMeltpoolPeaks(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), step(-1)
{
  if (narg != 3) error->all(FLERR, "Fix SLM/MELTPOOL/PEAKS is internal to compute slm/meltpool");
  restart_global = 1;
  for (int k = 0; k < NPEAK; k++) committed[k] = current[k] = 0.0;
}

void FixSLMMeltpoolPeaks::update(bigint now, const double *values, double *out)
{
  if (now != step) {
    for (int k = 0; k < NPEAK; k++) committed[k] = std::max(committed[k], current[k]);
    step = now;
  }
  for (int k = 0; k < NPEAK; k++) {
    current[k] = values[k];
    out[k] = std::max(committed[k], current[k]);
  }
}

// layout: count, the compute's settings, the peaks so far
void FixSLMMeltpoolPeaks::write_restart(FILE *fp)
{
  std::vector<double> buf;
  buf.push_back(static_cast<double>(settings.size() + NPEAK));
  buf.insert(buf.end(), settings.begin(), settings.end());
  for (int k = 0; k < NPEAK; k++) buf.push_back(std::max(committed[k], current[k]));
  SLM::write_doubles(lmp, fp, buf.data(), static_cast<int>(buf.size()));
}

void FixSLMMeltpoolPeaks::restart(char *buf)
{
  const auto *d = reinterpret_cast<const double *>(buf);
  const int n = static_cast<int>(d[0]);
  stored.assign(d + 1, d + 1 + n);
}
