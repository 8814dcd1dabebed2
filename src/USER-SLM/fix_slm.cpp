/* ----------------------------------------------------------------------
   USER-SLM: hub fix "slm" (see fix_slm.h and doc/fix_slm.md)
------------------------------------------------------------------------- */

#include "fix_slm.h"

#include "slm_args.h"
#include "slm_restart.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

using SLM::choice;
using SLM::number;
}    // namespace

/* ----------------------------------------------------------------------
   a type or type range ("2", "1*3", "*") that exists, or an error naming ctx
------------------------------------------------------------------------- */

void FixSLM::check_types(LAMMPS *lmp, const std::string &ctx, const char *arg)
{
  const std::string s = arg;
  const int ntypes = lmp->atom->ntypes;
  auto ok = [&](const std::string &t) {
    if (t.empty()) return true;
    int v;
    return utils::is_integer(t) && SLM::to_int(t.c_str(), v) && v >= 1 && v <= ntypes;
  };
  const auto star = s.find('*');
  const bool good = star == std::string::npos
      ? (!s.empty() && ok(s))
      : (ok(s.substr(0, star)) && ok(s.substr(star + 1)));
  if (!good)
    lmp->error->all(FLERR, "{}: atom type '{}' does not exist (types are 1 to {})", ctx, s, ntypes);
}

/* ---------------------------------------------------------------------- */

FixSLM::FixSLM(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), state(nullptr), dHdt(nullptr), tk(nullptr), tbuf(nullptr)
{
  if (!atom->rho_flag) error->all(FLERR, "Fix slm requires atom_style sph (per-atom rho)");

  h = 0.0;
  phase_threshold = 0.5;
  ghosts_stale = 1;
  nmax_tbuf = 0;
  e_ref = e_last = NaN;
  for (double &v : lost_sum) v = 0.0;
  lost_setup_h = 0.0;
  mat.assign(atom->ntypes + 1, SLM::Material());

  int iarg = 3;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "h") {
      h = number(lmp, "Fix slm", "h", iarg + 1 < narg ? arg[iarg + 1] : nullptr);
      if (h <= 0.0) error->all(FLERR, "Fix slm: keyword h value {} must be > 0", arg[iarg + 1]);
      iarg += 2;
    } else if (kw == "material") {
      parse_material(iarg + 1, narg, arg, iarg);
    } else if (kw == "temperature") {
      if (iarg + 1 >= narg) error->all(FLERR, "Fix slm: keyword temperature needs a value");
      tinit.parse(lmp, "Fix slm keyword temperature", arg[iarg + 1]);
      if (tinit.kind == SLM::PerAtomValue::CONSTANT && tinit.value <= 0.0)
        error->all(FLERR, "Fix slm: keyword temperature value {} must be > 0 K", arg[iarg + 1]);
      iarg += 2;
    } else if (kw == "phase_threshold") {
      phase_threshold =
          number(lmp, "Fix slm", "phase_threshold", iarg + 1 < narg ? arg[iarg + 1] : nullptr);
      if (phase_threshold < 0.0 || phase_threshold >= 1.0)
        error->all(FLERR, "Fix slm: keyword phase_threshold value {} must be in [0,1)",
                   arg[iarg + 1]);
      iarg += 2;
    } else {
      error->all(FLERR, "Fix slm: unknown keyword '{}'", kw);
    }
  }

  if (h == 0.0) error->all(FLERR, "Fix slm: keyword h (smoothing length) is required");
  int nmat = 0;
  for (int t = 1; t <= atom->ntypes; t++)
    if (mat[t].law != SLM::LAW_NONE) nmat++;
  if (nmat == 0) error->all(FLERR, "Fix slm: at least one material keyword is required");
  kernel.set(h, domain->dimension);

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 4 + NLOST;
  global_freq = 1;
  extscalar = 1;
  extvector = -1;
  extlist = new int[4 + NLOST]{1, 1, 0, 0, 1, 1, 1, 1};
  peratom_flag = 1;
  size_peratom_cols = NCOL;
  peratom_freq = 1;
  restart_peratom = 1;
  restart_global = 1;
  create_attribute = 1;
  comm_forward = NTHERM;
  comm_reverse = 1;
  time_integrate = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixSLM::~FixSLM()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state);
  memory->destroy(dHdt);
  memory->destroy(tk);
  memory->destroy(tbuf);
  delete[] extlist;
}

/* ----------------------------------------------------------------------
   material TYPES key value ... ; ends at the next top-level keyword
------------------------------------------------------------------------- */

void FixSLM::parse_material(int iarg, int narg, char **arg, int &inext)
{
  if (iarg >= narg) error->all(FLERR, "Fix slm: keyword material needs atom types");
  int lo, hi;
  check_types(lmp, "Fix slm keyword material", arg[iarg]);
  utils::bounds(FLERR, arg[iarg], 1, atom->ntypes, lo, hi, error);
  const std::string ctx = fmt::format("Fix slm material {}", arg[iarg]);

  SLM::Material m;
  enum { DENSITY, TS, TL, LATENT, CS, CL, KS, KL, CP, K, MU, SOUND, BETA, TREF, SIGMA, DSDT,
         TSIG, TSIGMAX, NKEY };
  const char *names[NKEY] = {"density",   "solidus",     "liquidus", "latent", "cp_solid",
                             "cp_liquid", "k_solid",     "k_liquid", "cp",     "k",
                             "viscosity", "sound_speed", "beta",     "T_ref",  "surface_tension",
                             "dsigma_dT", "T_sigma",     "T_sigma_max"};
  double val[NKEY];
  bool set[NKEY] = {false};
  int state_set = 0;
  int krule_set = 0;
  int sahoo_set = 0;

  iarg++;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "h" || kw == "material" || kw == "temperature" || kw == "phase_threshold") break;
    if (iarg + 1 >= narg) error->all(FLERR, "{}: keyword {} needs a value", ctx, kw);
    const char *v = arg[iarg + 1];
    if (kw == "sahoo") {
      // sahoo GAMMA_S K1 A_S DH0 (kmol/m^2, -, -, J/kmol)
      const char *what[4] = {"Gamma_s", "k1", "a_s", "dH0"};
      double sv[4];
      for (int k = 0; k < 4; k++) {
        if (iarg + 1 + k >= narg)
          error->all(FLERR, "{}: keyword sahoo needs 4 values (Gamma_s k1 a_s dH0)", ctx);
        sv[k] = number(lmp, ctx, fmt::format("sahoo {}", what[k]), arg[iarg + 1 + k]);
        if (k < 3 && sv[k] <= 0.0)
          error->all(FLERR, "{}: keyword sahoo value {} = {} must be > 0", ctx, what[k],
                     arg[iarg + 1 + k]);
      }
      m.gamma_s = sv[0];
      m.k1 = sv[1];
      m.a_s = sv[2];
      m.dH0 = sv[3];
      sahoo_set = 1;
      iarg += 5;
      continue;
    } else if (kw == "law") {
      const int laws[] = {SLM::LAW_CONSTANT, SLM::LAW_MUSHY, SLM::LAW_SMOOTH};
      m.law = laws[choice(lmp, ctx, kw, v, {"constant", "mushy", "smooth"})];
    } else if (kw == "k_mushy") {
      const int rules[] = {SLM::KRULE_MEAN, SLM::KRULE_STEP, SLM::KRULE_FRACTION};
      m.krule = rules[choice(lmp, ctx, kw, v, {"mean", "step", "fraction"})];
      krule_set = 1;
    } else if (kw == "state") {
      m.state = choice(lmp, ctx, kw, v, {"solid", "liquid"});
      state_set = 1;
    } else {
      int k = 0;
      while (k < NKEY && kw != names[k]) k++;
      if (k == NKEY) error->all(FLERR, "{}: unknown keyword '{}'", ctx, kw);
      val[k] = number(lmp, ctx, names[k], v);
      set[k] = true;
      // properties are strictly positive, except latent heat, expansion and surface
      // tension (>= 0) and d sigma/dT (any sign)
      const bool zero_ok = (k == LATENT || k == BETA || k == SIGMA);
      if (k != DSDT && (zero_ok ? val[k] < 0.0 : val[k] <= 0.0))
        error->all(FLERR, "{}: keyword {} value {} must be {}", ctx, kw, v,
                   zero_ok ? ">= 0" : "> 0");
    }
    iarg += 2;
  }
  inext = iarg;

  auto require = [&](int k) {
    if (!set[k])
      error->all(FLERR, "{}: keyword {} is required for law {}", ctx, names[k],
                 m.law == SLM::LAW_CONSTANT ? "constant"
                                            : (m.law == SLM::LAW_MUSHY ? "mushy" : "smooth"));
  };
  auto forbid = [&](int k) {
    if (set[k])
      error->all(FLERR, "{}: keyword {} does not apply to law {}", ctx, names[k],
                 m.law == SLM::LAW_CONSTANT ? "constant" : "mushy/smooth");
  };

  if (m.law == SLM::LAW_NONE) error->all(FLERR, "{}: keyword law is required", ctx);
  require(DENSITY);
  m.rho0 = val[DENSITY];
  if (m.law == SLM::LAW_CONSTANT) {
    require(CP);
    require(K);
    for (int k : {TS, TL, LATENT, CS, CL, KS, KL}) forbid(k);
    if (!state_set) error->all(FLERR, "{}: keyword state is required for law constant", ctx);
    if (krule_set) error->all(FLERR, "{}: keyword k_mushy does not apply to law constant", ctx);
    m.cs = val[CP];
    m.ks = val[K];
  } else {
    for (int k : {TS, TL, LATENT, CS, CL, KS, KL}) require(k);
    forbid(CP);
    forbid(K);
    if (state_set) error->all(FLERR, "{}: keyword state applies to law constant only", ctx);
    m.Ts = val[TS];
    m.Tl = val[TL];
    if (!(m.Ts < m.Tl))
      error->all(FLERR, "{}: solidus {} must be below liquidus {}", ctx, m.Ts, m.Tl);
    m.latent = val[LATENT];
    m.cs = val[CS];
    m.cl = val[CL];
    m.ks = val[KS];
    m.kl = val[KL];
  }
  // flow properties: viscosity and sound speed together; beta needs T_ref
  if (set[MU] != set[SOUND])
    error->all(FLERR, "{}: keywords viscosity and sound_speed must be given together", ctx);
  if (set[MU] && (!set[BETA] || !set[TREF]))
    error->all(FLERR, "{}: a flowing material (viscosity, sound_speed) needs beta and T_ref "
               "(beta 0 for no thermal expansion)", ctx);
  if ((set[BETA] || set[TREF]) && !set[MU])
    error->all(FLERR, "{}: keywords beta and T_ref need the flow keywords viscosity and "
               "sound_speed", ctx);
  if (set[MU]) {
    m.flow = 1;
    m.mu = val[MU];
    m.sound = val[SOUND];
  }
  if (set[BETA]) {
    m.beta = val[BETA];
    m.Tref = val[TREF];
  }
  // surface tension: constant, linear (dsigma_dT + T_sigma) or Sahoo (+ sahoo)
  if ((set[DSDT] || set[TSIG] || sahoo_set) && !set[SIGMA])
    error->all(FLERR, "{}: keywords dsigma_dT, T_sigma and sahoo need surface_tension", ctx);
  if (set[DSDT] != set[TSIG])
    error->all(FLERR, "{}: keywords dsigma_dT and T_sigma must be given together", ctx);
  if (set[TSIGMAX] && !set[DSDT])
    error->all(FLERR, "{}: keyword T_sigma_max needs a temperature-dependent surface tension "
               "(dsigma_dT and T_sigma)", ctx);
  if (sahoo_set && !set[DSDT])
    error->all(FLERR, "{}: keyword sahoo needs dsigma_dT and T_sigma (Sahoo's -A and T_m)", ctx);
  if (set[SIGMA] && !set[MU])
    error->all(FLERR, "{}: keyword surface_tension needs the flow keywords viscosity and "
               "sound_speed", ctx);
  if (set[SIGMA]) {
    m.sigma_law = sahoo_set ? SLM::SIGMA_SAHOO : (set[DSDT] ? SLM::SIGMA_LINEAR : SLM::SIGMA_CONSTANT);
    m.sigma0 = val[SIGMA];
    if (set[DSDT]) {
      m.dsdT = val[DSDT];
      m.Tsig = val[TSIG];
    }
    if (set[TSIGMAX]) {
      m.Tsig_max = val[TSIGMAX];
      if (m.surface_tension(m.Tsig_max) < 0.0)
        error->all(FLERR, "{}: keyword T_sigma_max value {} gives a negative surface tension "
                   "({} N/m)", ctx, val[TSIGMAX], m.surface_tension(m.Tsig_max));
    } else if (m.sigma_law != SLM::SIGMA_CONSTANT) {
      const double T0 = m.sigma_zero_temperature();
      if (std::isfinite(T0) && comm->me == 0)
        error->warning(FLERR, "{}: the surface tension is negative above {:.0f} K; keyword "
                       "T_sigma_max holds it constant above a given temperature", ctx, T0);
    }
  }
  m.finalize();
  for (int t = lo; t <= hi; t++) {
    if (mat[t].law != SLM::LAW_NONE)
      error->all(FLERR, "Fix slm: atom type {} has more than one material", t);
    mat[t] = m;
  }
}

/* ---------------------------------------------------------------------- */

int FixSLM::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= PRE_EXCHANGE;
  mask |= PRE_FORCE;
  mask |= PRE_REVERSE;
  mask |= FINAL_INTEGRATE;
  return mask;
}

/* ---------------------------------------------------------------------- */

FixSLM *FixSLM::find(LAMMPS *lmp, const char *who)
{
  auto fixes = lmp->modify->get_fix_by_style("^slm$");
  if (fixes.empty()) lmp->error->all(FLERR, "{} requires fix slm (the USER-SLM hub fix)", who);
  if (fixes.size() > 1) lmp->error->all(FLERR, "{}: only one fix slm may be defined", who);
  return dynamic_cast<FixSLM *>(fixes[0]);
}

/* ----------------------------------------------------------------------
   a satellite fix acts on atoms with a thermal state only
------------------------------------------------------------------------- */

void FixSLM::check_subgroup(Fix *f, const std::string &ctx)
{
  const int *mask = atom->mask;
  int bad = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((mask[i] & f->groupbit) && !(mask[i] & groupbit)) bad = 1;
  int anybad;
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "{} {}: group {} has atoms outside the group of fix slm {}", ctx, f->id,
               group->names[f->igroup], id);
}

/* ---------------------------------------------------------------------- */

void FixSLM::init()
{
  if (modify->get_fix_by_style("^slm$").size() > 1)
    error->all(FLERR, "Fix slm: only one fix slm may be defined");
  tinit.init(lmp, "Fix slm keyword temperature");
  want_tensile = 0;    // fix slm/shift, initialised after the hub, asks again
  check_materials();
  apply_initial_state();
}

/* ----------------------------------------------------------------------
   every atom of the group needs a material, and every atom of a material
   type must be in the group (otherwise pair styles would see atoms
   without thermal state)
------------------------------------------------------------------------- */

void FixSLM::check_materials()
{
  const int *type = atom->type;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int ntypes = atom->ntypes;
  std::vector<int> nomat(ntypes + 1, 0), outside(ntypes + 1, 0);
  for (int i = 0; i < nlocal; i++) {
    const bool in = mask[i] & groupbit;
    if (in && mat[type[i]].law == SLM::LAW_NONE) nomat[type[i]] = 1;
    if (!in && mat[type[i]].law != SLM::LAW_NONE) outside[type[i]] = 1;
  }
  std::vector<int> all1(ntypes + 1), all2(ntypes + 1);
  MPI_Allreduce(nomat.data(), all1.data(), ntypes + 1, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(outside.data(), all2.data(), ntypes + 1, MPI_INT, MPI_MAX, world);
  for (int t = 1; t <= ntypes; t++) {
    if (all1[t])
      error->all(FLERR, "Fix slm: atoms of type {} are in group {} but type {} has no material",
                 t, group->names[igroup], t);
    if (all2[t])
      error->all(FLERR, "Fix slm: type {} has a material but some of its atoms are not in group {}",
                 t, group->names[igroup]);
  }
}

/* ----------------------------------------------------------------------
   atoms without a thermal state (new, or reset by fix_modify) get the
   initial temperature and the reference density
------------------------------------------------------------------------- */

void FixSLM::apply_initial_state()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  double *rho = atom->rho;
  double **v = atom->v;
  double **vest = atom->vest;

  int need = 0;
  for (int i = 0; i < nlocal; i++)
    if ((mask[i] & groupbit) && std::isnan(state[i][COL_H])) need = 1;
  int anyneed;
  MPI_Allreduce(&need, &anyneed, 1, MPI_INT, MPI_MAX, world);
  if (!anyneed) return;
  if (!tinit.defined())
    error->all(FLERR, "Fix slm: atoms have no temperature; keyword temperature is required");

  if (nmax_tbuf < atom->nmax) {
    nmax_tbuf = atom->nmax;
    memory->destroy(tbuf);
    memory->create(tbuf, nmax_tbuf, "slm:tbuf");
  }
  tinit.evaluate(lmp, tbuf);

  int bad = 0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || !std::isnan(state[i][COL_H])) continue;
    if (!(tbuf[i] > 0.0) || !std::isfinite(tbuf[i])) bad = 1;
    set_temperature(i, tbuf[i]);
    // a density set by the user (set sph/rho, data file) is kept
    if (rho[i] == 0.0) rho[i] = mat[type[i]].rho_ref(tbuf[i]);
    // the predictors used by the first force evaluation: the state itself. Set
    // here, before setup's borders() copies them to ghosts (the built-in fix sph
    // leaves vest stale there, which breaks rank invariance); later runs keep
    // the predictors of the last step, so that run N; run M equals run N+M
    state[i][COL_RHOE] = rho[i];
    for (int d = 0; d < 3; d++) vest[i][d] = state[i][COL_PHASE] > 0.5 ? v[i][d] : 0.0;
  }
  int anybad;
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "Fix slm: keyword temperature {} gives a non-positive or non-finite value",
               tinit.text);
}

/* ---------------------------------------------------------------------- */

void FixSLM::set_temperature(int i, double T)
{
  const SLM::Material &m = mat[atom->type[i]];
  state[i][COL_T] = T;
  state[i][COL_H] = m.enthalpy(T);
  state[i][COL_FL] = m.liquid_fraction(state[i][COL_H]);
  state[i][COL_PHASE] = state[i][COL_FL] > phase_threshold ? 1.0 : 0.0;
  state[i][COL_PEAK] = std::max(state[i][COL_PEAK], state[i][COL_FL]);
  ghosts_stale = 1;
}

void FixSLM::set_enthalpy(int i, double H)
{
  state[i][COL_H] = H;
  update_derived(i);
  ghosts_stale = 1;
}

void FixSLM::update_derived(int i)
{
  const SLM::Material &m = mat[atom->type[i]];
  const double H = state[i][COL_H];
  state[i][COL_T] = m.temperature(H);
  state[i][COL_FL] = m.liquid_fraction(H);
  state[i][COL_PHASE] = state[i][COL_FL] > phase_threshold ? 1.0 : 0.0;
  state[i][COL_PEAK] = std::max(state[i][COL_PEAK], state[i][COL_FL]);
}

/* ----------------------------------------------------------------------
   the energy reference: set at the first setup; a change of the enthalpy
   between two runs is not a source and moves it (after read_restart the
   state is the written one, so nothing moves)
------------------------------------------------------------------------- */

void FixSLM::setup(int)
{
  // the atoms lost in this setup's exchange left during the last run: they
  // are booked as lost (book_lost), not as a change between the runs
  const double e = total_enthalpy() + lost_setup_h;
  lost_setup_h = 0.0;
  if (std::isnan(e_ref))
    e_ref = e;
  else if (!std::isnan(e_last))
    e_ref += e - e_last;
  e_last = NaN;
}

/* ----------------------------------------------------------------------
   LAMMPS drops the atoms that are outside a fixed (f) face of the box when
   it exchanges atoms between the ranks (with thermo_modify lost warn or
   ignore).  Every exchange follows the pre_exchange of the fixes (Verlet:
   pre_exchange, pbc, exchange; fix balance's migration keeps atoms outside
   the box), so what is outside now is what the exchange drops: book the
   enthalpy, kinetic energy, mass and number of the group's atoms among them,
   so that the energy balance keeps what they carried out.  Returns the
   enthalpy booked now (all ranks).
------------------------------------------------------------------------- */

double FixSLM::book_lost()
{
  int lo[3], hi[3], any = 0;
  for (int d = 0; d < 3; d++) {
    lo[d] = !domain->periodicity[d] && domain->boundary[d][0] == 1;
    hi[d] = !domain->periodicity[d] && domain->boundary[d][1] == 1;
    any |= lo[d] | hi[d];
  }
  if (!any) return 0.0;

  // the exchange compares lamda coordinates with [0,1) in a triclinic box
  const int tri = domain->triclinic;
  const double unit_lo[3] = {0.0, 0.0, 0.0}, unit_hi[3] = {1.0, 1.0, 1.0};
  const double *blo = tri ? unit_lo : domain->boxlo;
  const double *bhi = tri ? unit_hi : domain->boxhi;
  double **x = atom->x;
  double **v = atom->v;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *mass = atom->mass;
  double local[NLOST] = {0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double lamda[3];
    const double *p = x[i];
    if (tri) {
      domain->x2lamda(x[i], lamda);
      p = lamda;
    }
    bool out = false;
    for (int d = 0; d < 3; d++)
      if ((lo[d] && p[d] < blo[d]) || (hi[d] && p[d] >= bhi[d])) out = true;
    if (!out) continue;
    const double m = mass[type[i]];
    // an atom without state yet (fix_modify temperature) carries none
    if (!std::isnan(state[i][COL_H])) local[LOST_H] += m * state[i][COL_H];
    local[LOST_KE] += 0.5 * force->mvv2e * m *
        (v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    local[LOST_MASS] += m;
    local[LOST_N] += 1.0;
  }
  double now[NLOST];
  MPI_Allreduce(local, now, NLOST, MPI_DOUBLE, MPI_SUM, world);
  for (int k = 0; k < NLOST; k++) lost_sum[k] += now[k];
  return now[LOST_H];
}

void FixSLM::setup_pre_exchange()
{
  lost_setup_h = book_lost();
}

void FixSLM::pre_exchange()
{
  book_lost();
}

void FixSLM::post_run()
{
  e_last = total_enthalpy();
}

/* ----------------------------------------------------------------------
   the record also keeps the clock: a restart written during a run (the
   restart command) carries LAMMPS's atime and atimestep as of the last change
   of dt, and the next run's Integrate::init sets atimestep to the current step
   without adding the steps between, so the time would fall back by that many
   steps (every step with fix slm/dt, which changes dt).  The elapsed time is
   restored if the fix is re-specified before any step is run.
------------------------------------------------------------------------- */

// The record: e_ref, the time, the step and the lost totals.  Records
// written before the lost totals (3 values) hold the step itself; since then
// it is stored as -1 - step, which tells the longer record from the older one.
void FixSLM::write_restart(FILE *fp)
{
  double rec[3 + NLOST] = {e_ref,
                           update->atime + (update->ntimestep - update->atimestep) * update->dt,
                           -1.0 - static_cast<double>(update->ntimestep)};
  for (int k = 0; k < NLOST; k++) rec[3 + k] = lost_sum[k];
  SLM::write_doubles(lmp, fp, rec, 3 + NLOST);
}

void FixSLM::restart(char *buf)
{
  const double *rec = reinterpret_cast<double *>(buf);
  e_ref = rec[0];
  e_last = NaN;
  const bool with_lost = rec[2] < 0.0;
  const bigint step = static_cast<bigint>(with_lost ? -1.0 - rec[2] : rec[2]);
  for (int k = 0; k < NLOST; k++) lost_sum[k] = with_lost ? rec[3 + k] : 0.0;
  if (step == update->ntimestep) {
    update->atime = rec[1];
    update->atimestep = update->ntimestep;
  }
}

/* ---------------------------------------------------------------------- */

void FixSLM::setup_pre_force(int vflag)
{
  ghosts_stale = 1;
  pre_force(vflag);
}

/* ----------------------------------------------------------------------
   zero the rates of owned and ghost atoms before the pair styles add to
   them; ghosts are new after reneighboring, so their state is stale
------------------------------------------------------------------------- */

void FixSLM::pre_force(int)
{
  const int nall = atom->nlocal + atom->nghost;
  if (neighbor->ago == 0) ghosts_stale = 1;
  memset(dHdt, 0, sizeof(double) * nall);
  colour = nullptr;
  colour_list = nullptr;
  colour_tensile = -1;
}

/* ---------------------------------------------------------------------- */

void FixSLM::ensure_ghosts()
{
  // every change of the state marks the ghosts stale; the per-atom conduction rows
  // are refreshed with them, once a step even when several pair styles ask
  if (!ghosts_stale) return;
  comm->forward_comm(this);
  ghosts_stale = 0;
  const int nall = atom->nlocal + atom->nghost;
  const int *type = atom->type;
  const double *mass = atom->mass;
  for (int i = 0; i < nall; i++) {
    const SLM::Material &m = mat[type[i]];
    double *row = tk[i];
    // atoms without material get chi = 0 and a finite T, so they exchange nothing
    const bool none = m.law == SLM::LAW_NONE;
    row[TK_T] = none ? 0.0 : state[i][COL_T];
    row[TK_K] = none ? 0.0 : m.conductivity(state[i][COL_T]);
    // the density predicted for this force evaluation (= rho without flow)
    const double rhoe = state[i][COL_RHOE];
    row[TK_VOL] = none ? 0.0 : mass[type[i]] / rhoe;
    row[TK_IRHO] = none ? 0.0 : 1.0 / rhoe;
  }
}

/* ---------------------------------------------------------------------- */

void FixSLM::setup_pre_reverse(int eflag, int vflag)
{
  pre_reverse(eflag, vflag);
}

void FixSLM::pre_reverse(int, int)
{
  if (force->newton_pair) comm->reverse_comm(this);
}

/* ----------------------------------------------------------------------
   one step (SPEC 2.6), split so that every force evaluation sees positions
   and temperatures of the same time level (which also makes run N; run M
   identical to run N+M and restarts exact):
   initial_integrate: H += dt dH/dt (the rates of the last evaluation), T,
     f_L and phase from H; then kick-drift for liquid particles
   final_integrate:   second half kick of the liquid
   A particle that changes phase restarts with v = 0 (a new liquid particle
   skips the first half kick: its last force was that of a wall particle).
   The forces of the coming evaluation need v and rho at the end of the step,
   which velocity Verlet only has at half steps: vest = v + dt/2 a and
   rho_e = rho + dt/2 drho predict them. Evaluating P at the half-step density
   instead lags the acoustic restoring force by dt/2, which pumps energy into
   sound waves at low viscosity (a steel melt, mu = 6 mPa s, blew up at
   0.2 h/c). Solids stay put with v = vest = 0 and rho = rho0(T) (pair
   slm/flow gives them their wall pressure).
------------------------------------------------------------------------- */

void FixSLM::initial_integrate(int)
{
  const double dt = update->dt;
  const double dtf = 0.5 * dt * force->ftm2v;
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **vest = atom->vest;
  double *rho = atom->rho;
  const double *drho = atom->drho;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  int bad = -1;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double phase_old = state[i][COL_PHASE];
    state[i][COL_H] += dt * dHdt[i];
    if (!std::isfinite(state[i][COL_H]) || !std::isfinite(rho[i])) bad = i;
    update_derived(i);
    const bool liquid = state[i][COL_PHASE] > 0.5;
    const bool switched = state[i][COL_PHASE] != phase_old;
    if (!liquid) {
      const SLM::Material &m = mat[type[i]];
      if (m.flow) rho[i] = m.rho_ref(state[i][COL_T]);
      state[i][COL_RHOE] = rho[i];
      for (int d = 0; d < 3; d++) v[i][d] = vest[i][d] = 0.0;
    } else if (switched) {
      state[i][COL_RHOE] = rho[i];
      for (int d = 0; d < 3; d++) v[i][d] = vest[i][d] = 0.0;
    } else {
      rho[i] += dtf * drho[i];
      state[i][COL_RHOE] = rho[i] + dtf * drho[i];
      const double dtfm = dtf / mass[type[i]];
      for (int d = 0; d < 3; d++) {
        v[i][d] += dtfm * f[i][d];
        vest[i][d] = v[i][d] + dtfm * f[i][d];
        x[i][d] += dt * v[i][d];
      }
    }
  }
  if (bad >= 0)
    error->one(FLERR, "Fix slm: non-finite enthalpy or density of atom {} at step {} "
               "(time step too large? see fix slm/dt)", atom->tag[bad], update->ntimestep);
  ghosts_stale = 1;
}

/* ---------------------------------------------------------------------- */

void FixSLM::final_integrate()
{
  const double dtf = 0.5 * update->dt * force->ftm2v;
  double **v = atom->v;
  double **f = atom->f;
  double *rho = atom->rho;
  const double *drho = atom->drho;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || state[i][COL_PHASE] < 0.5) continue;
    rho[i] += dtf * drho[i];
    const double dtfm = dtf / mass[type[i]];
    for (int d = 0; d < 3; d++) v[i][d] += dtfm * f[i][d];
  }
}

/* ---------------------------------------------------------------------- */

double FixSLM::compute_scalar()
{
  return compute_vector(0);
}

double FixSLM::compute_vector(int n)
{
  if (n >= 4) return lost_sum[n - 4];
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *mass = atom->mass;
  double local[4] = {0.0, 0.0, std::numeric_limits<double>::max(),
                     -std::numeric_limits<double>::max()};
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double m = mass[type[i]];
    local[0] += m * state[i][COL_H];
    if (state[i][COL_PHASE] > 0.5) local[1] += m;
    local[2] = std::min(local[2], state[i][COL_T]);
    local[3] = std::max(local[3], state[i][COL_T]);
  }
  double out;
  if (n <= 1)
    MPI_Allreduce(&local[n], &out, 1, MPI_DOUBLE, MPI_SUM, world);
  else if (n == 2)
    MPI_Allreduce(&local[2], &out, 1, MPI_DOUBLE, MPI_MIN, world);
  else
    MPI_Allreduce(&local[3], &out, 1, MPI_DOUBLE, MPI_MAX, world);
  return out;
}

/* ----------------------------------------------------------------------
   fix_modify ID temperature VALUE|v_name : re-initialise the temperature
   of all atoms of the group at the next setup
------------------------------------------------------------------------- */

int FixSLM::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "temperature") == 0) {
    if (narg < 2) error->all(FLERR, "Fix_modify {} temperature: needs a value", id);
    tinit.parse(lmp, fmt::format("Fix_modify {} temperature", id), arg[1]);
    if (tinit.kind == SLM::PerAtomValue::CONSTANT && tinit.value <= 0.0)
      error->all(FLERR, "Fix_modify {} temperature: value {} must be > 0 K", id, arg[1]);
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) state[i][COL_H] = NaN;
    return 2;
  }
  return 0;
}

/* ---------------------------------------------------------------------- */

void FixSLM::grow_arrays(int nmax)
{
  memory->grow(state, nmax, NCOL, "slm:state");
  memory->grow(dHdt, nmax, "slm:dHdt");
  memory->grow(tk, nmax, NTK, "slm:tk");
  array_atom = state;
}

void FixSLM::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < NCOL; k++) state[j][k] = state[i][k];
}

void FixSLM::set_arrays(int i)
{
  state[i][COL_H] = state[i][COL_T] = state[i][COL_FL] = NaN;
  for (int k = COL_PHASE; k < NCOL; k++) state[i][k] = 0.0;
}

int FixSLM::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < NCOL; k++) buf[k] = state[i][k];
  return NCOL;
}

int FixSLM::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < NCOL; k++) state[nlocal][k] = buf[k];
  return NCOL;
}

// the restart values: the NTHERM state columns and the peak liquid fraction
static constexpr int NRESTART = FixSLM::NTHERM + 1;

int FixSLM::pack_restart(int i, double *buf)
{
  buf[0] = NRESTART + 1;
  for (int k = 0; k < NTHERM; k++) buf[k + 1] = state[i][k];
  buf[NRESTART] = state[i][COL_PEAK];
  return NRESTART + 1;
}

void FixSLM::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = SLM::extra_start(extra, nlocal, nth);
  // earlier versions wrote the state without the peak (and a shorter global record)
  if (static_cast<int>(extra[nlocal][m - 1]) != NRESTART + 1)
    error->one(FLERR, "Fix {}: the restart file was written by an earlier USER-SLM version "
               "({} per-atom values, expected {}); it cannot be continued", style,
               static_cast<int>(extra[nlocal][m - 1]) - 1, NRESTART);
  for (int k = 0; k < NTHERM; k++) state[nlocal][k] = extra[nlocal][m++];
  state[nlocal][COL_PEAK] = extra[nlocal][m];
}

int FixSLM::size_restart(int)
{
  return NRESTART + 1;
}

int FixSLM::maxsize_restart()
{
  return NRESTART + 1;
}

/* ---------------------------------------------------------------------- */

int FixSLM::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const double *s = state[list[i]];
    for (int k = 0; k < NTHERM; k++) buf[m++] = s[k];
  }
  return m;
}

void FixSLM::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  for (int i = first; i < last; i++)
    for (int k = 0; k < NTHERM; k++) state[i][k] = buf[m++];
}

int FixSLM::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  for (int i = first; i < last; i++) buf[m++] = dHdt[i];
  return m;
}

void FixSLM::unpack_reverse_comm(int n, int *list, double *buf)
{
  for (int i = 0; i < n; i++) dHdt[list[i]] += buf[i];
}

/* ---------------------------------------------------------------------- */

double FixSLM::memory_usage()
{
  return static_cast<double>(atom->nmax) * (NCOL + NTK + 1) * sizeof(double);
}
