# Every target creates .venv itself on a fresh machine. `make plan` then `make test` is the README's start.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: plan test lint bench batch clean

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

plan: $(VENV)/.installed
	$(BIN)/spacearm validate scenarios/xie2020_case2.yaml
	$(BIN)/spacearm plan scenarios/xie2020_case2.yaml --out $(OUT)/xie2020_case2

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy spacearm_cli/core

test: lint
	$(BIN)/python -m pytest

# The scenario suite as CI runs it: exit 1 when a scenario misses its `expect:` block (not part of `make test`).
batch: $(VENV)/.installed
	$(BIN)/spacearm batch scenarios --seeds 20 --out $(OUT)/batch --junit $(OUT)/batch/junit.xml

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/bench_kernels.py
	$(BIN)/python benchmarks/bench_nearest.py
	$(BIN)/python benchmarks/bench_plan.py
	$(BIN)/python benchmarks/bench_floating.py
	$(BIN)/python benchmarks/bench_planners.py

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .ruff_cache .mypy_cache .hypothesis
