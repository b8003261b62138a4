# Two commands for a fresh machine: `make demo` and `make test`. Each sets everything up on
# first use (.venv from requirements.txt, then a colcon build into install/) and reuses it after.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
VENV_STAMP := $(VENV)/.installed
BUILD_STAMP := install/.built
SOURCES := $(shell find src -type f -not -path '*/__pycache__/*' -not -name '*.pyc') colcon.meta
ENV := . tools/env.sh &&

.PHONY: venv build test demo bench clean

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

test: build
	$(ENV) python -m pytest -q tests

demo: build
	./edt run case1 --controller on_off --orbits 2 --bag runs/demo.mcap

bench: build
	$(ENV) python -m bench.run

clean:
	rm -rf build install log .cache
