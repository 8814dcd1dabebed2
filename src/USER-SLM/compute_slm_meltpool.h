/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: compute slm/meltpool, in-situ melt-pool metrics of the current
   state (maximum temperature and where it is; length, width, depth, radius,
   volume and mass of the pool) and their peaks over the run so far; the
   pool is every particle inside it, or (pool connected) only their largest
   connected cluster, which leaves out droplets thrown from the pool.
   The peaks live in an internal fix (style SLM/MELTPOOL/PEAKS) so that they
   survive write_restart / read_restart.
------------------------------------------------------------------------- */

#ifndef LMP_COMPUTE_SLM_MELTPOOL_H
#define LMP_COMPUTE_SLM_MELTPOOL_H

#include "compute.h"
#include "fix.h"
#include "lmptype.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixSLMMeltpoolPeaks;

class ComputeSLMMeltpool : public Compute {
 public:
  // global vector, 0-based (c_ID[k+1] in input scripts)
  enum { TMAX = 0, XT, YT, ZT, LENGTH, WIDTH, DEPTH, RADIUS, VOLUME, MASS,
         PTMAX, PLENGTH, PWIDTH, PDEPTH, PRADIUS, PVOLUME, NVEC };
  enum { LIQUID = 0, ISOTHERM = 1 };
  enum { ALL = 0, CONNECTED = 1 };

  ComputeSLMMeltpool(class LAMMPS *, int, char **);
  ~ComputeSLMMeltpool() override;
  void init() override;
  void init_list(int, class NeighList *) override;
  void compute_vector() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;

 private:
  class FixSLM *hub;
  class NeighList *list;
  FixSLMMeltpoolPeaks *peaks;
  std::string id_peaks;
  int criterion;
  int top_auto;
  double ztop;
  int axis_flag;
  double axis[2];
  double vec[NVEC];
  int pool;       // ALL: every particle inside; CONNECTED: their largest cluster
  double link;    // CONNECTED: two particles inside are linked when this close (m)
  int nmax;
  double *label;    // CONNECTED: the smallest atom ID of the cluster, 0 outside

  std::vector<double> settings() const;
  void largest_cluster(std::vector<char> &in);
};

/* ----------------------------------------------------------------------
   internal: the peak values of one compute slm/meltpool, with restart.
   committed: peaks over the steps before 'step'; current: the latest
   evaluation on 'step' (a later evaluation on the same step replaces it, so
   the peaks do not depend on how often the compute is invoked in a step)
------------------------------------------------------------------------- */

class FixSLMMeltpoolPeaks : public Fix {
 public:
  enum { NPEAK = 6 };
  FixSLMMeltpoolPeaks(class LAMMPS *, int, char **);
  int setmask() override { return 0; }
  void write_restart(FILE *) override;
  void restart(char *) override;

  void update(bigint now, const double *values, double *out);

  std::vector<double> settings;    // of the compute, checked on restart
  std::vector<double> stored;      // settings + peaks read from a restart file
  double committed[NPEAK], current[NPEAK];
  bigint step;
};

}    // namespace LAMMPS_NS

#endif
