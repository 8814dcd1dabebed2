/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: restart-file helpers shared by the fixes that keep state.
------------------------------------------------------------------------- */

#ifndef SLM_RESTART_H
#define SLM_RESTART_H

#include "comm.h"
#include "lammps.h"

#include <cstdio>

namespace SLM {

// a fix's global restart record: n doubles after their byte count, written by
// rank 0 (LAMMPS calls write_restart on every rank)
inline void write_doubles(LAMMPS_NS::LAMMPS *lmp, FILE *fp, const double *v, int n)
{
  if (lmp->comm->me != 0) return;
  const int size = n * static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(v, sizeof(double), n, fp);
}

// the per-atom restart values of the nth fix of atom i start here in
// atom->extra[i]: past the records of the fixes before it and its own count
inline int extra_start(double **extra, int i, int nth)
{
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[i][m]);
  return m + 1;
}

}    // namespace SLM

#endif
