# Everything a fresh machine with only python3 needs: `make experiment` and `make test`.
# `make system` adds the Debian packages the browser test and --voice use (as root).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell $(PYTHON) -c "import hashlib,sys;print(hashlib.sha1(open('pyproject.toml','rb').read()).hexdigest()[:12])")
OUT ?= runs/default

.PHONY: test experiment bench lint clean system

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[ja,teach,test,sweep,bags]'
	rm -f $(VENV)/.installed-*
	touch $@

test: system $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples
	$(BIN)/pytest -n 2 --dist loadfile --no-loadscope-reorder

experiment: $(STAMP)
	$(BIN)/cogarch experiment --out $(OUT)

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[ja,teach,test,sweep,bags,bench]'
	$(BIN)/python benchmarks/mlda_throughput.py
	$(BIN)/python benchmarks/world_step.py
	$(BIN)/python benchmarks/language_accuracy.py
	$(BIN)/python benchmarks/experiment.py
	$(BIN)/python benchmarks/long_run.py
	$(BIN)/python benchmarks/sweep.py
	$(BIN)/python benchmarks/teach.py
	$(BIN)/python benchmarks/import_bag.py
	$(BIN)/python benchmarks/cli.py

# Debian's chromium (the browser test drives it with Playwright) and espeak-ng (`cogarch teach
# --voice`); nothing is installed when both are there already.
SYSTEM_PACKAGES := chromium espeak-ng
system:
	@missing=""; for p in $(SYSTEM_PACKAGES); do command -v $$p >/dev/null || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ] && [ "$$(id -u)" != 0 ]; then \
		echo "note: the browser and voice tests need$$missing (run make system as root)"; \
	elif [ -n "$$missing" ]; then \
		echo "installing$$missing"; \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples

clean:
	rm -rf $(VENV) build *.egg-info runs
