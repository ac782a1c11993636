# Everything a fresh machine with only python3 needs: `make experiment` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell $(PYTHON) -c "import hashlib,sys;print(hashlib.sha1(open('pyproject.toml','rb').read()).hexdigest()[:12])")
OUT ?= runs/default

.PHONY: test experiment bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[ja,test,sweep]'
	rm -f $(VENV)/.installed-*
	touch $@

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples
	$(BIN)/pytest -n 2 --dist loadfile

experiment: $(STAMP)
	$(BIN)/cogarch experiment --out $(OUT)

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[ja,test,sweep,bench]'
	$(BIN)/python benchmarks/mlda_throughput.py
	$(BIN)/python benchmarks/world_step.py
	$(BIN)/python benchmarks/language_accuracy.py
	$(BIN)/python benchmarks/experiment.py
	$(BIN)/python benchmarks/long_run.py
	$(BIN)/python benchmarks/sweep.py

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples

clean:
	rm -rf $(VENV) build *.egg-info runs
