# Two commands do everything, each with its own set-up on a fresh machine:
#   make reproduce   execute every notebook from the committed data -> figures/ (PNG, PDF) and tables/ (CSV)
#   make test        unit tests + nbval execution of every notebook
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]-*.ipynb))
export MPLBACKEND := Agg
export PYDEVD_DISABLE_FILE_VALIDATION := 1

.PHONY: all setup reproduce test notebooks bench clean

all: test

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (locolab)" >/dev/null
	touch $(STAMP)

setup: $(STAMP)

reproduce: $(STAMP)
	mkdir -p figures tables
	$(PY) -m locolab.nbbuild --execute-only $(NOTEBOOKS) --out .scratch/executed
	$(PY) -m locolab table --all --format markdown

test: $(STAMP)
	LOCOLAB_STATIC_WIDGETS=1 $(PY) -m pytest -q --durations=10 tests --nbval-lax --nbval-current-env $(NOTEBOOKS)

# Rebuild every notebook from notebooks/src/ and execute it in place (for developers).
notebooks: $(STAMP)
	$(PY) -m locolab.nbbuild notebooks/src/*.py

bench: $(STAMP)
	$(PY) -m locolab bench

clean:
	rm -rf .scratch figures tables
