# One-command setup: `make demo` and `make test` create .venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup demo test lint bench docs notebooks clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test]"
	@command -v chromium >/dev/null 2>&1 || ( command -v apt-get >/dev/null 2>&1 && \
	  if [ "$$(id -u)" = 0 ]; then S=; elif sudo -n true 2>/dev/null; then S="sudo -n"; \
	  else exit 1; fi && export DEBIAN_FRONTEND=noninteractive && \
	  { $$S apt-get install -y -q chromium chromium-driver >/dev/null 2>&1 || \
	    { $$S apt-get update -q >/dev/null 2>&1 && \
	      $$S apt-get install -y -q chromium chromium-driver >/dev/null 2>&1; }; } ) || \
	  echo "note: chromium not installed; tests/test_recording_chromium.py will skip"
	@command -v dot >/dev/null 2>&1 || ( command -v apt-get >/dev/null 2>&1 && \
	  if [ "$$(id -u)" = 0 ]; then S=; elif sudo -n true 2>/dev/null; then S="sudo -n"; \
	  else exit 1; fi && export DEBIAN_FRONTEND=noninteractive && \
	  { $$S apt-get install -y -q graphviz >/dev/null 2>&1 || \
	    { $$S apt-get update -q >/dev/null 2>&1 && \
	      $$S apt-get install -y -q graphviz >/dev/null 2>&1; }; } ) || \
	  echo "note: graphviz not installed; cartpush-drake diagram writes .dot files"
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/cartpush-drake demo --out outputs/demo

test: $(STAMP)
	$(BIN)/python -m ruff check cartpush_drake tests benchmarks models docs
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -n 2 --dist loadscope
	$(MAKE) docs

bench: $(STAMP)
	$(BIN)/python benchmarks/run_benchmarks.py --out outputs/benchmarks
	$(BIN)/python benchmarks/make_results.py

# The Sphinx docs (docs/): user guide, scenario reference, API reference -> outputs/docs;
# every warning is an error.
docs: $(STAMP)
	$(BIN)/python -m sphinx -W --keep-going -b html docs outputs/docs

# Every notebook with its full settings (the tests run them short), rendered with
# its outputs to outputs/notebooks/*.html (figure files beside them).
notebooks: $(STAMP)
	$(BIN)/python -m pip install -q -e ".[notebooks]"
	$(BIN)/jupyter nbconvert --to html --execute --ExecutePreprocessor.timeout=-1 \
	  --ExecutePreprocessor.kernel_name=python3 --output-dir outputs/notebooks notebooks/*.ipynb

lint: $(STAMP)
	$(BIN)/python -m ruff check .

clean:
	rm -rf outputs build *.egg-info
