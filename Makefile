# The two commands of the README: `make run` (the main job) and `make test`.
# Both create .venv with the system's python3 if it is missing and install the
# package into it (editable), so a fresh machine needs nothing but Python 3 and make.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: run test test-fast test-oldest mutation benchmark reproduction figures learning clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.core: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.test: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

# Where torch is missing, torch==2.13.0 first: our machines hold a CPU build of it, while the
# extra's plain torch>=2.1 would fetch a CUDA build of several GB. Elsewhere, install the
# torch you want first; the extra then adds none.
$(VENV)/.learning: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/python -c 'import torch' 2>/dev/null || $(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e '.[learning]'
	touch $@

run: $(VENV)/.core
	$(BIN)/cx4-suite eval pick_place

# One pytest-xdist worker per core, each module's tests on one worker (its module fixtures
# made once), the modules that hold slow tests handed out first (tests/conftest.py orders
# them; xdist's own order, by test count, left a 32 s one-test module for last). TEST_ARGS passes more, e.g. make test TEST_ARGS='tests/test_fsm.py -x'.
# Bytecode is written even where PYTHONDONTWRITEBYTECODE is set (as on our machines): each
# worker then loads the test modules pytest rewrote instead of rewriting all of them again
# (a collection of 8 s down to 3.5 s), and each process a test starts loads cx4_suite's.
PARALLEL := -n auto --dist loadscope --no-loadscope-reorder
PYTEST := PYTHONDONTWRITEBYTECODE= $(BIN)/pytest

test: $(VENV)/.test
	$(PYTEST) $(PARALLEL) $(TEST_ARGS)

test-fast: $(VENV)/.test
	$(PYTEST) $(PARALLEL) -m 'not slow' $(TEST_ARGS)

# The golden numbers and dm_control's non-public API on the oldest versions setup.cfg
# allows (constraints-oldest.txt), in a venv of their own; `make test` has the newest.
OLDEST := .venv-oldest

$(OLDEST)/.test: setup.cfg pyproject.toml constraints-oldest.txt Makefile
	$(PYTHON) -m venv $(OLDEST)
	$(OLDEST)/bin/python -m pip install --quiet --upgrade pip
	$(OLDEST)/bin/pip install --quiet -c constraints-oldest.txt -e '.[plot]' 'pytest>=7'
	touch $@

test-oldest: $(OLDEST)/.test
	$(OLDEST)/bin/pytest -m golden tests/test_reliability.py tests/test_readme.py
	$(OLDEST)/bin/pytest tests/test_dm_control_adapter.py

# Not part of `make test`: mutmut 3 over the modules that hold rules, each against the tests
# that cover it, on the committed tree (git archive HEAD); writes TESTING.md. In a venv of
# its own, so that mutmut's dependencies stay out of the test venv. MUTATION_ARGS passes
# options, e.g. make mutation MUTATION_ARGS='--modules grasp,rewards --out /tmp/TESTING.md';
# --merge keeps TESTING.md's rows of the modules not run whose module and tests are unchanged
# since the row's commit: make mutation MUTATION_ARGS='--modules fsm --merge'.
MUTATION := .venv-mutation

$(MUTATION)/.mutation: setup.cfg pyproject.toml
	$(PYTHON) -m venv $(MUTATION)
	$(MUTATION)/bin/python -m pip install --quiet --upgrade pip
	$(MUTATION)/bin/pip install --quiet -e '.[test,mutation]'
	touch $@

mutation: $(MUTATION)/.mutation
	$(MUTATION)/bin/python tests/mutation.py $(MUTATION_ARGS)

benchmark: $(VENV)/.test
	$(BIN)/python benchmarks/run_benchmarks.py

reproduction: $(VENV)/.test
	$(BIN)/python benchmarks/reproduction.py --out REPRODUCTION.md

figures: $(VENV)/.test
	$(BIN)/python docs/make_figures.py

# Not part of `make test`: trains the learning recipes (hours on 2 cores). LEARNING_ARGS
# passes options, e.g. a smoke run: make learning LEARNING_ARGS='--scale 0.02 --out /tmp/LEARNING.md'.
learning: $(VENV)/.learning
	$(BIN)/python benchmarks/learning.py --out LEARNING.md $(LEARNING_ARGS)

clean:
	rm -rf $(VENV) $(OLDEST) $(MUTATION) out/mutation build dist *.egg-info .pytest_cache .hypothesis
