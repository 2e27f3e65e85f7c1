# The two Quickstart commands: `make demo` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
STAMP_TEST := $(VENV)/.installed-test

.PHONY: demo test check install bench clean browser

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	@touch $@

$(STAMP_TEST): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@touch $@ $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/nonprehensile demo

# The report's browser test drives Debian's chromium: installed with apt where this runs as
# root; elsewhere (or offline) that one test skips and says so.
browser:
	@command -v chromium >/dev/null 2>&1 || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 && \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1; } || \
	  echo "chromium could not be installed: the report's browser test will skip"

# Test artefacts (the browser test's screenshots) are kept in test-artifacts/.
test: $(STAMP_TEST) browser
	NONPREHENSILE_TEST_ARTIFACTS=$(CURDIR)/test-artifacts $(BIN)/python -m pytest

# The quick tier for development: everything but the tests marked slow (README, "Development"),
# a test file to a worker on each of two processes.
check: $(STAMP_TEST)
	$(BIN)/python -m pytest -m "not slow" -n 2 --dist loadfile

bench: $(STAMP_TEST)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache
