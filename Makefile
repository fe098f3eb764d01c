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

# pip says what it collects; each step says first what it installs. Bytecode is compiled on
# first import instead of for every file of every package (half of pip's time), so Python may
# write it here even where the environment says PYTHONDONTWRITEBYTECODE (else every start of
# the node would compile numba's and rclpy's sources again, seconds each time).
PIP := $(PY) -m pip install --disable-pip-version-check --no-compile
unexport PYTHONDONTWRITEBYTECODE

# numba and this package first: the kernels then compile (inverse_dynamics_node --precompile,
# about a minute of two cores) while pip installs ROS and the offline tools' libraries, which
# they do not need.
$(VENV)/.runtime-installed: requirements.txt requirements-offline.txt requirements-physics.txt \
		setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@echo 'make: installing numpy, numba and PyYAML into $(VENV) (about 10 s) ...'
	$(PIP) -c requirements.txt numpy numba llvmlite PyYAML
	@echo 'make: installing inverse_dynamics itself (editable) ...'
	$(PIP) --quiet --no-deps --config-settings editable_mode=compat -e .
	@echo 'make: compiling the numba kernels into their disk cache, in the background (about a minute, once) ...'
	@$(VENV)/bin/inverse_dynamics_node --precompile & precompile=$$!; \
	echo 'make: installing rclpy and the ROS 2 messages, from their PyPI wheels (about 20 s) ...' \
	&& $(PIP) -r requirements.txt \
	&& echo 'make: installing rosbags, matplotlib, sympy and scipy for the offline tools (about 20 s) ...' \
	&& $(PIP) -r requirements-offline.txt \
	&& echo 'make: installing MuJoCo for the physics plant (simulate_arm) and its tests (about 10 s) ...' \
	&& $(PIP) -r requirements-physics.txt \
	|| { kill $$precompile; exit 1; }; \
	echo 'make: waiting for the numba kernels ...'; wait $$precompile
	touch $@

$(VENV)/.test-installed: $(VENV)/.runtime-installed requirements-test.txt
	@echo 'make: installing pytest, Pinocchio, colcon and the linters for the tests ...'
	$(PIP) -r requirements-test.txt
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
