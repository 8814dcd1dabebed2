# USER-SLM: the two commands of README.md, and their parts.
#   make demo   - set up everything, run the main example (2 MPI ranks)
#   make test   - set up everything, run the fast test tier
# Every target is idempotent: a second run only redoes what changed.

PYTHON      ?= python3
VENV        := .venv
VPY         := $(VENV)/bin/python
LAMMPS_PIN  := lammps==2025.7.22.4.0
MPICH_PIN   := mpich==5.0.2
BUILD       := build
# make clean plugin NATIVE=ON: a plugin tuned for this CPU (-march=native, CMakeLists.txt)
NATIVE      ?= OFF
PLUGIN      := $(BUILD)/slmplugin.so
SOURCES     := $(wildcard src/USER-SLM/*.cpp src/USER-SLM/*.h) CMakeLists.txt cmake/SLMFindLAMMPS.cmake tests/unit/test_physics.cpp

.PHONY: all venv plugin demo test test-slow test-all bench clean

all: plugin

# the venv: pinned LAMMPS wheel + mpich, and our Python package (editable)
$(VENV)/.stamp: python/pyproject.toml Makefile
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet "$(LAMMPS_PIN)" "$(MPICH_PIN)" pytest
	$(VPY) -m pip install --quiet -e python
	@touch $@
venv: $(VENV)/.stamp

$(BUILD)/CMakeCache.txt: $(VENV)/.stamp CMakeLists.txt cmake/SLMFindLAMMPS.cmake
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSLM_LAMMPS=wheel -DSLM_PYTHON=$(abspath $(VPY)) -DSLM_NATIVE=$(NATIVE)
	@touch $@

$(PLUGIN): $(BUILD)/CMakeCache.txt $(SOURCES)
	cmake --build $(BUILD) -j 2
	@touch $@
plugin: $(PLUGIN)

demo: $(PLUGIN)
	$(VENV)/bin/slm demo --np 2 --out out/demo

test: $(PLUGIN)
	$(VPY) -m pytest -q -m "not slow" tests

test-slow: $(PLUGIN)
	$(VPY) -m pytest -q -m slow tests

test-all: $(PLUGIN)
	$(VPY) -m pytest -q tests

bench: $(PLUGIN)
	$(VENV)/bin/slm bench conduction --json out/bench_conduction.json

clean:
	rm -rf $(BUILD) out
