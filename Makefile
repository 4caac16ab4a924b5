# Two commands on a fresh machine: `make report` and `make test`. Both create .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
EXTRAS := test,certified,dask

.PHONY: test test-slow test-all report report-quick bench check-browser clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[$(EXTRAS)]"
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

test-all: $(STAMP)
	$(PY) -m pytest -q -m "slow or not slow"

report: $(STAMP)
	$(VENV)/bin/motility report --out report

report-quick: $(STAMP)
	$(VENV)/bin/motility report --out report --quick

# jitcdde and ddeint are compared side by side in benchmarks/bench_stepper.py only; they are
# not dependencies of the package.
bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check jitcdde ddeint
	$(PY) -m benchmarks.run

# Loads report/index.html in headless Chromium (Debian's package) and checks every image.
check-browser: $(STAMP)
	command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)
	$(PY) -m pytest -q tests/reports/test_browser.py

clean:
	rm -rf $(VENV) report .report.builds .pytest_cache
