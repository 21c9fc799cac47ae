# Two set-up commands (see README):  `make report`  and  `make test`.
# Each creates .venv (if needed) and installs the project from its own files, with the exact
# dependency versions of constraints.txt (the versions the suite is tested with).
VENV ?= .venv
PY := $(VENV)/bin/python
# One BLAS thread: the matrices here are small, and idle OpenBLAS workers only steal the 2 cores.
export OPENBLAS_NUM_THREADS ?= 1
SOURCES := pyproject.toml constraints.txt $(shell find gpc_verify proofs -type f \( -name '*.py' -o -name '*.toml' -o -name '*.j2' -o -name '*.json' -o -name '*.css' \) 2>/dev/null)

$(VENV)/.installed: $(SOURCES)
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# editable: the tests run from the checkout, whose source tree keeps the deciders in proofs/
	# (installed as gpc_verify.proofs by the package-dir mapping, which an editable install maps too)
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $@

.PHONY: install report referee test test-thorough bench mutation
install: $(VENV)/.installed

report: $(VENV)/.installed   ## the main job: the paper's verification report on the bundled examples
	$(VENV)/bin/gpc-verify report --out reports

referee: report              ## the referee report (Markdown) from the report's run
	$(VENV)/bin/gpc-verify referee --from reports/report.json --out reports/referee.md

# The tests run on every core (pytest-xdist); TEST_WORKERS=0 runs them in this one process.
TEST_WORKERS ?= auto
test: $(VENV)/.installed     ## the default test run (hypothesis profile "ci")
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadgroup

test-thorough: $(VENV)/.installed
	GPC_HYPOTHESIS_PROFILE=thorough $(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadgroup -m 'thorough or not thorough'

bench: $(VENV)/.installed
	$(PY) benchmarks/bench_simulate.py

mutation: $(VENV)/.installed   ## planted bugs in every module, 3 fresh seeds; prints the mean score and its spread
	$(PY) tools/mutation.py --seeds 3 --n $(or $(MUTANTS),24) --jobs $(or $(MUTATION_JOBS),2) \
		$(if $(MUTATION_SEEDS),--seed-list $(MUTATION_SEEDS)) --markdown bench_out/mutation.md
