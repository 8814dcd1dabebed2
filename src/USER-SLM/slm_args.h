/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: keyword-value parsing shared by the styles, so every bad value
   gets the same error naming the command, the keyword and the value.
------------------------------------------------------------------------- */

#ifndef SLM_ARGS_H
#define SLM_ARGS_H

#include "error.h"
#include "lammps.h"
#include "utils.h"

#include <cmath>
#include <string>
#include <vector>

namespace SLM {

// a finite number for keyword kw of command ctx (arg may be null: missing)
inline double number(LAMMPS_NS::LAMMPS *lmp, const std::string &ctx, const std::string &kw,
                     const char *arg)
{
  if (!arg) lmp->error->all(FLERR, "{}: keyword {} needs a value", ctx, kw);
  if (!LAMMPS_NS::utils::is_double(arg))
    lmp->error->all(FLERR, "{}: keyword {} expects a number, got '{}'", ctx, kw, arg);
  const double v = std::stod(arg);
  if (!std::isfinite(v))
    lmp->error->all(FLERR, "{}: keyword {} value {} is not finite", ctx, kw, arg);
  return v;
}

// the index of value v among the options of keyword kw, or an error listing them
// (v may be null: missing)
inline int choice(LAMMPS_NS::LAMMPS *lmp, const std::string &ctx, const std::string &kw,
                  const char *v, const std::vector<std::string> &options)
{
  if (!v) lmp->error->all(FLERR, "{}: keyword {} needs a value", ctx, kw);
  for (size_t k = 0; k < options.size(); k++)
    if (options[k] == v) return static_cast<int>(k);
  std::string list = options[0];
  for (size_t k = 1; k < options.size(); k++)
    list += (k + 1 == options.size() ? " or " : ", ") + options[k];
  lmp->error->all(FLERR, "{}: keyword {} value '{}' is not {}", ctx, kw, v, list);
  return -1;
}

}    // namespace SLM

#endif
