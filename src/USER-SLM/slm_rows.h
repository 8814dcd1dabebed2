/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: per-atom rows and neighbour-row scratch shared by the pair loops
   (pair slm/flow, slm/conduction) and fix slm/shift.
------------------------------------------------------------------------- */

#ifndef SLM_ROWS_H
#define SLM_ROWS_H

#include <algorithm>
#include <cstdint>
#include <vector>

namespace SLM {

// the first cache line at or after p (allocate 8 doubles of slack)
inline double *cache_aligned(double *p)
{
  return reinterpret_cast<double *>((reinterpret_cast<uintptr_t>(p) + 63) & ~uintptr_t(63));
}

// columns of one neighbour row for the staged pair loops (select, kernel, sums):
// ncol arrays, each as long as the longest row of the list
class RowScratch {
 public:
  double *columns(int inum, const int *ilist, const int *numneigh, int ncol)
  {
    len = 0;
    for (int ii = 0; ii < inum; ii++) len = std::max(len, numneigh[ilist[ii]]);
    if (buf.size() < static_cast<size_t>(ncol) * len) buf.resize(static_cast<size_t>(ncol) * len);
    return buf.data();
  }
  int len = 0;    // the length of a column

 private:
  std::vector<double> buf;
};

}    // namespace SLM

#endif
