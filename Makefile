# Two entry points (see README): `make smoke` runs the reduced grid, `make test` runs the tests.
# Both create the pinned virtual environment in .venv first, if it is missing or stale.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
CORES ?= 2

$(BIN)/.installed: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip==25.3
	$(BIN)/pip install --quiet -e '.[test,slurm]'
	touch $@

REF := --configfile config/reference.yaml

.PHONY: smoke paper test plan reference reference-train reference-publish reference-redraw convergence
smoke: $(BIN)/.installed
	$(BIN)/snakemake all --cores $(CORES) --configfile config/smoke.yaml
	$(BIN)/snakemake --cores $(CORES) --configfile config/smoke.yaml --report results/report.html

paper: $(BIN)/.installed
	$(BIN)/snakemake --cores $(CORES) all
	$(BIN)/snakemake --cores $(CORES) --report results/report.html

test: $(BIN)/.installed
	tests/tools/install-browser.sh
	$(BIN)/pytest -q -n 2 --dist loadfile

# The reference run (reference/RESULTS.md): every table and figure from the committed agents, no training.
reference: $(BIN)/.installed
	$(BIN)/snakemake all --cores $(CORES) $(REF)
	$(BIN)/fracmesh compare --ours results --published reference

# Retrain the reference agents into results/train and publish them to reference/agents.
reference-train: $(BIN)/.installed
	$(BIN)/snakemake train_all --cores $(CORES) $(REF) --config trained_agents=results/train
	$(BIN)/fracmesh publish --agents --source results/train --to reference/agents

# The MFPT convergence cases of config/reference.yaml (issue 19), computed here (about an hour on 2 cores;
# each mesh resumes from its checkpoint), then published to reference/, from which `make reference`
# redraws the convergence table and figure.
convergence: $(BIN)/.installed
	$(BIN)/snakemake convergence --cores $(CORES) $(REF) config/convergence.yaml
	$(BIN)/fracmesh publish --source results --to reference
	$(MAKE) reference-redraw  # the published tables as make reference draws them (its names of twin agents)

# After `make reference`: publish the regenerated tables, figures and analyses to reference/.
reference-publish: $(BIN)/.installed
	$(BIN)/fracmesh publish --source results --to reference

# Redraw reference/'s tables, figures and page from its committed JSONs (no simulation; after a change to
# the tables' or figures' code, or results published by `make convergence` or a background run).
reference-redraw: $(BIN)/.installed
	mkdir -p results
	$(BIN)/snakemake -n -p --forceall all $(REF) > results/redraw-plan.txt
	$(BIN)/fracmesh redraw --plan results/redraw-plan.txt --published reference

# Policy steps and hours per stage of a config's run (CONFIG=config/reference.yaml), on 2, 16 and 64 cores.
CONFIG ?=
plan: $(BIN)/.installed
	$(BIN)/fracmesh plan $(if $(CONFIG),--configfile $(CONFIG)) --published reference --cores 2 16 64
