# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: venv demo test lint bench check figures clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test,plot]'
	touch $(STAMP)

venv: $(STAMP)

## demo: build the environment, install, run every paper scenario against the paper's values
demo: venv
	@for f in scenarios/paper/*.yaml; do $(BIN)/robustness run $$f || exit 1; done

## test: the whole test suite
test: venv
	$(BIN)/python -m pytest -q

lint: venv
	$(BIN)/ruff check robustness_cli tests benchmarks

bench: venv
	$(BIN)/python benchmarks/bench.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
