# Fixturing workbench: developer entry points.
#
#   make setup   install system packages and the .venv (idempotent, fast when done)
#   make demo    fixture the example assembly, outputs in $(OUT) (default out/demo)
#   make test    core + cad tests, then GUI tests under a virtual X server
#   make bench   run the benchmarks, if there are any
#   make clean   remove generated files (keeps .venv; see distclean)

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := test

PYTHON   := .venv/bin/python
PYTEST   := $(PYTHON) -m pytest
OUT      ?= out/demo
EXAMPLE  ?= resources/examples/table_and_boxes.FCStd
GUI_TESTS := tests/gui
XVFB_RUN := xvfb-run -a -s "-screen 0 1280x1024x24"

.PHONY: setup demo test test-core test-gui bench clean distclean

setup:
	@bash tools/setup.sh

demo: setup
	@mkdir -p $(OUT)
	$(PYTHON) -m fixturing fixture $(EXAMPLE) \
		--json $(OUT)/result.json \
		--report $(OUT)/report.html \
		--csv $(OUT)/fixels.csv \
		--save $(OUT)/fixtured.FCStd
	$(PYTHON) -m fixturing fixture $(EXAMPLE) --mode gravity --forbid Table.Face1 \
		--json $(OUT)/tabletop_forbidden.json \
		--report $(OUT)/tabletop_forbidden.html
	@echo "demo: results in $(OUT)/"

test: test-core test-gui

# Core and CAD tests (everything under tests/ except the GUI directory).
test-core: setup
	$(PYTEST) tests -q --ignore=$(GUI_TESTS)
	@echo "core tests again with SciPy's HiGHS wrappers (what FreeCAD users without highspy get):"
	FIXTURING_LP_BACKEND=scipy $(PYTEST) tests/core -q

# GUI tests need a display: run them under Xvfb.  Skipped (with a note) while
# tests/gui holds no test files; pytest's "no tests collected" (exit 5) is not
# an error here either.
test-gui: setup
	@if [ -z "$$(find $(GUI_TESTS) \( -name 'test_*.py' -o -name '*_test.py' \) 2>/dev/null | head -n 1)" ]; then \
		echo "test-gui: no test files in $(GUI_TESTS), skipping GUI tests"; \
	else \
		echo '$(XVFB_RUN) env QTWEBENGINE_DISABLE_SANDBOX=1 $(PYTEST) $(GUI_TESTS) -q'; \
		rc=0; \
		$(XVFB_RUN) env QTWEBENGINE_DISABLE_SANDBOX=1 $(PYTEST) $(GUI_TESTS) -q || rc=$$?; \
		if [ $$rc -eq 5 ]; then echo "test-gui: no GUI tests collected"; rc=0; fi; \
		exit $$rc; \
	fi

bench: setup
	@if [ -f benchmarks/run.py ]; then \
		echo '$(PYTHON) -m benchmarks.run'; \
		$(PYTHON) -m benchmarks.run; \
	else \
		echo "bench: benchmarks/run.py not present, nothing to run"; \
	fi

clean:
	rm -rf out .pytest_cache
	find . -path ./.venv -prune -o -path ./.git -prune -o \
		-name __pycache__ -type d -prune -exec rm -rf {} +

# Also drop the virtual environment (the next `make setup` rebuilds it).
distclean: clean
	rm -rf .venv
