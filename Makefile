# Bootstrap only: this file sets up the environment and hands over.  The work
# itself is done by Snakemake (reproduce), pytest (test, bench-check) and the
# engine's own Makefile (build).
#
#   make test                              venv + engine + lint + pytest tests, then a selection
#                                          (SANITIZE_TESTS) against the ASan+UBSan build
#   make lint                              ruff, snakefmt, snakemake --lint, clang-format (check only)
#   make format                            apply ruff's fixes, snakefmt and clang-format
#   make test-slow                         every test marked slow (pytest -m slow: long engine
#                                          runs and the D <= 60 geometry check, ~4 min on 2 quiet
#                                          cores); `make test` runs its slow_ci part (below)
#   make fuzz [FUZZ_EXAMPLES=2000]         a long random fuzz session (tests/test_fuzz.py)
#   make reproduce [CONFIG=configs/quick.yaml] [CORES=2]   the Table 1 workflow
#   make report-full                       the committed report: Table 1, N scaling and "Table 2"
#                                          in one run, one report/index.* (reproduce with
#                                          CONFIG="$(REPORT_CONFIGS)"; README, "The committed report")
#   make tradeoff [TRADEOFF_CONFIG=configs/tradeoff-quick.yaml]   the speed-against-accuracy study
#   make dynamic [DYNAMIC_CONFIG=configs/dynamic-quick.yaml]      "Table 2": growth and coagulation rates
#   make bench-check                       the benchmark gate (benchmarks/check.py)
#   make clean                             remove results and report output (distclean: .venv too)
#
# Variables: PYTHON (interpreter that makes the venv), CONFIG (one config or several, merged:
# CONFIG="a.yaml b.yaml"), CORES, TIMING (timed runs
# at once, default CORES; TIMING=1 times one run at a time), SNAKEFLAGS (extra Snakemake
# arguments; for a cluster run Snakemake with --profile profiles/slurm, see README).

PYTHON     ?= python3
VENV       := .venv
VPY        := $(VENV)/bin/python
STAMP      := $(VENV)/.stamp
CONFIG     ?= configs/table1.yaml
TRADEOFF_CONFIG ?= configs/tradeoff.yaml
DYNAMIC_CONFIG ?= configs/dynamic.yaml
CORES      ?= 2
TIMING     ?= $(CORES)
SNAKEFLAGS ?=
REPORT_DIR := report
# snakefmt runs shfmt from the venv
VENV_PATH  := PATH="$(CURDIR)/$(VENV)/bin:$$PATH"

# The C files clang-format keeps in shape (.clang-format), the engine's and its C unit tests': this list is the one place
# that says which.  Not benchmarks/reference/kernel.c: the gate's yardstick is hashed.
LINT_C := $(sort $(wildcard engine/*/*.c engine/*/*.h tests/c/*.c))
# every config the workflow ships, for snakemake --lint
LINT_CONFIGS := $(wildcard configs/*.yaml)

.PHONY: all test test-slow fuzz lint format clang-format reproduce table1-summary report-full tradeoff dynamic bench-check engine venv clean distclean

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

# The suite's package is installed editable (`-e .`), so the venv knows the checkout it was
# installed from; a venv shared with another clone (pip run there) would import that clone's
# workflows/lib.  Checked on every target that uses the venv, and reinstalled from here.
venv: $(STAMP)
	@$(VPY) -c 'import hdmdpy, pathlib, sys; here = pathlib.Path("$(CURDIR)").resolve(); \
	  sys.exit(here not in pathlib.Path(hdmdpy.__file__).resolve().parents)' 2>/dev/null || { \
	  echo "make: $(VENV)'s hdmdpy is not this checkout's (another clone installed it); reinstalling it from $(CURDIR)"; \
	  $(VPY) -m pip install --quiet --disable-pip-version-check --no-deps -e . ; }

engine:
	$(MAKE) -C engine

# The engine tests that exercise input handling and every method, run again
# against bin/hdmd-sanitize (any ASan or UBSan finding aborts the engine, so
# the test fails); the fuzz suite at its CI budget.
SANITIZE_TESTS ?= tests/test_engine_errors.py tests/test_engine_interface.py \
  tests/test_engine_sequence.py tests/test_fuzz.py
FUZZ_EXAMPLES  ?= 2000

# The budgeted slow step of `make test`: the tests marked slow_ci (the long runs of
# tests/test_engine_long.py that are slow: standard on huge disks, allpairs 10^6, generalized
# 10^7; one batch, ~80 s on 2 cores), killed as a failure past SLOW_CI_BUDGET seconds.  The
# rest of the slow set (test_extremes' 10^8 collisions, the geometry check to D = 60, ~3 min)
# stays in `make test-slow`: the fast set covers the same code at smaller sizes.
SLOW_CI_TESTS  ?= tests/test_engine_long.py
SLOW_CI_BUDGET ?= 600

test: venv engine lint
	$(VPY) -m pytest tests
	timeout $(SLOW_CI_BUDGET) $(VPY) -m pytest -q -m slow_ci $(SLOW_CI_TESTS)
	$(MAKE) -C engine sanitize
	HDMD_EXE=engine/bin/hdmd-sanitize $(VPY) -m pytest -q $(SANITIZE_TESTS)

test-slow: venv engine
	$(VPY) -m pytest tests --runslow -m slow

fuzz: venv engine
	HDMD_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(VPY) -m pytest tests/test_fuzz.py -k fuzz_ -p no:cacheprovider
	$(MAKE) -C engine sanitize
	HDMD_EXE=engine/bin/hdmd-sanitize HDMD_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) \
	  $(VPY) -m pytest tests/test_fuzz.py -k fuzz_ -p no:cacheprovider

# clang-format is Debian's (apt-get), not a pip package: installed when missing, as
# python3-venv above.  ruff and snakefmt are pinned in requirements.txt.
clang-format:
	@command -v clang-format >/dev/null 2>&1 || { \
	  echo "make: clang-format is missing; installing it with apt-get"; \
	  apt-get update -qq && apt-get install -y -qq clang-format; }

lint: venv clang-format
	$(VENV)/bin/ruff check .
	$(VENV_PATH) $(VENV)/bin/snakefmt --check Snakefile workflows
	@for c in $(LINT_CONFIGS); do \
	  out=$$($(VENV)/bin/snakemake --lint --configfile $$c 2>&1); \
	  echo "$$out" | grep -q "your workflow is in a good condition" || \
	    { echo "snakemake --lint --configfile $$c:"; echo "$$out"; exit 1; }; \
	done; echo "snakemake --lint: clean for $(LINT_CONFIGS)"
	clang-format --dry-run --Werror $(LINT_C)

format: venv clang-format
	$(VENV)/bin/ruff check --fix .
	$(VENV_PATH) $(VENV)/bin/snakefmt Snakefile workflows
	clang-format -i $(LINT_C)

reproduce: venv engine
	@for c in $(CONFIG); do \
	  [ -f "$$c" ] || { echo "make reproduce: CONFIG file '$$c' does not exist (configs/ has: $$(ls configs/*.yaml | xargs -n1 basename | paste -sd ' ' -))" >&2; exit 2; }; \
	  err=$$($(VENV)/bin/python -c 'import sys, yaml; yaml.safe_load(open(sys.argv[1]))' "$$c" 2>&1) || \
	    { echo "make reproduce: CONFIG file '$$c' is not valid YAML:" >&2; echo "$$err" | tail -n 4 >&2; exit 2; }; \
	done
	$(VENV)/bin/snakemake --cores $(CORES) --resources timing=$(TIMING) --configfile $(CONFIG) \
	  --workflow-profile profiles/local $(SNAKEFLAGS)
	@# PYTHONWARNINGS: Snakemake 9's --report leaves coroutines unawaited and says so a dozen
	@# times (RuntimeWarning), which reads like a failure at the end of a good run
	PYTHONWARNINGS=ignore::RuntimeWarning $(VENV)/bin/snakemake --cores 1 --configfile $(CONFIG) \
	  --workflow-profile profiles/local --report $(REPORT_DIR)/snakemake-report.html
	@echo
	@echo "Report: $(CURDIR)/$(REPORT_DIR)/index.html (Markdown twin: $(REPORT_DIR)/index.md;"
	@echo "        Snakemake's own report: $(REPORT_DIR)/snakemake-report.html)"
	@echo "        $(REPORT_DIR)/ now holds this run's report; 'git checkout $(REPORT_DIR)/' restores the committed one"
	@echo "Numbers: $(CURDIR)/results/ ($$(cd results && ls *.csv 2>/dev/null | paste -sd ' ' -))"
	@$(MAKE) -s --no-print-directory table1-summary

# Table 1's ratios from the report just rendered, printed at the end of reproduce (nothing
# when the config has no Table 1).
table1-summary:
	@t1=$$(sed -n '/^## Table 1, side by side/,/^### /p' $(REPORT_DIR)/index.md 2>/dev/null | grep '^| [0-9r]' | \
	  awk -F'|' '{ for (i = 2; i <= 10; i++) gsub(/^ +| +$$|\*\*/, "", $$i); \
	    printf "  %-4s %-12s %-12s %-16s %s\n", $$2, $$3, $$6, $$9, $$10 }'); \
	  if [ -n "$$t1" ]; then echo; echo "Table 1, generalized over standard ($(REPORT_DIR)/index.md has the rates and how they were measured):"; echo "$$t1"; fi; \
	  sed -n '/^> \*\*\(Timed on shared cores\|Nearly every run\)/,/^$$/p' $(REPORT_DIR)/index.md 2>/dev/null | sed 's/^> \{0,1\}/  /; s/\*\*//g'

# The committed report: the same Snakefile with the three configs merged (Snakemake's
# multiple --configfile), so `all` builds every section and render_report draws them in
# one report/index.*.  --rerun-incomplete: the scaling and Table 2 runs resume from their
# checkpoints after a kill.
REPORT_CONFIGS ?= configs/table1.yaml configs/scaling.yaml configs/dynamic.yaml
report-full:
	$(MAKE) reproduce CONFIG="$(REPORT_CONFIGS)" SNAKEFLAGS="--rerun-incomplete $(SNAKEFLAGS)"

# The trade-off study: the same Snakefile, its `tradeoff` section (docs/TRADEOFF.md).
tradeoff: venv engine
	$(VENV)/bin/snakemake --cores $(CORES) --resources timing=$(TIMING) \
	  --configfile $(TRADEOFF_CONFIG) --workflow-profile profiles/local $(SNAKEFLAGS)
	@echo
	@echo "Report: $(CURDIR)/$(REPORT_DIR)/tradeoff.html (Markdown twin: $(REPORT_DIR)/tradeoff.md)"
	@echo "Tables: $(CURDIR)/results/tradeoff/*.csv"

# "Table 2": the same Snakefile, its `dynamic` section (growth and coagulation rates;
# workflows/dynamic.smk).  Long runs, checkpointed: rerun after a kill to resume.
dynamic: venv engine
	$(VENV)/bin/snakemake dynamic --cores $(CORES) --resources timing=$(TIMING) \
	  --configfile $(DYNAMIC_CONFIG) --workflow-profile profiles/local --rerun-incomplete $(SNAKEFLAGS)
	@echo
	@echo "Report: $(CURDIR)/$(REPORT_DIR)/index.html (section Table 2; Markdown twin: $(REPORT_DIR)/index.md)"
	@echo "Tables: $(CURDIR)/results/table2.csv, results/dynamic.csv, results/dynamic_series.csv"

# bench-check measures the engine as it is built (e.g. `make -C engine
# OPTFLAGS=-O0` must fail it), so it builds the engine only when it is missing.
bench-check: venv
	@test -x engine/bin/hdmd || $(MAKE) -C engine
	$(VPY) benchmarks/check.py

clean:
	rm -rf results .snakemake $(REPORT_DIR)/index.html $(REPORT_DIR)/index.md \
	  $(REPORT_DIR)/figures $(REPORT_DIR)/snakemake-report.html .pytest_cache \
	  $(REPORT_DIR)/tradeoff.md $(REPORT_DIR)/tradeoff.html $(REPORT_DIR)/tradeoff
	-$(MAKE) -C engine clean

distclean: clean
	rm -rf $(VENV)
