/* ----------------------------------------------------------------------
   USER-SLM: fix slm/loss (see doc/fix_slm_loss.md)
------------------------------------------------------------------------- */

#include "fix_slm_loss.h"

#include "slm_args.h"

#include "atom.h"
#include "error.h"
#include "fix_slm.h"
#include "force.h"
#include "pair.h"

#include <cmath>

using namespace LAMMPS_NS;

static constexpr double SIGMA_SB = 5.670374419e-8;    // W/(m^2 K^4), CODATA 2018 (exact)

/* ----------------------------------------------------------------------
   fix ID group slm/loss ambient T [convection alpha_C] [radiation epsilon]
------------------------------------------------------------------------- */

FixSLMLoss::FixSLMLoss(LAMMPS *lmp, int narg, char **arg) :
    FixSLMSource(lmp, narg, arg, "slm/loss"), hconv(0.0), emiss(0.0), tamb(0.0)
{
  size_vector = 2;
  extvector = 1;
  int have_conv = 0, have_rad = 0;
  int iarg = 3;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw != "ambient" && kw != "convection" && kw != "radiation")
      error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : nullptr;
    const double val = SLM::number(lmp, ctx, kw, v);
    if (kw == "ambient") {
      if (!(val > 0.0)) error->all(FLERR, "{}: keyword ambient value {} must be > 0 K", ctx, v);
      tamb = val;
    } else if (kw == "convection") {
      if (val < 0.0) error->all(FLERR, "{}: keyword convection value {} must be >= 0 W/(m^2 K)", ctx, v);
      hconv = val;
      have_conv = 1;
    } else {
      if (val < 0.0 || val > 1.0)
        error->all(FLERR, "{}: keyword radiation value {} (emissivity) must be in [0,1]", ctx, v);
      emiss = val;
      have_rad = 1;
    }
    iarg += 2;
  }
  if (tamb == 0.0) error->all(FLERR, "{}: keyword ambient (T_inf, K) is required", ctx);
  if (!have_conv && !have_rad)
    error->all(FLERR, "{}: at least one of the keywords convection and radiation is required", ctx);
  register_arrays();
}

void FixSLMLoss::init()
{
  FixSLMSource::init();
  // the surface delta comes from pair slm/surface
  if (!force->pair || !force->pair_match("^slm/surface", 0))
    error->all(FLERR, "{} requires pair style slm/surface (alone or in hybrid/overlay): "
               "it provides the surface delta", ctx);
}

/* ----------------------------------------------------------------------
   q_i = -[alpha_C (T_i - T_inf) + eps sigma_SB (T_i^4 - T_inf^4)] V_i delta_i,
   delta_i the surface delta of pair slm/surface (2 |grad C_i| with delta
   balanced), which integrates to 1 across a free surface: the flux per unit
   area of SPEC 2.5 becomes a power per particle
------------------------------------------------------------------------- */

void FixSLMLoss::compute_power()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double ta4 = tamb * tamb * tamb * tamb;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || !hub->has_material(type[i])) continue;
    const double delta = hub->state[i][FixSLM::COL_DELTA];
    if (delta == 0.0) continue;
    const double T = hub->state[i][FixSLM::COL_T];
    const double flux = hconv * (T - tamb) + emiss * SIGMA_SB * (T * T * T * T - ta4);
    qe[i][0] = -flux * hub->volume(i) * delta;
  }
}

// the lost power and energy are reported positive when heat leaves
double FixSLMLoss::compute_scalar()
{
  return -power;
}

double FixSLMLoss::compute_vector(int n)
{
  return n == 0 ? -power : -etotal;
}
