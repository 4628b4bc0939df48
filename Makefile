# Targets a developer or CI uses. PYTHON may point at a virtual environment's interpreter.
PYTHON ?= python3

.PHONY: install test lint golden check-golden

install:
	$(PYTHON) -m pip install -e '.[test]'

test:
	$(PYTHON) -m pytest

lint:
	$(PYTHON) -m ruff check manipcli tests

# Regenerate the stored results of specs/ (read the diff before committing it).
golden:
	$(PYTHON) -m manipcli.golden regenerate specs golden
