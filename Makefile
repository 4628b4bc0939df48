# `make test` works on a fresh machine: it makes the virtual environment $(VENV) if it is missing,
# installs the project with its test dependencies there, and runs the test suite.
VENV ?= .venv
PYTHON := $(VENV)/bin/python
STAMP := $(VENV)/.manipcli-installed

.PHONY: install test lint golden bench docs fuzz

$(PYTHON):
	python3 -m venv $(VENV)

$(STAMP): pyproject.toml | $(PYTHON)
	$(PYTHON) -m pip install --quiet -e '.[test,plot,urdf]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(PYTHON) -m pytest

# Lint and types: ruff on the package, the tests and the benchmarks; mypy on the package.
lint: $(STAMP)
	$(PYTHON) -m pip install --quiet ruff mypy
	$(PYTHON) -m ruff check manipcli tests bench
	$(PYTHON) -m mypy manipcli

# Regenerate the stored results of specs/ (read the diff, and explain every changed number in the
# commit that stores it); the files that give actuator limits get their polytopes (--polytopes).
golden: $(STAMP)
	$(PYTHON) -m manipcli.golden regenerate specs golden

# Regenerate the pictures in docs/ with the tool itself (the README shows docs/fivebar_cases.png,
# docs/plots.md docs/fivebar_polytopes.png, docs/design.md the five-bar's atlas docs/fivebar_atlas.png).
docs: $(STAMP)
	$(VENV)/bin/manip plot specs/fivebar_a.yaml specs/fivebar_b.yaml specs/fivebar_c.yaml -o docs/fivebar_cases.png
	$(VENV)/bin/manip plot specs/fivebar_a_limits.yaml specs/fivebar_b_limits.yaml specs/fivebar_c_limits.yaml \
		-e kinematic,active_force --polytopes -o docs/fivebar_polytopes.png
	$(VENV)/bin/manip design specs/fivebar_a.yaml --param A.j1.a=0.8:1.6:9 --param B.j5.a=1.0:1.8:9 \
		--vary j1=-0.5:2.5:31 --vary j5=0.8:3.8:31 --task translation -o docs/fivebar_design.csv
	$(VENV)/bin/manip plot-design docs/fivebar_design.csv -o docs/fivebar_atlas.png

# Benchmarks: sweep throughput, cold start, growth with fingers, memory; writes docs/performance.md.
bench: $(STAMP)
	$(PYTHON) bench/run.py

# The long fuzzing campaign: 10 000 mutated mechanism files through the command line; every case
# must end with exit code 0 or 1 and a message. Failing cases are saved in fuzz-failures/ (move the
# ones worth keeping to tests/fuzz_corpus/). Options: FUZZ_CASES, FUZZ_SEED.
FUZZ_CASES ?= 10000
FUZZ_SEED ?= 0
fuzz: $(STAMP)
	$(PYTHON) tests/fuzz_campaign.py --cases $(FUZZ_CASES) --seed $(FUZZ_SEED) --save fuzz-failures
