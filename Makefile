# One-command setup: `make demo` and `make test` create .venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup demo test lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test]"
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/cartpush-drake demo --out outputs/demo

test: $(STAMP)
	$(BIN)/python -m ruff check cartpush_drake tests benchmarks models
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/run_benchmarks.py --out outputs/benchmarks

lint: $(STAMP)
	$(BIN)/python -m ruff check .

clean:
	rm -rf outputs build *.egg-info
