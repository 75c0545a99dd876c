# Set-up is part of every target: a fresh clone needs only `make demo` or `make test`.
VENV ?= .venv
PYTHON ?= python3
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast figures bench bench-mujoco bench-engines study study-env docs-numbers clean

$(STAMP): pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[test,bench]'
	touch $(STAMP)

## demo: the main job -- paper-sim simulated end to end, summary table, the paper's figures in out/paper-sim
demo: $(STAMP)
	$(VENV)/bin/dynaclimb simulate --preset paper-sim --leaps 40 --out out/paper-sim
	$(VENV)/bin/dynaclimb figures --preset paper-sim --out out/paper-sim/figures

# The report's browser test drives Debian's chromium (never a downloaded browser build):
# installed here when it is missing and apt-get is available; otherwise that one test skips.
CHROMIUM := /usr/bin/chromium
$(CHROMIUM):
	@if command -v apt-get >/dev/null 2>&1; then \
	  echo "installing Debian's chromium for the report's browser test"; \
	  (apt-get update -q >/dev/null && apt-get install -y -q chromium >/dev/null) || \
	  echo "could not install chromium: the browser test will skip"; \
	else echo "no apt-get: the browser test will skip"; fi

## test: the whole test suite, slow physics runs included (what .ci/run runs), on every core;
## the engine is compiled into numba's cache first, by one process, so the test processes
## only load it
test: $(STAMP) | $(CHROMIUM)
	$(VENV)/bin/python tools/warm_engine.py
	$(VENV)/bin/pytest -n auto -m "slow or not slow"

## test-fast: the suite without the tests marked slow (what a bare pytest runs)
test-fast: $(STAMP)
	$(VENV)/bin/python tools/warm_engine.py
	$(VENV)/bin/pytest -n auto

## figures: regenerate the README's images in docs/img (and every figure in out/figures)
figures: $(STAMP)
	$(VENV)/bin/dynaclimb figures --preset paper-sim --out out/figures
	cp out/figures/fig5_phase.png out/figures/fig3_gaits.png docs/img/
	$(VENV)/bin/dynaclimb animate --preset paper-sim --leaps 12 --t0 0.3 --speed 0.2 \
	  --width 288 --height 368 --out docs/img/climb.gif

## bench: milliseconds per simulated leap, compiled engine and reference, both presets (into docs/numbers.json)
bench: $(STAMP)
	$(VENV)/bin/python benchmarks/bench_leap.py --numbers docs/numbers.json

## bench-mujoco: dynaclimb beside the same robot in MuJoCo (installs the 'bench' extra), ~3 min
bench-mujoco: $(STAMP)
	$(VENV)/bin/pip install -q -e '.[bench]'
	$(VENV)/bin/python benchmarks/bench_mujoco.py --contact-study

## bench-engines: MuJoCo, the compiled engine and the reference on six cases, one table, ~15 min (into docs/numbers.json)
bench-engines: $(STAMP)
	$(VENV)/bin/python benchmarks/bench_engines.py --numbers docs/numbers.json

## study: regenerate the numbers of docs/closed-form-vs-full-model.md
study: $(STAMP)
	$(VENV)/bin/python examples/closed_form_study.py

## study-env: regenerate docs/environment-study.md and its figures (tapers, ledges, random pegs), ~5 min on 2 cores
study-env: $(STAMP)
	$(VENV)/bin/python examples/environment_study.py --workers 2

## docs-numbers: recompute the numbers the README and docs/ quote and rewrite them (docs/numbers.json)
docs-numbers: $(STAMP)
	$(VENV)/bin/python tools/docs_numbers.py update

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
