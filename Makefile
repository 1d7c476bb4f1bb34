# pinarm: `make tour` and `make test` do all the set-up on a fresh machine.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: setup tour test bench bench-quick lint clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

tour: setup
	$(BIN)/pinarm tour --out tour

test: setup
	$(BIN)/ruff check pinarm tests benchmarks
	$(BIN)/python -m pytest -q

bench: setup
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/pinarm bench

bench-quick: setup
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/pinarm bench --quick

lint: setup
	$(BIN)/ruff check pinarm tests benchmarks

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache tour
