# Every target creates .venv itself on a fresh machine. `make plan` then `make test` is how to start.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: plan test lint browser bench batch clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Installs are stamped so repeated runs are quick; editing pyproject.toml re-installs.
$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.installed

# The first run compiles every kernel once (`spacearm warm-up`, a line per group); later runs load them.
plan: $(VENV)/.installed
	$(BIN)/spacearm warm-up
	$(BIN)/spacearm validate scenarios/xie2020_case2.yaml
	$(BIN)/spacearm plan scenarios/xie2020_case2.yaml --out $(OUT)/xie2020-case2

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy spacearm_cli

# The browser test (tests/test_view_browser.py) drives Debian's chromium through chromium-driver; as root
# (CI) they are installed here when missing, otherwise the test is skipped with a note.
browser:
	@if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium chromium-driver; \
	else echo "no chromium + chromedriver: the browser test is skipped (apt-get install chromium chromium-driver)"; fi

# The suite runs on TEST_JOBS processes (pytest-xdist; `make test TEST_JOBS=0` runs it in this one). The
# kernels are compiled into numba's cache first, once, rather than by every worker at the same time.
TEST_JOBS ?= 2
test: lint browser
	$(BIN)/spacearm warm-up
	$(BIN)/python -m pytest -n $(TEST_JOBS) --dist loadgroup

# The scenario suite as CI runs it: exit 1 when a scenario misses its `expect:` block (not part of `make test`).
batch: $(VENV)/.installed
	$(BIN)/spacearm batch scenarios --seeds 20 --out $(OUT)/batch --junit $(OUT)/batch/junit.xml

# The baselines (roboticstoolbox-python, ompl) are the optional extra `bench`: where it does not install,
# their rows are reported as skipped. run_all.py writes out/bench/results.json and the scaling PNGs;
# `make bench UPDATE=1` writes the committed copies in benchmarks/ instead.
# pyroboplan 1.3.1 pins pin==4.0.0, matplotlib==3.10.9 and drake, none of which its planner needs: it is
# installed without its dependencies (the ones it imports are in the bench extra).
$(VENV)/.installed-bench: pyproject.toml | $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[bench,test]' || echo "the bench extra did not install: baselines skipped"
	$(BIN)/python -m pip install --quiet --no-deps 'pyroboplan==1.3.1' || echo "pyroboplan did not install: skipped"
	touch $@

# MPlib needs numpy < 2 (pyproject.toml, extra peers-mplib): a venv of its own, with its own numba cache.
MPLIB_VENV ?= .venv-mplib
$(MPLIB_VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(MPLIB_VENV)
	$(MPLIB_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(MPLIB_VENV)/bin/python -m pip install --quiet -e '.[peers-mplib]' || echo "mplib did not install: skipped"
	touch $@

bench: $(VENV)/.installed $(VENV)/.installed-bench $(MPLIB_VENV)/.installed
	SPACEARM_MPLIB_PYTHON=$(MPLIB_VENV)/bin/python $(BIN)/python benchmarks/run_all.py $(if $(UPDATE),--update)

clean:
	rm -rf $(VENV) $(MPLIB_VENV) $(OUT) .pytest_cache .ruff_cache .mypy_cache .hypothesis
