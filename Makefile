# Everything runs from a local virtual environment that the Makefile creates.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all install test lint typecheck demo demo-headless bench clean frontend frontend-check browser
.PHONY: graphviz diagrams vscode vscode-check
.PHONY: graphviz diagrams test-ros test-ros2 test-ros1 ros1-debs bench-ros netns-tools
.PHONY: fuzz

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
	$(MAKE) --no-print-directory test-ros

# Real ROS (docs/ros.md), each in a cached venv of its own: ROS 1 and ROS 2 message modules
# share names. ROS 2 runs inside a private network namespace, so no DDS traffic leaves it.
ROS2_VENV  := .venv-ros2
ROS2_STAMP := $(ROS2_VENV)/.installed
ROS1_VENV  := .venv-ros1
ROS1_STAMP := $(ROS1_VENV)/.installed
ROS1_DEBS  := python3-rosmaster python3-rospy python3-std-msgs python3-geometry-msgs \
	python3-sensor-msgs python3-nav-msgs python3-std-srvs python3-rosgraph-msgs \
	python3-actionlib python3-actionlib-msgs

$(ROS2_STAMP): pyproject.toml requirements-ros2.txt
	test -x $(ROS2_VENV)/bin/python || $(PYTHON) -m venv $(ROS2_VENV)
	$(ROS2_VENV)/bin/python -m pip install --quiet -r requirements-ros2.txt -e . 'pytest>=8'
	touch $(ROS2_STAMP)

# Debian's ROS 1 packages, installed only when one is missing.
ros1-debs:
	@installed=$$(dpkg-query -W -f='$${Status}\n' $(ROS1_DEBS) 2>/dev/null \
		| grep -c "install ok installed"); \
	[ "$$installed" = "$(words $(ROS1_DEBS))" ] || flock /tmp/lrp-apt.lock $(SUDO) sh -c \
		'apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
		 --no-install-recommends $(ROS1_DEBS)'

# The venv's own packages first; a .pth file APPENDS Debian's path (rospy and the messages).
# The ROS venvs get lrp and pytest only: lint, types and the browser are the main venv's.
$(ROS1_STAMP): pyproject.toml | ros1-debs
	test -x $(ROS1_VENV)/bin/python || $(PYTHON) -m venv $(ROS1_VENV)
	$(ROS1_VENV)/bin/python -m pip install --quiet -e . 'pytest>=8'
	echo /usr/lib/python3/dist-packages > "$$($(ROS1_VENV)/bin/python -c \
		'import sysconfig; print(sysconfig.get_paths()["purelib"])')/zz-debian-ros1.pth"
	touch $(ROS1_STAMP)

test-ros: test-ros2 test-ros1

# As root a plain network namespace; otherwise inside a user namespace of our own. A mount
# namespace too, for a /dev/shm of the run's own: Fast DDS's shared-memory ports are named
# by number only (fastrtps_port7000, ...), so concurrent runs on one machine (other network
# namespaces, other domains) and files left by killed processes would otherwise meet there.
NETNS := unshare --net --mount --fork $(shell [ "$$(id -u)" = 0 ] || echo --map-root-user)

netns-tools:
	@command -v ip >/dev/null || flock /tmp/lrp-apt.lock $(SUDO) sh -c \
		'apt-get update -qq && apt-get install -y -qq --no-install-recommends iproute2'

test-ros2: $(ROS2_STAMP) netns-tools
	$(NETNS) bash -c 'ip link set lo up && mount -t tmpfs -o size=256m lrp-shm /dev/shm && \
		ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=$$((RANDOM % 100 + 1)) \
		LRP_ROS_TESTS=2 $(ROS2_VENV)/bin/python -m pytest -q -p no:cacheprovider tests/ros'

test-ros1: $(ROS1_STAMP)
	LRP_ROS_TESTS=1 $(ROS1_VENV)/bin/python -m pytest -q -p no:cacheprovider tests/ros

# Both versions side by side: ROS 2 inside a network namespace, ROS 1 on a rosmaster of its own.
bench-ros: $(ROS2_STAMP) $(ROS1_STAMP) netns-tools
	$(PYTHON) bench/ros_bench.py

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
# The README's screenshots of the page, taken by the end-to-end tests' browser.
screenshots: $(STAMP) browser
	LRP_SCREENSHOTS_DIR=docs $(BIN)/python -m pytest -q tests/ui/page/test_screenshots.py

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
	$(BIN)/python bench/record_bench.py
	$(BIN)/python bench/check_bench.py
	$(BIN)/python bench/world_memory_bench.py
	$(BIN)/python bench/live_update_bench.py
	$(BIN)/python bench/lsp_bench.py
	$(MAKE) browser
	$(BIN)/python bench/page_bench.py

clean:
	rm -rf $(VENV) $(ROS2_VENV) $(ROS1_VENV) build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache

# The parser's mutation fuzzer, 1,000,000 cases (about 30 minutes of CPU time on this 2-core
# machine; `make fuzz FUZZ_JOBS=2` runs the same cases in two processes);
# `make test` runs a 500-case slice (tests/language/test_fuzz.py).
FUZZ_JOBS ?= 1
fuzz: $(STAMP)
	$(BIN)/python bench/fuzz_parser.py 1000000 0 --jobs=$(FUZZ_JOBS)
