/* ----------------------------------------------------------------------
   USER-SLM: the one registration file.  Every style of the package is
   registered here; the version string is taken from the host LAMMPS so the
   loader accepts the plugin (it was built against that version's headers).
------------------------------------------------------------------------- */

#include "lammps.h"
#include "slm_plugin_api.h"

#include "compute_slm_energy.h"
#include "compute_slm_meltpool.h"
#include "fix_slm.h"
#include "fix_slm_dt.h"
#include "fix_slm_laser.h"
#include "fix_slm_loss.h"
#include "fix_slm_shift.h"
#include "fix_slm_temperature.h"
#include "pair_slm_conduction.h"
#include "pair_slm_flow.h"
#include "pair_slm_surface.h"

using namespace LAMMPS_NS;

namespace {
template <class T> void *pair_creator(LAMMPS *lmp)
{
  return new T(lmp);
}
template <class T> void *style_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new T(lmp, argc, argv);
}
}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto reg = (lammpsplugin_regfunc) regfunc;
  const char *version = static_cast<LAMMPS *>(lmp)->version;
  const char *author = "USER-SLM developers";
  lammpsplugin_t plugin;
  plugin.version = version;
  plugin.author = author;
  plugin.handle = handle;

  plugin.style = "fix";
  plugin.name = "slm";
  plugin.info = "USER-SLM hub: materials, enthalpy, phase " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLM>;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "slm/temperature";
  plugin.info = "USER-SLM Dirichlet temperature " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMTemperature>;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "slm/dt";
  plugin.info = "USER-SLM adaptive time step " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMDt>;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "slm/laser";
  plugin.info = "USER-SLM Gaussian Beer-Lambert laser, scan paths " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMLaser>;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "slm/loss";
  plugin.info = "USER-SLM surface convection and radiation " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMLoss>;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "slm/shift";
  plugin.info = "USER-SLM particle shifting of the liquid " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMShift>;
  (*reg)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "slm/energy";
  plugin.info = "USER-SLM energy balance " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<ComputeSLMEnergy>;
  (*reg)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "slm/conduction";
  plugin.info = "USER-SLM Cleary-Monaghan heat conduction " SLM_VERSION;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &pair_creator<PairSLMConduction>;
  (*reg)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "slm/flow";
  plugin.info = "USER-SLM melt flow: continuity, EOS, Morris viscosity " SLM_VERSION;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &pair_creator<PairSLMFlow>;
  (*reg)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "slm/surface";
  plugin.info = "USER-SLM surface: colour, normal, curvature, CSF + Marangoni " SLM_VERSION;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &pair_creator<PairSLMSurface>;
  (*reg)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "slm/meltpool";
  plugin.info = "USER-SLM melt-pool metrics and their peaks " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<ComputeSLMMeltpool>;
  (*reg)(&plugin, lmp);

  // internal to compute slm/meltpool: its peaks, kept in restart files
  plugin.style = "fix";
  plugin.name = "SLM/MELTPOOL/PEAKS";
  plugin.info = "USER-SLM internal: peaks of compute slm/meltpool " SLM_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &style_creator<FixSLMMeltpoolPeaks>;
  (*reg)(&plugin, lmp);
}
