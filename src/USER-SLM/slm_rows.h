/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: what the neighbour loops (pairs slm/flow, slm/conduction,
   slm/surface, fix slm/shift) share: aligned per-atom rows, neighbour-row
   scratch, and the attributes that give them their AVX2 and AVX-512 clones.
------------------------------------------------------------------------- */

#ifndef SLM_ROWS_H
#define SLM_ROWS_H

#include <algorithm>
#include <cstdint>
#include <vector>

// SLM_HOT: the hot pair loops get x86-64-v4 (AVX-512) and x86-64-v3 (AVX2)
// clones beside the baseline; the dynamic loader picks one for the CPU (CMake
// option SLM_CLONES).  v4 runs 8-wide the stages that vectorise: about 10 %
// fewer cycles than v3 on the complete model (doc/verification.md)
#ifdef SLM_USE_CLONES
#define SLM_HOT __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SLM_HOT
#endif
// the loop bodies the clones call, inlined so that each clone compiles them for
// its own instruction set (GCC does not clone templates)
#define SLM_INLINE inline __attribute__((always_inline))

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
