# Set-up is part of every target: a fresh clone needs only `make demo` or `make test`.
VENV ?= .venv
PYTHON ?= python3
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench bench-mujoco study clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[test]'
	touch $(STAMP)

## demo: the main job -- paper-sim simulated end to end, summary table, figures in out/paper-sim
demo: $(STAMP)
	$(VENV)/bin/dynaclimb simulate --preset paper-sim --leaps 40 --out out/paper-sim

## test: the whole test suite, slow physics runs included (what .ci/run runs)
test: $(STAMP)
	$(VENV)/bin/pytest

## test-fast: the suite without the tests marked slow
test-fast: $(STAMP)
	$(VENV)/bin/pytest -m "not slow"

## bench: seconds per simulated leap for both presets
bench: $(STAMP)
	$(VENV)/bin/python benchmarks/bench_leap.py

## bench-mujoco: dynaclimb beside the same robot in MuJoCo (installs the 'bench' extra), ~3 min
bench-mujoco: $(STAMP)
	$(VENV)/bin/pip install -q -e '.[bench]'
	$(VENV)/bin/python benchmarks/bench_mujoco.py --contact-study

## study: regenerate the numbers of docs/closed-form-vs-full-model.md
study: $(STAMP)
	$(VENV)/bin/python examples/closed_form_study.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
