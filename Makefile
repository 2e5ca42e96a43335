# Two entry points (see README): `make smoke` runs the reduced grid, `make test` runs the tests.
# Both create the pinned virtual environment in .venv first, if it is missing or stale.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
CORES ?= 2

$(BIN)/.installed: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip==25.3
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

.PHONY: smoke paper test
smoke: $(BIN)/.installed
	$(BIN)/snakemake all --cores $(CORES) --configfile config/smoke.yaml
	$(BIN)/snakemake --cores $(CORES) --configfile config/smoke.yaml --report results/report.html

paper: $(BIN)/.installed
	$(BIN)/snakemake --cores $(CORES) all
	$(BIN)/snakemake --cores $(CORES) --report results/report.html

test: $(BIN)/.installed
	$(BIN)/pytest -q
