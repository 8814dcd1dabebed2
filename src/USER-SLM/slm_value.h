/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: a per-atom input that is a number, an equal-style or an
   atom-style variable ("v_name"), shared by the styles that take one.
------------------------------------------------------------------------- */

#ifndef SLM_VALUE_H
#define SLM_VALUE_H

#include "atom.h"
#include "error.h"
#include "input.h"
#include "lammps.h"
#include "memory.h"
#include "slm_args.h"
#include "utils.h"
#include "variable.h"

#include <string>

namespace SLM {

class PerAtomValue {
 public:
  enum { NONE, CONSTANT, EQUAL, ATOM };

  // parse "number" or "v_name"; ctx names the command and keyword for errors
  void parse(LAMMPS_NS::LAMMPS *lmp, const std::string &ctx, const std::string &arg)
  {
    text = arg;
    if (LAMMPS_NS::utils::strmatch(arg, "^v_")) {
      varname = arg.substr(2);
      if (varname.empty()) lmp->error->all(FLERR, "{}: empty variable name in '{}'", ctx, arg);
      kind = EQUAL;    // refined in init()
    } else if (LAMMPS_NS::utils::is_double(arg)) {
      if (!to_double(arg.c_str(), value))
        lmp->error->all(FLERR, "{}: value {} is out of range (not a finite double)", ctx, arg);
      kind = CONSTANT;
    } else {
      lmp->error->all(FLERR, "{}: expected a number or v_name, got '{}'", ctx, arg);
    }
  }

  void init(LAMMPS_NS::LAMMPS *lmp, const std::string &ctx)
  {
    if (kind == CONSTANT || kind == NONE) return;
    ivar = lmp->input->variable->find(varname.c_str());
    if (ivar < 0) lmp->error->all(FLERR, "{}: variable '{}' does not exist", ctx, varname);
    if (lmp->input->variable->equalstyle(ivar))
      kind = EQUAL;
    else if (lmp->input->variable->atomstyle(ivar))
      kind = ATOM;
    else
      lmp->error->all(FLERR, "{}: variable '{}' is neither equal- nor atom-style", ctx, varname);
  }

  // fill out[i] for local atoms i (nlocal entries; out must hold nmax)
  void evaluate(LAMMPS_NS::LAMMPS *lmp, double *out)
  {
    const int nlocal = lmp->atom->nlocal;
    if (kind == ATOM) {
      lmp->input->variable->compute_atom(ivar, 0, out, 1, 0);
      return;
    }
    double v = value;
    if (kind == EQUAL) v = lmp->input->variable->compute_equal(ivar);
    for (int i = 0; i < nlocal; i++) out[i] = v;
  }

  // the value of a number or an equal-style variable (a global input)
  double scalar(LAMMPS_NS::LAMMPS *lmp) const
  {
    return kind == EQUAL ? lmp->input->variable->compute_equal(ivar) : value;
  }

  bool defined() const { return kind != NONE; }

  int kind = NONE;
  double value = 0.0;
  std::string varname, text;
  int ivar = -1;
};

}    // namespace SLM

#endif
