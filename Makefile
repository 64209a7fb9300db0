# Every target sets itself up on a fresh machine: it creates .venv and installs what it needs.
# `make demo` installs only what the demo runs (simulator, viewer, gamepad support); `make test`
# and `make bench` add the developer tools (pytest, hypothesis, playwright, rosbags, ...).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
RUN_STAMP := $(VENV)/.canalsa-run-installed
DEV_STAMP := $(VENV)/.canalsa-dev-installed

.PHONY: test demo bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(RUN_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[sim,viewer,gamepad]'
	touch $(RUN_STAMP)

$(DEV_STAMP): $(RUN_STAMP)
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(DEV_STAMP)

test: $(DEV_STAMP)
	$(PY) -m pytest -n 2 -q

demo: $(RUN_STAMP)
	$(PY) -m canalsa demo

bench: $(DEV_STAMP)
	$(PY) benchmarks/run_all.py

clean:
	rm -rf $(VENV) out build src/*.egg-info .pytest_cache
