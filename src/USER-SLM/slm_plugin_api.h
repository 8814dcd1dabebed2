/* -*- c++ -*- ----------------------------------------------------------
   USER-SLM: the LAMMPS plugin registration interface.  The PyPI wheel does
   not ship lammpsplugin.h, so the (stable, C) layout is declared here.
------------------------------------------------------------------------- */

#ifndef SLM_PLUGIN_API_H
#define SLM_PLUGIN_API_H

#ifndef SLM_VERSION
#define SLM_VERSION "0.1.0"
#endif

extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

#endif
