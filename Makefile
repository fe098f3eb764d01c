# make demo | make test | make bench: each sets up .venv (once) and runs.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python

# DDS discovery stays on this machine, on domains of our own (override on the command line:
# make test ROS_DOMAIN_ID=12); the benchmarks choose theirs per process.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
ROS_DOMAIN_ID = 57
demo: ROS_DOMAIN_ID = 58
export ROS_DOMAIN_ID

.PHONY: all demo test bench lint clean

all: test

$(VENV)/.runtime-installed: requirements.txt requirements-offline.txt requirements-physics.txt \
		setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt \
		-r requirements-offline.txt -r requirements-physics.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --config-settings editable_mode=compat -e .
	touch $@

$(VENV)/.test-installed: $(VENV)/.runtime-installed requirements-test.txt
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-test.txt
	touch $@

demo: $(VENV)/.runtime-installed
	$(PY) scripts/demo.py

test: $(VENV)/.test-installed
	$(PY) -m pytest -ra

bench: $(VENV)/.test-installed
	$(PY) benchmarks/run_all.py

lint: $(VENV)/.test-installed
	$(PY) -m pytest -ra -m linter

clean:
	rm -rf $(VENV) build install log *.egg-info
