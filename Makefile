# kviewer: `make run` launches the app, `make test` runs the tests; each sets up what it needs.
PY ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
XVFB := xvfb-run -a -s "-screen 0 1600x1000x24"

.PHONY: env run test lint bench clean

$(STAMP): pyproject.toml
	bash .ci/system-deps.sh
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test,web]'
	$(BIN)/python -m kviewer.core.warm  # numba's kernels compiled now, not in the first window
	$(BIN)/python -m compileall -q kviewer  # bytecode now: with PYTHONDONTWRITEBYTECODE set, each start compiled the sources (0.3 s)
	touch $(STAMP)

env: $(STAMP)

# With no display (a headless machine) the window opens on a virtual X server.
run: env
	@if [ -n "$$DISPLAY" ]; then $(BIN)/kviewer $(ARGS); else $(XVFB) $(BIN)/kviewer $(ARGS); fi

# Two pytest processes: the GUI tests (hundreds of windows) and the rest. In one process,
# after all of them, off-screen pictures were seen to come out black. Off-screen pictures
# now come from EGL windows, apart from the views' GLX contexts (scene/offscreen.py), and
# tests/app/test_exports.py checks a picture after a long window session; until a whole
# run in one process has been seen to pass, the split stays.
# The tests that open pages (tests/web: `kviewer web`, `pytest -m web` runs them alone;
# tests/test_html.py: the HTML scene) drive Debian's headless chromium.
test: env
	bash .ci/system-deps.sh browser
	$(XVFB) $(BIN)/python -m pytest --ignore=tests/app $(PYTEST_ARGS)
	$(XVFB) $(BIN)/python -m pytest tests/app $(PYTEST_ARGS)

lint: env
	$(BIN)/ruff check kviewer tests
	$(BIN)/ruff format --check kviewer tests
	$(BIN)/lint-imports

bench: env
	$(BIN)/python -m kviewer.bench
	$(XVFB) $(BIN)/python -m kviewer.app.bench

clean:
	rm -rf $(VENV) build *.egg-info
