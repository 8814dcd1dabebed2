/* ----------------------------------------------------------------------
   USER-SLM: fix slm/laser (see doc/fix_slm_laser.md)
------------------------------------------------------------------------- */

#include "fix_slm_laser.h"

#include "slm_args.h"
#include "slm_restart.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_slm.h"
#include "group.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

using namespace LAMMPS_NS;

static constexpr double REACH = 3.0;    // the beam is cut at 3 r_L: exp(-18) of its power

/* ----------------------------------------------------------------------
   fix ID group slm/laser radius R reflectance K absorption A
       (power P|v_name [position X|v_x Y|v_y] [velocity VX VY] [start T] [stop T]
        | path FILE [start T])
       [depth surface|plane Z] [deposit exact|point] [cell W]
------------------------------------------------------------------------- */

FixSLMLaser::FixSLMLaser(LAMMPS *lmp, int narg, char **arg) :
    FixSLMSource(lmp, narg, arg, "slm/laser"), vx(0.0), vy(0.0), tstart(0.0),
    tstop(std::numeric_limits<double>::infinity()), use_path(0), depth_surface(1),
    zplane(0.0), exact(1), cell(0.0), bx(0.0), by(0.0), pbeam(0.0), footprint(0.0),
    clip{0.0, 0.0, 0.0, 0.0}, have_clip(0), warned_miss(0)
{
  size_vector = 7;
  extvector = -1;
  extlist = new int[7]{1, 1, 0, 0, 1, 0, 0};
  if (domain->dimension != 3) error->all(FLERR, "{} requires a 3d simulation", ctx);
  if (domain->triclinic) error->all(FLERR, "{} does not support triclinic boxes", ctx);

  xvalue.parse(lmp, ctx + " keyword position", "0");
  yvalue.parse(lmp, ctx + " keyword position", "0");
  int have_radius = 0, have_K = 0, have_alpha = 0, have_pos = 0, have_vel = 0, have_stop = 0;
  std::string pathfile;
  int iarg = 3;
  auto value = [&](int k) { return iarg + k < narg ? arg[iarg + k] : nullptr; };
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "radius") {
      beam.radius = SLM::number(lmp, ctx, kw, value(1));
      if (!(beam.radius > 0.0)) error->all(FLERR, "{}: keyword radius value {} must be > 0", ctx, arg[iarg + 1]);
      have_radius = 1;
      iarg += 2;
    } else if (kw == "reflectance") {
      beam.reflectance = SLM::number(lmp, ctx, kw, value(1));
      if (beam.reflectance < 0.0 || beam.reflectance >= 1.0)
        error->all(FLERR, "{}: keyword reflectance value {} must be in [0,1)", ctx, arg[iarg + 1]);
      have_K = 1;
      iarg += 2;
    } else if (kw == "absorption") {
      beam.alpha = SLM::number(lmp, ctx, kw, value(1));
      if (!(beam.alpha > 0.0))
        error->all(FLERR, "{}: keyword absorption value {} must be > 0 (1/m)", ctx, arg[iarg + 1]);
      have_alpha = 1;
      iarg += 2;
    } else if (kw == "power") {
      if (!value(1)) error->all(FLERR, "{}: keyword power needs a value", ctx);
      pvalue.parse(lmp, ctx + " keyword power", arg[iarg + 1]);
      if (pvalue.kind == SLM::PerAtomValue::CONSTANT && pvalue.value < 0.0)
        error->all(FLERR, "{}: keyword power value {} must be >= 0 (W)", ctx, arg[iarg + 1]);
      iarg += 2;
    } else if (kw == "position") {
      if (!value(1) || !value(2)) error->all(FLERR, "{}: keyword position needs two values", ctx);
      xvalue.parse(lmp, ctx + " keyword position", arg[iarg + 1]);
      yvalue.parse(lmp, ctx + " keyword position", arg[iarg + 2]);
      have_pos = 1;
      iarg += 3;
    } else if (kw == "velocity") {
      vx = SLM::number(lmp, ctx, kw, value(1));
      vy = SLM::number(lmp, ctx, kw, value(2));
      have_vel = 1;
      iarg += 3;
    } else if (kw == "start") {
      tstart = SLM::number(lmp, ctx, kw, value(1));
      iarg += 2;
    } else if (kw == "stop") {
      tstop = SLM::number(lmp, ctx, kw, value(1));
      have_stop = 1;
      iarg += 2;
    } else if (kw == "path") {
      if (!value(1)) error->all(FLERR, "{}: keyword path needs a file name", ctx);
      pathfile = arg[iarg + 1];
      use_path = 1;
      iarg += 2;
    } else if (kw == "depth") {
      depth_surface = SLM::choice(lmp, ctx, kw, value(1), {"plane", "surface"});
      iarg += 2;
      if (!depth_surface) {
        zplane = SLM::number(lmp, ctx, "depth plane", value(0));
        iarg += 1;
      }
    } else if (kw == "deposit") {
      exact = SLM::choice(lmp, ctx, kw, value(1), {"point", "exact"});
      iarg += 2;
    } else if (kw == "cell") {
      cell = SLM::number(lmp, ctx, kw, value(1));
      if (!(cell > 0.0)) error->all(FLERR, "{}: keyword cell value {} must be > 0", ctx, arg[iarg + 1]);
      iarg += 2;
    } else {
      error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
    }
  }
  if (!have_radius) error->all(FLERR, "{}: keyword radius (1/e^2 beam radius, m) is required", ctx);
  if (!have_K) error->all(FLERR, "{}: keyword reflectance is required", ctx);
  if (!have_alpha) error->all(FLERR, "{}: keyword absorption (1/m) is required", ctx);
  if (use_path) {
    if (pvalue.defined() || have_pos || have_vel || have_stop)
      error->all(FLERR, "{}: keyword path sets position, velocity, power and stop; "
                 "do not combine it with them", ctx);
    read_path(pathfile.c_str());
  } else {
    if (!pvalue.defined()) error->all(FLERR, "{}: keyword power (W) or path is required", ctx);
    const bool varpos = xvalue.kind != SLM::PerAtomValue::CONSTANT ||
        yvalue.kind != SLM::PerAtomValue::CONSTANT;
    if (varpos && have_vel)
      error->all(FLERR, "{}: a position given by variables cannot have a velocity", ctx);
    if (!(tstop > tstart))
      error->all(FLERR, "{}: keyword stop {} must be after start {}", ctx, tstop, tstart);
  }
  register_arrays();
}

/* ----------------------------------------------------------------------
   scan path file: "line x0 y0 x1 y1 speed power" and "dwell x y duration
   power" lines; '#' starts a comment.  Every rank reads it (a small file),
   so every error is raised on all ranks.
------------------------------------------------------------------------- */

void FixSLMLaser::read_path(const char *file)
{
  // rank 0 reads the file and every rank parses the same text, so every check
  // below is collective (a rank that could not see the file would otherwise stop
  // alone while the others wait)
  std::string text;
  int ok = 1;
  if (comm->me == 0) {
    std::ifstream f(file, std::ios::binary);
    if (f) {
      std::ostringstream buf;
      buf << f.rdbuf();
      text = buf.str();
    } else {
      ok = 0;
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  if (!ok) error->all(FLERR, "{}: cannot open path file '{}'", ctx, file);
  bigint len = text.size();
  MPI_Bcast(&len, 1, MPI_LMP_BIGINT, 0, world);
  text.resize(len);
  if (len > 0) MPI_Bcast(&text[0], (int) len, MPI_CHAR, 0, world);
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    n++;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::vector<std::string> w = utils::split_words(line);
    if (w.empty()) continue;
    std::vector<double> num;
    for (size_t k = 1; k < w.size(); k++) {
      double v;
      if (!utils::is_double(w[k]))
        error->all(FLERR, "{}: path file '{}' line {}: '{}' is not a number", ctx, file, n, w[k]);
      if (!SLM::to_double(w[k].c_str(), v))
        error->all(FLERR, "{}: path file '{}' line {}: '{}' is out of range", ctx, file, n, w[k]);
      num.push_back(v);
    }
    const std::string msg = path.add_line(w, num);
    if (!msg.empty()) error->all(FLERR, "{}: path file '{}' line {}: {}", ctx, file, n, msg);
  }
  if (path.seg.empty()) error->all(FLERR, "{}: path file '{}' has no segments", ctx, file);
}

/* ---------------------------------------------------------------------- */

void FixSLMLaser::init()
{
  FixSLMSource::init();
  warned_miss = 0;
  const std::string c = ctx + " keyword";
  if (pvalue.defined()) pvalue.init(lmp, c + " power");
  xvalue.init(lmp, c + " position");
  yvalue.init(lmp, c + " position");
  for (auto *v : {&pvalue, &xvalue, &yvalue})
    if (v->kind == SLM::PerAtomValue::ATOM)
      error->all(FLERR, "{}: variable {} must be equal-style (a global value)", ctx, v->varname);
  if (cell == 0.0) cell = hub->h;
  if (!have_clip) {
    clip[0] = domain->boxlo[0];
    clip[1] = domain->boxhi[0];
    clip[2] = domain->boxlo[1];
    clip[3] = domain->boxhi[1];
    have_clip = 1;
  }
}

/* ----------------------------------------------------------------------
   restart record: the source's (the accumulated energy), then the window's
   clip bounds
------------------------------------------------------------------------- */

void FixSLMLaser::write_restart(FILE *fp)
{
  const double v[5] = {etotal, clip[0], clip[1], clip[2], clip[3]};
  SLM::write_doubles(lmp, fp, v, 5);
}

void FixSLMLaser::restart(char *buf)
{
  FixSLMSource::restart(buf);
  const auto *v = reinterpret_cast<const double *>(buf) + 1;
  for (int k = 0; k < 4; k++) clip[k] = v[k];
  have_clip = 1;
}

/* ----------------------------------------------------------------------
   the beam at time t: axis (bx, by) and power pbeam (0: off)
------------------------------------------------------------------------- */

void FixSLMLaser::beam_at(double t)
{
  if (use_path) {
    path.at(t - tstart, bx, by, pbeam);
    return;
  }
  const double tau = t - tstart;
  bx = xvalue.scalar(lmp) + vx * tau;
  by = yvalue.scalar(lmp) + vy * tau;
  pbeam = (t >= tstart && t < tstop) ? pvalue.scalar(lmp) : 0.0;
  if (!(pbeam >= 0.0) || !std::isfinite(pbeam))
    error->all(FLERR, "{}: power {} gives {} W at time {}", ctx, pvalue.text, pbeam, t);
  if (!std::isfinite(bx) || !std::isfinite(by))
    error->all(FLERR, "{}: beam position ({}, {}) is not finite at time {}", ctx, bx, by, t);
}

/* ----------------------------------------------------------------------
   the deposit (SPEC 1, 2.5).  The footprint: columns of width ~cell over the
   window of 3 r_L around the axis (clipped to the box, a shrink-wrapped
   face to the first run's box); a column holds
   material if an atom of the group is in it, and its top is the highest such
   atom.  Depth d_i: below that top (surface) or below the plane (plane;
   atoms above the plane are at d = 0).
   point: q_i = Q_L(r_i, d_i) V_i (the paper).
   exact: q_i = (1-K) P f w_i / sum w,  w_i = exp(-2 r_i^2/r_L^2 - alpha d_i) V_i,
     f = the beam's power fraction on the footprint (exact erf integrals), so
     the sum is the power the material intercepts, to round-off, whatever the
     surface's shape and the particle spacing.
------------------------------------------------------------------------- */

void FixSLMLaser::compute_power()
{
  beam_at(current_time());
  footprint = 0.0;
  if (pbeam == 0.0) return;

  const double reach = REACH * beam.radius;
  // clipped to the box; a shrink-wrapped face (boundary s or m) to the first
  // run's box, so the footprint does not depend on when the box was last reset
  const auto face = [&](int dim, int side) {
    if (domain->boundary[dim][side] >= 2) return clip[2 * dim + side];
    return side ? domain->boxhi[dim] : domain->boxlo[dim];
  };
  const double x0 = std::max(bx - reach, face(0, 0)), x1 = std::min(bx + reach, face(0, 1));
  const double y0 = std::max(by - reach, face(1, 0)), y1 = std::min(by + reach, face(1, 1));
  if (!(x1 > x0) || !(y1 > y0)) {    // the beam is off the box
    warn_miss();
    return;
  }
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)));
  const double cx = (x1 - x0) / nx, cy = (y1 - y0) / ny;
  const double ninf = -std::numeric_limits<double>::infinity();
  colmax.assign(static_cast<size_t>(nx) * ny, ninf);

  double **x = atom->x;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  auto column = [&](const double *xi) -> long {
    if (xi[0] < x0 || xi[0] >= x1 || xi[1] < y0 || xi[1] >= y1) return -1;
    const int ix = std::min(nx - 1, static_cast<int>((xi[0] - x0) / cx));
    const int iy = std::min(ny - 1, static_cast<int>((xi[1] - y0) / cy));
    return static_cast<long>(iy) * nx + ix;
  };
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || !hub->has_material(type[i])) continue;
    const long c = column(x[i]);
    if (c >= 0) colmax[c] = std::max(colmax[c], x[i][2]);
  }
  MPI_Allreduce(MPI_IN_PLACE, colmax.data(), nx * ny, MPI_DOUBLE, MPI_MAX, world);
  // a run that has warned need not scan again
  if (!warned_miss &&
      std::none_of(colmax.begin(), colmax.end(), [ninf](double z) { return z > ninf; }))
    warn_miss();

  if (exact) {
    for (int iy = 0; iy < ny; iy++)
      for (int ix = 0; ix < nx; ix++)
        if (colmax[static_cast<long>(iy) * nx + ix] > ninf)
          footprint += beam.fraction(x0 + ix * cx, x0 + (ix + 1) * cx, y0 + iy * cy,
                                     y0 + (iy + 1) * cy, bx, by);
  }

  // the depth below the column's top or the plane (atoms above it: 0)
  auto depth = [&](int i, long c) {
    return depth_surface ? colmax[c] - x[i][2] : std::max(0.0, zplane - x[i][2]);
  };
  // exact weights are taken relative to the shallowest atom, so that the
  // exponentials cannot all underflow
  double dmin = 0.0;
  if (exact) {
    dmin = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit) || !hub->has_material(type[i])) continue;
      const long c = column(x[i]);
      if (c >= 0) dmin = std::min(dmin, depth(i, c));
    }
    MPI_Allreduce(MPI_IN_PLACE, &dmin, 1, MPI_DOUBLE, MPI_MIN, world);
  }

  // qe[i][0] is zero on entry (FixSLMSource::post_force)
  double wsum = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || !hub->has_material(type[i])) continue;
    const long c = column(x[i]);
    if (c < 0) continue;
    const double d = depth(i, c);
    const double dxb = x[i][0] - bx, dyb = x[i][1] - by;
    const double r2 = dxb * dxb + dyb * dyb;
    const double vol = hub->volume(i);
    if (exact) {
      const double w = beam.gauss(r2) * std::exp(-beam.alpha * (d - dmin)) * vol;
      qe[i][0] = w;
      wsum += w;
    } else {
      qe[i][0] = beam.q(pbeam, r2, d) * vol;
    }
  }
  if (!exact) return;
  MPI_Allreduce(MPI_IN_PLACE, &wsum, 1, MPI_DOUBLE, MPI_SUM, world);
  const double scale = wsum > 0.0 ? (1.0 - beam.reflectance) * pbeam * footprint / wsum : 0.0;
  for (int i = 0; i < nlocal; i++) qe[i][0] *= scale;
}

/* ----------------------------------------------------------------------
   the laser is on but no atom of the group is under its footprint (a position
   left at its default, a path beside the part): said once per run, since a scan
   may legitimately run past the part's edge
------------------------------------------------------------------------- */

void FixSLMLaser::warn_miss()
{
  if (warned_miss) return;
  warned_miss = 1;
  if (comm->me == 0)
    error->warning(FLERR, "{} {}: the beam at ({}, {}) m is on ({} W) at time {} s but no atom "
                   "of group {} lies within 3 r_L of its axis, so it heats nothing (said once "
                   "per run)", ctx, id, bx, by, pbeam, current_time(), group->names[igroup]);
}

/* ---------------------------------------------------------------------- */

double FixSLMLaser::compute_scalar()
{
  return power;
}

// 1 deposited power (W), 2 energy (J), 3-4 beam axis x y, 5 beam power (W),
// 6 footprint fraction, 7 laser on (1) or off (0)
double FixSLMLaser::compute_vector(int n)
{
  switch (n) {
    case 0: return power;
    case 1: return etotal;
    case 2: return bx;
    case 3: return by;
    case 4: return pbeam;
    case 5: return footprint;
    default: return pbeam > 0.0 ? 1.0 : 0.0;
  }
}
