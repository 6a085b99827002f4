# windvec: the README's two commands are `make demo` and `make test`.
SHELL := /bin/bash
PYTHON ?= python3
# Run a command inside the built workspace (venv + overlay + LOCALHOST discovery).
IN_WS := source ./setup.sh &&
DEMO_OUT ?= out/demo

.PHONY: build test demo lint clean bench

build:  ## bootstrap: .venv, pinned requirements, wheel repairs, colcon build (no-op if unchanged)
	$(PYTHON) tools/bootstrap.py

test: build  ## lint, then every test (unit, property-based, node graph)
	$(IN_WS) ruff check . && python -m pytest

demo: build  ## the main job
	$(IN_WS) wind_stack --params-file config/paper.yaml --mode single --record-airflow --output $(DEMO_OUT) --bag $(DEMO_OUT)/run.mcap

lint: build
	$(IN_WS) ruff check .

clean:  ## remove build products (keeps .venv)
	rm -rf build install log

bench: build  ## the benchmark (a few minutes): writes docs/benchmarks.md
	$(IN_WS) python tools/benchmark.py
