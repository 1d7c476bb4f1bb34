# pinarm: `make tour` and `make test` do all the set-up on a fresh machine.
# The bench extra (numba, roboticstoolbox-python, mujoco, drake: about 6 s from PyPI) is part of
# the set-up: `make test` runs every benchmark once, the peers included.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: setup chromium tour test bench bench-quick lint docs clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,dask,bench,docs]"
	touch $(STAMP)

tour: setup
	$(BIN)/pinarm tour --out tour

# The browser test drives the system Chromium (never playwright's downloads). Installed quietly,
# only when missing and only as root (CI runs `make test` as root on a fresh clone); otherwise
# tests/viz/test_browser.py is skipped and says why.
chromium:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's chromium for the browser test..."; \
	    { DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
	        chromium; } >/dev/null 2>&1 \
	    || echo "chromium could not be installed: the browser test will be skipped"; \
	  else \
	    echo "chromium is missing (install it as root: apt-get install chromium):" \
	      "the browser test will be skipped"; \
	  fi; }

test: setup chromium
	$(BIN)/ruff check pinarm tests benchmarks docs
	$(BIN)/mypy
	$(BIN)/python -m pytest -q

bench: setup
	$(BIN)/pinarm bench --update-results

bench-quick: setup
	$(BIN)/pinarm bench --quick

lint: setup
	$(BIN)/ruff check pinarm tests benchmarks docs
	$(BIN)/mypy

# The site: the tour's output folder (rerun when the package or its robots changed), then a
# strict MkDocs build into site/ that fails on warnings, broken links and network references.
TOUR_INPUTS := $(shell find pinarm robots -type f \( -name '*.py' -o -name '*.urdf' -o -name '*.toml' \))

tour/results.json: $(STAMP) $(TOUR_INPUTS)
	$(BIN)/pinarm tour --out tour > /dev/null

docs: setup tour/results.json
	NO_MKDOCS_2_WARNING=1 PINARM_DOCS_TOUR=tour $(BIN)/mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache .mypy_cache tour site
