/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: keyword-value parsing shared by the styles, so every bad value
   gets the same error naming the command, the keyword and the value.
------------------------------------------------------------------------- */

#ifndef SLM_ARGS_H
#define SLM_ARGS_H

#include "error.h"
#include "lammps.h"
#include "utils.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace SLM {

// the value of a text that utils::is_double accepted; false when it overflows a
// double (std::stod would throw, and an uncaught exception aborts LAMMPS).  An
// underflow gives the nearest double (0 or subnormal), as strtod does.
inline bool to_double(const char *s, double &v)
{
  errno = 0;
  v = std::strtod(s, nullptr);
  return std::isfinite(v) && !(errno == ERANGE && std::fabs(v) == HUGE_VAL);
}

// the value of a text that utils::is_integer accepted; false when it overflows an int
inline bool to_int(const char *s, int &v)
{
  errno = 0;
  const long long w = std::strtoll(s, nullptr, 10);
  if (errno == ERANGE || w > INT_MAX || w < INT_MIN) return false;
  v = static_cast<int>(w);
  return true;
}

// a finite number for keyword kw of command ctx (arg may be null: missing)
inline double number(LAMMPS_NS::LAMMPS *lmp, const std::string &ctx, const std::string &kw,
                     const char *arg)
{
  if (!arg) lmp->error->all(FLERR, "{}: keyword {} needs a value", ctx, kw);
  if (!LAMMPS_NS::utils::is_double(arg))
    lmp->error->all(FLERR, "{}: keyword {} expects a number, got '{}'", ctx, kw, arg);
  double v;
  if (!to_double(arg, v))
    lmp->error->all(FLERR, "{}: keyword {} value {} is out of range (not a finite double)", ctx,
                    kw, arg);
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
