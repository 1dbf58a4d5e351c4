# Two commands on a fresh machine: `make run` and `make test`. Both create .venv if needed.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: run test lint format bench bytecode readme clean

$(STAMP): pyproject.toml Makefile
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test,plot,gis,dask]'
	touch $(STAMP)

# byte-compile the package: startup matters to shell loops, even where
# PYTHONDONTWRITEBYTECODE keeps Python from caching what it compiles
bytecode: $(STAMP)
	$(BIN)/python -m compileall -q runout

run: bytecode
	$(BIN)/runout simulate cases/*.yaml --format table

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check runout tests bench
	$(BIN)/ruff format --check runout tests bench

format: $(STAMP)
	$(BIN)/ruff format runout tests bench
	$(BIN)/ruff check --fix runout tests bench

# the README's example outputs written again from what the program prints (make test checks them)
readme: $(STAMP)
	$(BIN)/python tests/readme_examples.py --update

bench: bytecode
	$(BIN)/python bench/run.py
	$(BIN)/python bench/dem_agreement.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis build *.egg-info
