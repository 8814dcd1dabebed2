# USER-SLM: locate the host LAMMPS and its MPI, and check that they fit.
#
# SLM_LAMMPS selects the route:
#   wheel   : the PyPI wheel `lammps` in the Python given by SLM_PYTHON (the
#             wheel's own CMake config has a wrong import prefix, so it is not used)
#   package : find_package(LAMMPS) (set LAMMPS_DIR or CMAKE_PREFIX_PATH)
#   source  : a LAMMPS source tree LAMMPS_SOURCE_DIR plus the library or binary
#             built from it, LAMMPS_LIBRARY (needed for the package/MPI checks)
#   auto    : source if LAMMPS_SOURCE_DIR is set, else wheel if SLM_PYTHON has
#             the wheel, else package
#
# Result: INTERFACE target slm_lammps (headers, definitions, MPI headers) and
# SLM_LAMMPS_VERSION_NUMBER (YYYYMMDD).

set(SLM_LAMMPS "auto" CACHE STRING "LAMMPS to build against: auto|wheel|package|source")
set_property(CACHE SLM_LAMMPS PROPERTY STRINGS auto wheel package source)
set(SLM_LAMMPS_SIZES "LAMMPS_SMALLBIG" CACHE STRING
    "integer sizes of the host LAMMPS (source route only; must match its build)")

if(NOT SLM_PYTHON)
  if(EXISTS "${CMAKE_SOURCE_DIR}/.venv/bin/python")
    set(SLM_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python")
  else()
    find_package(Python3 COMPONENTS Interpreter)
    set(SLM_PYTHON "${Python3_EXECUTABLE}")
  endif()
endif()

function(slm_month_number name out)
  set(months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)
  list(FIND months "${name}" idx)
  math(EXPR n "${idx} + 1")
  if(n LESS 10)
    set(n "0${n}")
  endif()
  set(${out} ${n} PARENT_SCOPE)
endfunction()

set(_route "${SLM_LAMMPS}")
if(_route STREQUAL "auto")
  if(LAMMPS_SOURCE_DIR)
    set(_route source)
  else()
    set(_route package)
    if(SLM_PYTHON)
      execute_process(COMMAND "${SLM_PYTHON}" -c "import importlib.util as u; s=u.find_spec('lammps'); print(s.origin if s else '')"
                      OUTPUT_VARIABLE _origin OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(_origin)
        get_filename_component(_dir "${_origin}" DIRECTORY)
        if(EXISTS "${_dir}/include/lammps/lammps.h")
          set(_route wheel)
        endif()
      endif()
    endif()
  endif()
endif()
message(STATUS "USER-SLM: building against LAMMPS via route '${_route}'")

add_library(slm_lammps INTERFACE)
set(_mpi_includes "")

if(_route STREQUAL "wheel")
  execute_process(
    COMMAND "${SLM_PYTHON}" -c [=[
import importlib.util as u, importlib.metadata as m, os
s = u.find_spec('lammps')
d = os.path.dirname(s.origin)
print(d)
print(m.version('lammps'))
try:
    h = [p for p in m.files('mpich') if p.name == 'mpi.h']
    print(os.path.dirname(str(h[0].locate())) if h else '')
except m.PackageNotFoundError:
    print('')
]=]
    OUTPUT_VARIABLE _out RESULT_VARIABLE _rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "USER-SLM: '${SLM_PYTHON}' has no lammps wheel. Run 'make venv' or "
                        "pip install lammps==2025.7.22.4.0 mpich, or choose -DSLM_LAMMPS=package|source.")
  endif()
  string(REPLACE "\n" ";" _out "${_out}")
  list(GET _out 0 _wheel_dir)
  list(GET _out 1 _wheel_version)
  list(LENGTH _out _n)
  set(_mpich_inc "")
  if(_n GREATER 2)
    list(GET _out 2 _mpich_inc)
  endif()
  if(NOT _mpich_inc)
    message(FATAL_ERROR "USER-SLM: the lammps wheel needs the 'mpich' PyPI package in the same "
                        "Python (${SLM_PYTHON}); its mpi.h was not found. pip install mpich.")
  endif()
  string(REGEX MATCH "^([0-9]+)\\.([0-9]+)\\.([0-9]+)" _m "${_wheel_version}")
  math(EXPR SLM_LAMMPS_VERSION_NUMBER "${CMAKE_MATCH_1} * 10000 + ${CMAKE_MATCH_2} * 100 + ${CMAKE_MATCH_3}")
  target_include_directories(slm_lammps INTERFACE "${_wheel_dir}/include/lammps")
  # the wheel's pkg-config file records the integer sizes it was built with
  file(STRINGS "${_wheel_dir}/pkgconfig/liblammps.pc" _cflags REGEX "^Cflags:")
  string(REGEX MATCH "LAMMPS_[A-Z]+" _sizes "${_cflags}")
  if(NOT _sizes)
    set(_sizes LAMMPS_SMALLBIG)
  endif()
  target_compile_definitions(slm_lammps INTERFACE ${_sizes})
  set(_mpi_includes "${_mpich_inc}")
  set(SLM_LAMMPS_LIBRARY "${_wheel_dir}/liblammps.so")

elseif(_route STREQUAL "package")
  find_package(LAMMPS CONFIG)
  if(NOT LAMMPS_FOUND)
    message(FATAL_ERROR "USER-SLM: find_package(LAMMPS) found no LAMMPS. Set LAMMPS_DIR to the "
                        "folder holding LAMMPSConfig.cmake, or use -DLAMMPS_SOURCE_DIR=..., or the "
                        "wheel route (-DSLM_LAMMPS=wheel).")
  endif()
  get_target_property(_inc LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(_defs LAMMPS::lammps INTERFACE_COMPILE_DEFINITIONS)
  target_include_directories(slm_lammps INTERFACE ${_inc})
  if(_defs)
    target_compile_definitions(slm_lammps INTERFACE ${_defs})
  endif()
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(_mpi_includes "${MPI_CXX_INCLUDE_DIRS}")
  get_target_property(SLM_LAMMPS_LIBRARY LAMMPS::lammps LOCATION)
  if(LAMMPS_VERSION MATCHES "^2[0-9][0-9][0-9][01][0-9][0-3][0-9]$")
    # a CMake install of LAMMPS: LAMMPSConfigVersion.cmake says YYYYMMDD
    set(SLM_LAMMPS_VERSION_NUMBER "${LAMMPS_VERSION}")
  elseif(LAMMPS_VERSION MATCHES "^([0-9]+)\\.([0-9]+)\\.([0-9]+)")
    math(EXPR SLM_LAMMPS_VERSION_NUMBER "${CMAKE_MATCH_1} * 10000 + ${CMAKE_MATCH_2} * 100 + ${CMAKE_MATCH_3}")
  else()
    message(FATAL_ERROR "USER-SLM: cannot read the LAMMPS version '${LAMMPS_VERSION}' "
                        "reported by ${LAMMPS_DIR}")
  endif()

elseif(_route STREQUAL "source")
  if(NOT EXISTS "${LAMMPS_SOURCE_DIR}/src/lammps.h")
    message(FATAL_ERROR "USER-SLM: LAMMPS_SOURCE_DIR='${LAMMPS_SOURCE_DIR}' is not a LAMMPS "
                        "source tree (no src/lammps.h)")
  endif()
  if(NOT LAMMPS_LIBRARY OR NOT EXISTS "${LAMMPS_LIBRARY}")
    message(FATAL_ERROR "USER-SLM: with LAMMPS_SOURCE_DIR also give LAMMPS_LIBRARY, the "
                        "liblammps.so (or lmp binary) built from that tree, so that its packages "
                        "and MPI can be checked")
  endif()
  target_include_directories(slm_lammps INTERFACE "${LAMMPS_SOURCE_DIR}/src")
  target_compile_definitions(slm_lammps INTERFACE ${SLM_LAMMPS_SIZES})
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(_mpi_includes "${MPI_CXX_INCLUDE_DIRS}")
  set(SLM_LAMMPS_LIBRARY "${LAMMPS_LIBRARY}")
  file(STRINGS "${LAMMPS_SOURCE_DIR}/src/version.h" _v REGEX "LAMMPS_VERSION \"")
  string(REGEX MATCH "\"([0-9]+) ([A-Za-z]+) ([0-9]+)" _m "${_v}")
  slm_month_number(${CMAKE_MATCH_2} _mm)
  set(_dd ${CMAKE_MATCH_1})
  if(_dd LESS 10)
    set(_dd "0${_dd}")
  endif()
  set(SLM_LAMMPS_VERSION_NUMBER "${CMAKE_MATCH_3}${_mm}${_dd}")
else()
  message(FATAL_ERROR "USER-SLM: SLM_LAMMPS='${SLM_LAMMPS}' is not auto, wheel, package or source")
endif()

target_include_directories(slm_lammps INTERFACE ${_mpi_includes})
target_compile_definitions(slm_lammps INTERFACE SLM_LAMMPS_VERSION=${SLM_LAMMPS_VERSION_NUMBER})
message(STATUS "USER-SLM: LAMMPS version ${SLM_LAMMPS_VERSION_NUMBER}, library ${SLM_LAMMPS_LIBRARY}")

# --- the host LAMMPS must have the SPH and PLUGIN packages -----------------
file(STRINGS "${SLM_LAMMPS_LIBRARY}" _sph REGEX "PairSPHHeatConduction" LIMIT_COUNT 1)
file(STRINGS "${SLM_LAMMPS_LIBRARY}" _plugin REGEX "plugin_auto_load" LIMIT_COUNT 1)
if(NOT _sph)
  message(FATAL_ERROR "USER-SLM: the LAMMPS in ${SLM_LAMMPS_LIBRARY} lacks the SPH package "
                      "(atom_style sph). Rebuild LAMMPS with -DPKG_SPH=on.")
endif()
if(NOT _plugin)
  message(FATAL_ERROR "USER-SLM: the LAMMPS in ${SLM_LAMMPS_LIBRARY} lacks the PLUGIN package, "
                      "so it cannot load slmplugin.so. Rebuild LAMMPS with -DPKG_PLUGIN=on.")
endif()

# --- mpi.h must belong to the MPI that LAMMPS was linked with --------------
file(STRINGS "${SLM_LAMMPS_LIBRARY}" _libmpi REGEX "^libmpi[a-z_]*\\.so\\.[0-9]+$")
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_INCLUDES ${_mpi_includes})
check_cxx_source_compiles("#include <mpi.h>\n#ifndef MPICH_VERSION\n#error no\n#endif\nint main(){return 0;}" SLM_MPI_IS_MPICH)
check_cxx_source_compiles("#include <mpi.h>\n#ifndef OMPI_MAJOR_VERSION\n#error no\n#endif\nint main(){return 0;}" SLM_MPI_IS_OMPI)
unset(CMAKE_REQUIRED_INCLUDES)
if(SLM_MPI_IS_MPICH)
  set(_want "libmpi.so.12")
  set(_impl "MPICH")
elseif(SLM_MPI_IS_OMPI)
  set(_want "libmpi.so.40")
  set(_impl "Open MPI")
else()
  message(FATAL_ERROR "USER-SLM: no usable mpi.h (MPICH or Open MPI) in '${_mpi_includes}'")
endif()
if(_libmpi)
  list(GET _libmpi 0 _libmpi)
  if(NOT _libmpi STREQUAL _want)
    message(FATAL_ERROR "USER-SLM: MPI mismatch. LAMMPS (${SLM_LAMMPS_LIBRARY}) is linked with "
                        "${_libmpi}, but mpi.h in '${_mpi_includes}' is ${_impl} (${_want}). "
                        "A plugin built with another MPI aborts with 'Invalid communicator'. "
                        "Use the MPI that LAMMPS was built with (for the wheel: the venv's mpich).")
  endif()
  message(STATUS "USER-SLM: MPI ${_impl}, matches LAMMPS's ${_libmpi}")
else()
  message(WARNING "USER-SLM: could not tell which libmpi ${SLM_LAMMPS_LIBRARY} needs; "
                  "assuming ${_impl} is right")
endif()
