# Bootstrap only: this file sets up the environment and hands over.  The work
# itself is done by Snakemake (reproduce), pytest (test, bench-check) and the
# engine's own Makefile (build).
#
#   make test                              venv + engine + pytest tests
#   make reproduce [CONFIG=configs/quick.yaml] [CORES=2]   the Table 1 workflow
#   make tradeoff [TRADEOFF_CONFIG=configs/tradeoff-quick.yaml]   the speed-against-accuracy study
#   make bench-check                       the benchmark gate (benchmarks/check.py)
#   make clean                             remove results and report output (distclean: .venv too)
#
# Variables: PYTHON (interpreter that makes the venv), CONFIG, CORES, TIMING (timed runs
# at once, default CORES; TIMING=1 times one run at a time), SNAKEFLAGS (extra Snakemake
# arguments; for a cluster run Snakemake with --profile profiles/slurm, see README).

PYTHON     ?= python3
VENV       := .venv
VPY        := $(VENV)/bin/python
STAMP      := $(VENV)/.stamp
CONFIG     ?= configs/table1.yaml
TRADEOFF_CONFIG ?= configs/tradeoff.yaml
CORES      ?= 2
TIMING     ?= $(CORES)
SNAKEFLAGS ?=
REPORT_DIR := report

.PHONY: all test reproduce tradeoff bench-check engine venv clean distclean

all: test

# The venv is (re)made when requirements.txt is newer than the stamp.  If the
# interpreter lacks the venv module (Debian without python3-venv), install it.
$(STAMP): requirements.txt pyproject.toml
	@if [ ! -x $(VPY) ] || ! $(VPY) -c 'import sys' 2>/dev/null; then \
	  rm -rf $(VENV); \
	  $(PYTHON) -m venv $(VENV) 2>/dev/null || { \
	    echo "make: '$(PYTHON) -m venv' failed; installing python3-venv with apt-get"; \
	    rm -rf $(VENV); \
	    apt-get update -qq && apt-get install -y -qq python3-venv && \
	    $(PYTHON) -m venv $(VENV); }; \
	fi
	$(VPY) -m pip install --quiet --disable-pip-version-check --upgrade pip
	$(VPY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	@touch $(STAMP)

venv: $(STAMP)

engine:
	$(MAKE) -C engine

test: $(STAMP) engine
	$(VPY) -m pytest tests

reproduce: $(STAMP) engine
	$(VENV)/bin/snakemake --cores $(CORES) --resources timing=$(TIMING) --configfile $(CONFIG) \
	  --workflow-profile profiles/local $(SNAKEFLAGS)
	$(VENV)/bin/snakemake --cores 1 --configfile $(CONFIG) \
	  --workflow-profile profiles/local --report $(REPORT_DIR)/snakemake-report.html
	@echo
	@echo "Report: $(CURDIR)/$(REPORT_DIR)/index.html (Markdown twin: $(REPORT_DIR)/index.md;"
	@echo "        Snakemake's own report: $(REPORT_DIR)/snakemake-report.html)"
	@echo "Numbers: $(CURDIR)/results/summary.csv, results/table1.csv, results/sweep.csv"

# The trade-off study: the same Snakefile, its `tradeoff` section (docs/TRADEOFF.md).
tradeoff: $(STAMP) engine
	$(VENV)/bin/snakemake --cores $(CORES) --resources timing=$(TIMING) \
	  --configfile $(TRADEOFF_CONFIG) --workflow-profile profiles/local $(SNAKEFLAGS)
	@echo
	@echo "Report: $(CURDIR)/$(REPORT_DIR)/tradeoff.html (Markdown twin: $(REPORT_DIR)/tradeoff.md)"
	@echo "Tables: $(CURDIR)/results/tradeoff/*.csv"

# bench-check measures the engine as it is built (e.g. `make -C engine
# OPTFLAGS=-O0` must fail it), so it builds the engine only when it is missing.
bench-check: $(STAMP)
	@test -x engine/bin/hdmd || $(MAKE) -C engine
	$(VPY) benchmarks/check.py

clean:
	rm -rf results .snakemake $(REPORT_DIR)/index.html $(REPORT_DIR)/index.md \
	  $(REPORT_DIR)/figures $(REPORT_DIR)/snakemake-report.html .pytest_cache \
	  $(REPORT_DIR)/tradeoff.md $(REPORT_DIR)/tradeoff.html $(REPORT_DIR)/tradeoff
	-$(MAKE) -C engine clean

distclean: clean
	rm -rf $(VENV)
