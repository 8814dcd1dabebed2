/* ----------------------------------------------------------------------
   USER-SLM: fix slm/dt (see doc/fix_slm_dt.md)
------------------------------------------------------------------------- */

#include "fix_slm_dt.h"

#include "slm_args.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_slm.h"
#include "fix_slm_source.h"
#include "fix_slm_temperature.h"
#include "group.h"
#include "force.h"
#include "modify.h"
#include "output.h"
#include "pair.h"
#include "pair_slm_conduction.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char *limit_names[FixSLMDt::NLIMIT] = {"acoustic", "viscous",      "capillary",
                                                    "thermal",  "velocity",     "acceleration",
                                                    "heating"};

FixSLMDt::FixSLMDt(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), hub(nullptr), active(-1), held(0), dtmin(0.0), dtmax(0.0)
{
  if (narg < 4) error->all(FLERR, "Fix slm/dt: expected 'fix ID group slm/dt N [keyword value ...]'");
  if (!utils::is_integer(arg[3]) || !SLM::to_int(arg[3], nevery) || nevery < 1)
    error->all(FLERR, "Fix slm/dt: N (steps between updates) must be a positive integer, got '{}'",
               arg[3]);
  // coefficients of SPEC 2.7, except acoustic: 0.25 instead of 0.4, because
  // with 0.4 and 0.3 a steel melt (mu = 6 mPa s) at rest in its container blows
  // up (see doc/fix_slm_dt.md); 0.25 is Morris et al.'s value
  // (the heating limit is off by default: it is not in SPEC 2.7)
  const double def[NLIMIT] = {0.25, 0.125, 0.25, 0.125, 0.25, 0.25, 0.0};
  for (int k = 0; k < NLIMIT; k++) coef[k] = def[k], limit[k] = 0.0;
  for (int k = 0; k < NCHECK; k++) check[k] = 0.0;

  int iarg = 4;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    const double val = SLM::number(lmp, "Fix slm/dt", kw, v);
    int k = 0;
    while (k < NLIMIT && kw != limit_names[k]) k++;
    if (k < NLIMIT) {
      if (!(val > 0.0)) error->all(FLERR, "Fix slm/dt: keyword {} value {} must be > 0", kw, v);
      coef[k] = val;
    } else if (kw == "min") {
      if (!(val > 0.0)) error->all(FLERR, "Fix slm/dt: keyword min value {} must be > 0", v);
      dtmin = val;
    } else if (kw == "max") {
      if (!(val > 0.0)) error->all(FLERR, "Fix slm/dt: keyword max value {} must be > 0", v);
      dtmax = val;
    } else {
      error->all(FLERR, "Fix slm/dt: unknown keyword '{}'", kw);
    }
    iarg += 2;
  }
  if (dtmin > 0.0 && dtmax > 0.0 && dtmin > dtmax)
    error->all(FLERR, "Fix slm/dt: min {} is larger than max {}", dtmin, dtmax);

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 2 + NLIMIT + NCHECK;    // the heating limit last (after the checks)
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
}

int FixSLMDt::setmask()
{
  return END_OF_STEP;
}

void FixSLMDt::init()
{
  hub = FixSLM::find(lmp, "Fix slm/dt");
  // particles held by fix slm/temperature keep their temperature whatever their rate;
  // at a run's setup the heat sources add their rates in their own setup, in the
  // order of definition: the heating limit sees them only if they come first
  held = 0;
  bool after = false;
  std::string late;
  for (auto &ifix : modify->get_fix_list()) {
    if (dynamic_cast<FixSLMTemperature *>(ifix)) held |= ifix->groupbit;
    if (ifix == this) {
      after = true;
    } else if (after && coef[HEATING] > 0.0 && dynamic_cast<FixSLMSource *>(ifix)) {
      error->all(FLERR, "Fix slm/dt {}: keyword heating needs heat source fix {} ({}) "
                 "defined before it", id, ifix->id, ifix->style);
    } else if (after && (modify->get_fix_mask(ifix) & FixConst::POST_FORCE) &&
               !utils::strmatch(ifix->style, "^slm/") && strcmp(ifix->style, "enforce2d") != 0) {
      // another fix that may add forces (gravity, addforce, ...; enforce2d only zeroes
      // f_z): at a run's setup it adds them after this fix's setup took the acceleration
      // limit
      late += fmt::format(" {} ({})", ifix->id, ifix->style);
    }
  }
  if (!late.empty() && comm->me == 0)
    error->warning(FLERR, "Fix slm/dt {}: fixes defined after it add their forces after its "
                   "setup, so the first step's acceleration limit misses them:{}; define "
                   "fix slm/dt after them", id, late);
}

void FixSLMDt::setup(int)
{
  reset();
}

void FixSLMDt::end_of_step()
{
  reset();
}

/* ----------------------------------------------------------------------
   acoustic, viscous, capillary, velocity, acceleration: over liquid
   particles of the group (they are the only ones that move); thermal: over
   all of them, with c_p(T) and chi(T) at the particle's temperature;
   heating (if on): over all of them but those fix slm/temperature holds, the
   step in which the rate of this step's evaluation (which the next step
   applies) changes T by dT_max
------------------------------------------------------------------------- */

void FixSLMDt::reset()
{
  const double BIG = std::numeric_limits<double>::max();
  const double h = hub->h;
  // the thermal limit scales with the exchange's kernel: pair slm/conduction's own
  // h when it has a narrower one
  double hth = h;
  if (auto *pc = dynamic_cast<PairSLMConduction *>(force->pair_match("slm/conduction", 1, 0)))
    if (pc->exchange_h() > 0.0) hth = std::min(h, pc->exchange_h());
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *rho = atom->rho;
  const double *mass = atom->mass;
  double **v = atom->v;
  double **f = atom->f;
  double **state = hub->state;
  const double *dHdt = hub->dHdt;
  const bool heating = coef[HEATING] > 0.0;

  // local minima of each limit (BIG = not active), then a global MIN
  double lmin[NLIMIT];
  for (int k = 0; k < NLIMIT; k++) lmin[k] = BIG;
  // the weak-compressibility checks: Mach number and density deviation of the liquid
  double lmax[NCHECK] = {0.0, 0.0};
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || !hub->has_material(type[i])) continue;
    const SLM::Material &m = hub->material(type[i]);
    const double T = state[i][FixSLM::COL_T];
    const double cond = m.conductivity(T);
    if (cond > 0.0)
      lmin[THERMAL] = std::min(lmin[THERMAL], rho[i] * m.heat_capacity(T) * hth * hth / cond);
    // the step that changes T by exactly dT_max at this rate: the enthalpy at T +- dT_max
    // (through the melting range with its latent heat) less the particle's own
    if (heating && dHdt[i] != 0.0 && !(mask[i] & held)) {
      const double Tto = dHdt[i] > 0.0 ? T + coef[HEATING] : T - coef[HEATING];
      lmin[HEATING] = std::min(lmin[HEATING], (m.enthalpy(Tto) - state[i][FixSLM::COL_H]) / dHdt[i]);
    }
    if (state[i][FixSLM::COL_PHASE] < 0.5 || !m.flow) continue;
    lmin[ACOUSTIC] = std::min(lmin[ACOUSTIC], h / m.sound);
    lmin[VISCOUS] = std::min(lmin[VISCOUS], h * h * rho[i] / m.mu);
    const double sigma = m.surface_tension(T);
    if (sigma > 0.0)
      lmin[CAPILLARY] = std::min(lmin[CAPILLARY], std::sqrt(rho[i] * h * h * h / (2.0 * M_PI * sigma)));
    const double vmax = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    if (vmax > 0.0) lmin[VELOCITY] = std::min(lmin[VELOCITY], h / vmax);
    lmax[MACH] = std::max(lmax[MACH], vmax / m.sound);
    lmax[COMPRESSION] = std::max(lmax[COMPRESSION], std::fabs(rho[i] / m.rho_ref(T) - 1.0));
    const double amax =
        std::sqrt(f[i][0] * f[i][0] + f[i][1] * f[i][1] + f[i][2] * f[i][2]) / mass[type[i]];
    if (amax > 0.0) lmin[ACCELERATION] = std::min(lmin[ACCELERATION], std::sqrt(h / amax));
  }
  double gmin[NLIMIT];
  MPI_Allreduce(lmin, gmin, NLIMIT, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(lmax, check, NCHECK, MPI_DOUBLE, MPI_MAX, world);

  double dt = BIG;
  active = -1;
  for (int k = 0; k < NLIMIT; k++) {
    // (the heating limit holds its dT_max already)
    limit[k] = gmin[k] < BIG ? (k == HEATING ? gmin[k] : coef[k] * gmin[k]) : 0.0;
    if (limit[k] > 0.0 && limit[k] < dt) {
      dt = limit[k];
      active = k;
    }
  }
  if (active < 0) error->all(FLERR, "Fix slm/dt {}: no time-step limit applies to group {}", id, group->names[igroup]);
  if (dtmax > 0.0 && dt > dtmax) dt = dtmax;
  if (dtmin > 0.0 && dt < dtmin) dt = dtmin;
  if (dt == update->dt) return;

  // account the elapsed time at the old step, then switch
  update->update_time();
  update->dt = dt;
  update->dt_default = 0;
  if (force->pair) force->pair->reset_dt();
  for (auto &ifix : modify->get_fix_list()) ifix->reset_dt();
  output->reset_dt();
}

double FixSLMDt::compute_scalar()
{
  return update->dt;
}

// [dt, active limit (1 acoustic .. 6 acceleration, 7 heating, 0 none), the six limits of
//  SPEC 2.7 (0: inactive), the liquid's largest Mach number and density deviation,
//  the heating limit] (the heating limit last, so that the older layout stands)
double FixSLMDt::compute_vector(int n)
{
  if (n == 0) return update->dt;
  if (n == 1) return active + 1;
  if (n < 2 + HEATING) return limit[n - 2];
  if (n < 2 + HEATING + NCHECK) return check[n - 2 - HEATING];
  return limit[HEATING];
}
