# Two commands set up a fresh machine: `make run` and `make test`.
# Both install the exact versions in constraints.txt (the lock the suite last passed with);
# `make lock` refreshes that lock from the newest releases, `make test-latest` only tests them.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# .installed-run: what running needs (fcgrasp and its dependencies); .installed: that plus
# the dev tools (pytest, ruff, ...) and the test suite's example plugin
RUN_STAMP := $(VENV)/.installed-run
STAMP := $(VENV)/.installed
LOCK := constraints.txt
# a throw-away venv with the newest releases the registry has (no constraints)
LATEST ?= .venv-latest
LBIN := $(LATEST)/bin
RUN_PROJECT := -e .
PROJECT := -e '.[dev]' -e tests/plugins/example_plugin

.PHONY: run test lint format bench clean test-latest lock

$(RUN_STAMP): pyproject.toml $(LOCK)
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c $(LOCK) $(RUN_PROJECT)
	touch $(RUN_STAMP)

$(STAMP): $(RUN_STAMP) tests/plugins/example_plugin/pyproject.toml
	$(BIN)/pip install -q -c $(LOCK) $(PROJECT)
	touch $(STAMP)

# the compiled kernels, compiled once as a visible step (`fcgrasp compile`, numba's cache)
# again whenever a source file changes
COMPILED := $(VENV)/.compiled
SOURCES := $(wildcard framework/fcgrasp/*.py framework/fcgrasp/*/*.py plugins/fcgrasp_builtin/*.py plugins/fcgrasp_builtin/*/*.py)

$(COMPILED): $(RUN_STAMP) $(SOURCES)
	$(BIN)/fcgrasp compile
	touch $(COMPILED)

## run the main job on the embedded default config (installs only what running needs)
run: $(COMPILED)
	$(BIN)/fcgrasp run

## lint, format check, the import layers and the whole test suite
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports
	$(BIN)/pytest

## the whole suite in a fresh venv against the newest releases (pyproject's ranges, no lock)
test-latest:
	rm -rf $(LATEST)
	$(PY) -m venv $(LATEST)
	$(LBIN)/pip install -q --upgrade pip
	$(LBIN)/pip install -q $(PROJECT)
	$(LBIN)/ruff check .
	$(LBIN)/ruff format --check .
	$(LBIN)/lint-imports
	$(LBIN)/pytest

## refresh the lock: the newest releases, written to constraints.txt only if the suite passes
lock: test-latest
	{ echo "# The exact versions \`make test\` last passed with (Python $$($(LBIN)/python -c 'import sys; print("%d.%d" % sys.version_info[:2])'))."; \
	  echo "# Refreshed by \`make lock\` (README, 'Dependencies'); used by \`make run\` and \`make test\`."; \
	  $(LBIN)/pip freeze --exclude-editable; } > $(LOCK).tmp
	mv $(LOCK).tmp $(LOCK)
	@echo "wrote $(LOCK); commit it"

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

bench: $(STAMP)
	$(BIN)/fcgrasp bench table --quick

clean:
	rm -rf $(VENV) $(LATEST) build *.egg-info framework/*.egg-info
