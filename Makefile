# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test figures benchmark clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The paper's screen (Table 2, 8 panels of 121,000 N/m, e = 6 mm): analytic curve, MuJoCo
# up/down sweeps, comparison, rerun recording, into results/.
demo: $(STAMP)
	$(BIN)/vffs sweep --method all --out results --rrd results/sweep.rrd

test: $(STAMP)
	$(BIN)/python -m pytest

figures: $(STAMP)
	$(BIN)/python analysis/paper_figures.py --out figures

benchmark: $(STAMP)
	$(BIN)/python analysis/benchmark.py

clean:
	rm -rf results figures .pytest_cache
