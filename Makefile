# Two commands for a fresh machine: `make demo` and `make test`. Each sets everything up on
# first use (.venv from requirements.txt, then a colcon build into install/) and reuses it after.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
VENV_STAMP := $(VENV)/.installed
BUILD_STAMP := install/.built
SOURCES := $(shell find src -type f -not -path '*/__pycache__/*' -not -name '*.pyc') colcon.meta
ENV := . tools/env.sh &&

.PHONY: venv build test test-fast demo bench reproduce clean

venv: $(VENV_STAMP)

$(VENV_STAMP): requirements.txt
	@command -v $(PYTHON) >/dev/null || { echo "make: $(PYTHON) is needed (ROS 2 Jazzy wheels are built for Python 3.11)" >&2; exit 2; }
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet -r requirements.txt
	touch $@

build: $(BUILD_STAMP)

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	. $(VENV)/bin/activate && colcon --log-base log build --base-paths src --build-base build \
	  --install-base install
	touch $@

# Two pytest-xdist workers (this machine and CI have 2 cores); --dist loadgroup runs all graph
# tests on one worker one after the other and keeps each other file on one worker
# (tests/conftest.py). TEST_WORKERS=0 runs the suite in one process.
TEST_WORKERS ?= 2
PYTEST := python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup

test: build
	$(ENV) $(PYTEST) tests

# A developer's quick subset: the suite without the graph tests (ROS nodes and processes) and
# the long simulations (pytest markers "graph" and "slow", tests/conftest.py)
test-fast: build
	$(ENV) $(PYTEST) -m "not graph and not slow" tests

# Case 1 captured at the main satellite (the reading that does not tumble), the law that removes
# libration energy (libration_modulator at the report's setting: the angle from the vertical
# below 1 deg from orbit 3 at 8 % of always-on's deorbit rate) in its own process, a little over
# two orbits recorded (the capture lengthens the orbit, and the analysis lists complete orbits
# only), then the bag's analysis and plots
demo: build
	./edt run case1 --set capture.node=main --controller libration_modulator \
	  --controller-param gain=5 --controller-param base_fraction=0.1 --controller-param roll_weight=10 \
	  --orbits 2.05 --bag runs/demo.mcap
	./edt analyze runs/demo.mcap --plots runs/demo-plots

bench: build
	$(VENV)/bin/pip install --quiet -r bench/requirements.txt
	$(ENV) python -m bench.run

# The paper's studies on a local Dask cluster of two workers: writes reproduction/REPORT.md
reproduce: build
	./edt reproduce --section all --workers 2

clean:
	rm -rf build install log .cache
