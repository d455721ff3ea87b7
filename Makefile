# Two commands matter: `make run` serves the app on http://127.0.0.1:8000 and `make test` runs
# the whole suite. Both create .venv in the checkout and install what they need into it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PIP := $(BIN)/python -m pip
HOST ?= 127.0.0.1
PORT ?= 8000

.PHONY: run test test-fast test-repeat fuzz lint bench openapi clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# An editable install leaves the code uncompiled, and with PYTHONDONTWRITEBYTECODE set (this
# machine's images, many containers) every command and server start would compile all of it
# (0.25 s): it is compiled here, as pip compiles what it installs, and again before the bench.
COMPILE := $(BIN)/python -m compileall -q service

$(VENV)/.run: pyproject.toml constraints.txt | $(BIN)/python
	$(PIP) install --quiet --constraint constraints.txt --editable .
	$(COMPILE)
	touch $@

$(VENV)/.test: pyproject.toml constraints.txt | $(BIN)/python
	$(PIP) install --quiet --constraint constraints.txt --editable '.[test]'
	$(COMPILE)
	touch $@ $(VENV)/.run

run: $(VENV)/.run
	$(BIN)/animsdl serve --host $(HOST) --port $(PORT)

test: $(VENV)/.test lint
	$(BIN)/pytest

# The quick loop: everything but the slow, server and browser tests (no lint).
test-fast: $(VENV)/.test
	$(BIN)/pytest -m "not slow and not server and not browser"

# The server, browser and slow tests five times in a row; fails when any run differs.
test-repeat: $(VENV)/.test
	$(BIN)/python -m tests.repeat --runs 5

# A long fuzzing round; the smallest input of each failure is kept in tests/fixtures/fuzz/.
# The compiled loops check their bounds here (an index out of them is an IndexError, not a
# heap silently written over), compiled into a cache of their own, not the one they run from.
fuzz: $(VENV)/.test
	NUMBA_BOUNDSCHECK=1 NUMBA_CACHE_DIR=$$(mktemp -d) ANIMSDL_FUZZ_EXAMPLES=$${ANIMSDL_FUZZ_EXAMPLES:-100000} ANIMSDL_FUZZ_KEEP=1 $(BIN)/pytest -q -p no:cacheprovider tests/test_fuzz.py

# Style, types and the architecture: the same checks .pre-commit-config.yaml runs.
lint: $(VENV)/.test
	$(BIN)/ruff check service tests bench
	$(BIN)/ruff format --check service tests bench
	$(BIN)/mypy service tests bench
	$(BIN)/lint-imports
	$(BIN)/hadolint Dockerfile

openapi: $(VENV)/.run
	$(BIN)/python -m animsdl.openapi > openapi/openapi.json

bench: $(VENV)/.test
	$(COMPILE)
	$(BIN)/python bench/parse.py
	$(BIN)/python bench/evaluate.py
	$(BIN)/python bench/format.py
	$(BIN)/python bench/bake.py
	$(BIN)/python bench/export.py
	$(BIN)/python bench/documents.py
	$(BIN)/python bench/http.py
	$(BIN)/python bench/hardening.py
	$(BIN)/python bench/hostile.py
	$(BIN)/python bench/sarif.py
	$(BIN)/python bench/targets.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache .hypothesis
