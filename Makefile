# gastro: two commands from a fresh clone.
#   make test   set up .venv (pinned), colcon build, run every package's tests
#   make test-fast   the pure cores' tests only (no graph, no browser): under a minute
#   make demo   set up, build, run the paper's experiments on the simulated rig
# Everything runs with bash so scripts/env.sh (venv + colcon overlay) can be sourced.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
VENV_STAMP := $(VENV)/.gastro-installed
ENV := source scripts/env.sh &&
PYTEST_ARGS ?=

.PHONY: all venv build test test-fast demo bench identify-demo contact-demo clean distclean

all: test

$(VENV_STAMP): requirements.txt constraints.txt
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	ln -sf ../../tools/ros2 $(VENV)/bin/ros2
	@touch $@

venv: $(VENV_STAMP)

# scripts/build.sh: colcon build (--symlink-install keeps the Python sources live), skipped
# when nothing colcon reads changed; then numba's kernels compiled into (or loaded from) their cache.
build: $(VENV_STAMP)
	$(ENV) scripts/build.sh

test: build
	$(ENV) scripts/run_tests.sh $(PYTEST_ARGS)

test-fast: build
	$(ENV) scripts/run_tests.sh --fast $(PYTEST_ARGS)

demo: build
	$(ENV) scripts/demo.sh $(if $(FULL),--full,) $(if $(PROFILES),--profiles $(PROFILES),)

identify-demo: build
	$(ENV) scripts/identify_demo.sh

contact-demo: build
	$(ENV) scripts/contact_demo.sh $(CONTACT_DEMO_ARGS)

bench: build
	$(ENV) scripts/bench.sh

clean:
	rm -rf build install log

distclean: clean
	rm -rf $(VENV)
