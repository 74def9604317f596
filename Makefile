# motorsel: `make demo` runs the shipped example, `make test` runs the tests.
# Both create the virtual environment .venv and install motorsel into it first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    := out/demo

.PHONY: demo test catalogs lint bench clean docs-img

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test,robots]"
	touch $@

demo: $(VENV)/.installed
	$(BIN)/motorsel catalog validate
	$(BIN)/motorsel envelope maxon-110064+maxon-110324 --mode line \
		--plot $(OUT)/amax16-gp16a-envelope.png --force
	$(BIN)/motorsel search examples/search-ur5/task.toml --top 3 --report $(OUT)/search-ur5 --force
	$(BIN)/motorsel search examples/search-planar2/task.toml --report $(OUT)/search-planar2 --force
	@echo "reports written: $(OUT)/search-planar2/report.html (2-link arm) and $(OUT)/search-ur5/report.html (UR5: rated payload anywhere, emergency stop, pick-and-place cycle)"

test: $(VENV)/.installed
	$(BIN)/python -m pytest -n auto

# the README's envelope plot, as `motorsel envelope --plot` draws it today (tests/test_docs.py
# checks that the committed image is this one)
docs-img: $(VENV)/.installed
	$(BIN)/motorsel envelope maxon-110064+maxon-110324 --mode line \
		--plot docs/img/amax16-gp16a-envelope.png --force

catalogs: $(VENV)/.installed
	PATH="$(abspath $(BIN)):$$PATH" bash catalogs/build.sh

lint: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet ruff
	$(BIN)/ruff check motorsel tests

clean:
	rm -rf $(VENV) out build dist *.egg-info

bench: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet pycapacity
	$(BIN)/python benchmarks/bench_catalog.py
	$(BIN)/python benchmarks/bench_measures.py
	$(BIN)/python benchmarks/bench_search.py
	$(BIN)/python benchmarks/bench_motion.py
	$(BIN)/python benchmarks/bench_grasp.py
	$(BIN)/python benchmarks/bench_speed.py
	$(BIN)/python benchmarks/bench_explore.py
	$(BIN)/python benchmarks/bench_growth.py
