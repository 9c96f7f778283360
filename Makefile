# Everything runs from a local virtual environment that the Makefile creates.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all install test lint typecheck demo demo-headless bench clean frontend frontend-check browser
.PHONY: graphviz diagrams vscode vscode-check

all: test

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check src tests bench

typecheck: $(STAMP)
	$(BIN)/mypy

# lrp graph's svg/png tests need Graphviz's dot; install it only when it is missing.
graphviz:
	@command -v dot >/dev/null || flock /tmp/lrp-apt.lock $(SUDO) sh -c \
		'apt-get install -y graphviz || (apt-get update && apt-get install -y graphviz)'

# The VS Code extension (editors/vscode): npm ci from its lockfile, bundle, grammar test.
VSCODE_STAMP := editors/vscode/node_modules/.installed

$(VSCODE_STAMP): editors/vscode/package-lock.json
	cd editors/vscode && npm ci --no-audit --no-fund
	touch $(VSCODE_STAMP)

vscode vscode-check: $(VSCODE_STAMP)
	cd editors/vscode && npm run --silent build && npm test --silent

diagrams: $(STAMP)
	for f in examples/*.lrp; do $(BIN)/lrp graph $$f -o docs/diagrams/$$(basename $$f .lrp).png; done

test: lint typecheck frontend-check browser graphviz vscode-check
	$(BIN)/python -m pytest -q

# The page of `lrp edit` (frontend/). Node is needed only to rebuild it: the built bundle is
# committed in src/lrp/ui/static/, so pip install and make demo need no Node.
NPM_STAMP := frontend/node_modules/.installed

$(NPM_STAMP): frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund
	touch $(NPM_STAMP)

# Rebuild the committed bundle from the sources (then commit src/lrp/ui/static/).
frontend: $(NPM_STAMP)
	cd frontend && npm run --silent typecheck && npm run --silent build

# Fail when the committed bundle is not what the sources build.
frontend-check: $(NPM_STAMP)
	cd frontend && npm run --silent typecheck
	rm -rf out/frontend-check
	cd frontend && node build.mjs --outdir ../out/frontend-check
	diff -r out/frontend-check src/lrp/ui/static > /dev/null || { \
		echo "src/lrp/ui/static/ differs from what frontend/ builds: run 'make frontend' and commit it" >&2; \
		diff -rq out/frontend-check src/lrp/ui/static >&2; exit 1; }

# Debian's Chromium for the page's end-to-end tests (tests/ui); never `playwright install`.
browser:
	test -x /usr/bin/chromium || flock /tmp/lrp-apt.lock sh -c \
		'test -x /usr/bin/chromium || { apt-get update -qq && apt-get install -y -qq chromium; }'

# The paper's experience: edit the line follower in the browser while it runs (Ctrl-C stops).
demo: $(STAMP)
	$(BIN)/lrp edit examples/line_follower.lrp --sim line

# One headless run of the same robot on the simulator, plotted to out/.
demo-headless: $(STAMP)
	mkdir -p out
	$(BIN)/lrp run examples/line_follower.lrp --sim line --speed max --duration 600 \
		--until follower/end --plot out/demo-trajectory.png

bench: $(STAMP)
	$(BIN)/python bench/interpreter_bench.py
	$(BIN)/python bench/server_bench.py
	$(BIN)/python bench/sim_bench.py
	$(BIN)/python bench/check_bench.py
	$(BIN)/python bench/world_memory_bench.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache
