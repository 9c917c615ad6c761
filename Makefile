# The two commands of the README: `make run` (the main job) and `make test`.
# Both create .venv with the system's python3 if it is missing and install the
# package into it (editable), so a fresh machine needs nothing but Python 3 and make.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: run test test-fast benchmark reproduction figures clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.core: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.test: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

run: $(VENV)/.core
	$(BIN)/cx4-suite eval pick_place

test: $(VENV)/.test
	$(BIN)/pytest

test-fast: $(VENV)/.test
	$(BIN)/pytest -m 'not slow'

benchmark: $(VENV)/.test
	$(BIN)/python benchmarks/run_benchmarks.py

reproduction: $(VENV)/.test
	$(BIN)/python benchmarks/reproduction.py --out REPRODUCTION.md

figures: $(VENV)/.test
	$(BIN)/python docs/make_figures.py

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .hypothesis
