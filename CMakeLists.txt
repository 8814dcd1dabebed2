cmake_minimum_required(VERSION 3.16)
project(USER-SLM VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SLMFindLAMMPS)

set(SLM_SOURCES
  src/USER-SLM/slm_plugin.cpp
  src/USER-SLM/fix_slm.cpp
  src/USER-SLM/compute_slm_meltpool.cpp
  src/USER-SLM/fix_slm_temperature.cpp
  src/USER-SLM/fix_slm_dt.cpp
  src/USER-SLM/fix_slm_source.cpp
  src/USER-SLM/fix_slm_laser.cpp
  src/USER-SLM/fix_slm_loss.cpp
  src/USER-SLM/fix_slm_shift.cpp
  src/USER-SLM/compute_slm_energy.cpp
  src/USER-SLM/pair_slm.cpp
  src/USER-SLM/pair_slm_conduction.cpp
  src/USER-SLM/pair_slm_flow.cpp
  src/USER-SLM/pair_slm_surface.cpp)

# a MODULE: symbols of LAMMPS and MPI resolve from the host process at load time
add_library(slmplugin MODULE ${SLM_SOURCES})
target_link_libraries(slmplugin PRIVATE slm_lammps)
target_compile_definitions(slmplugin PRIVATE SLM_VERSION="${PROJECT_VERSION}")
target_include_directories(slmplugin PRIVATE src/USER-SLM)
set_target_properties(slmplugin PROPERTIES PREFIX "" SUFFIX ".so")
# linked in link/, then renamed into place: a process that has slmplugin.so loaded
# (a long run) keeps its own file, where a linker rewriting it in place would
# change the pages it has mapped
set_target_properties(slmplugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/link)
set(SLM_PLACE ${CMAKE_COMMAND} -E copy $<TARGET_FILE:slmplugin> ${CMAKE_BINARY_DIR}/slmplugin.so.new
  COMMAND ${CMAKE_COMMAND} -E rename ${CMAKE_BINARY_DIR}/slmplugin.so.new ${CMAKE_BINARY_DIR}/slmplugin.so)
add_custom_command(TARGET slmplugin POST_BUILD COMMAND ${SLM_PLACE} VERBATIM)
# and again whenever the placed file is missing (deleted or moved aside) with the
# link up to date, for every build of all targets
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/slmplugin.so COMMAND ${SLM_PLACE} DEPENDS slmplugin VERBATIM)
add_custom_target(slmplugin_placed ALL DEPENDS ${CMAKE_BINARY_DIR}/slmplugin.so)
# -fno-math-errno: std::sqrt in the pair loops becomes one instruction (no
# errno branch); no style reads errno
target_compile_options(slmplugin PRIVATE -Wall -Wextra -Wno-unused-parameter -fno-math-errno)
# the vector units of the build machine (AVX2/FMA...): about 20 % faster on the
# complete model (doc/verification.md, benchmarks), but the plugin then needs a
# CPU with the same instruction sets; off by default
option(SLM_NATIVE "tune slmplugin.so for the CPU of the build machine (-march=native)" OFF)
if(SLM_NATIVE)
  target_compile_options(slmplugin PRIVATE -march=native)
endif()
# the pair loops in three clones, baseline x86-64, x86-64-v3 (AVX2) and
# x86-64-v4 (AVX-512); the loader picks the one the CPU runs (GCC
# target_clones, slm_rows.h); the plugin stays portable.  No contraction into
# FMA: the clones (and a NATIVE build)
# give bitwise the same results on every CPU.
option(SLM_CLONES "AVX2 and AVX-512 clones of the pair loops beside the baseline code (x86-64, GCC)" ON)
target_compile_options(slmplugin PRIVATE -ffp-contract=off)
if(SLM_CLONES AND NOT SLM_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64"
   AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  target_compile_definitions(slmplugin PRIVATE SLM_USE_CLONES)
endif()

# unit tests of the header-only physics (kernel, property laws, H <-> T)
add_executable(slm_unit_tests tests/unit/test_physics.cpp)
target_include_directories(slm_unit_tests PRIVATE src/USER-SLM)
