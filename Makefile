# The project's two commands (see README.md):
#   make demo   builds in release mode and runs the demo pipeline into out/
#   make test   runs formatting, lint and every test of the workspace
#
# CI runs `make test` through .ci/run with MSK_REQUIRE_REFERENCE=1, which turns
# a missing ../shared/reference into a failure instead of a skip.

CARGO ?= cargo
OUT ?= out
BIN := target/release

.PHONY: demo test build build-demo fixtures bench clean pipeline bench-pipeline conformance
DEMO_TRIALS ?= stoop_natural
# The binaries the demo runs: building only these skips msk-scso, msk-scale
# and msk-fixtures (the generator), about a tenth of a fresh release build.
DEMO_BINS := msk-model msk-ik msk-id msk-ehfm msk-so msk-jra msk-normalize msk-filter-loads msk-view

build:
	$(CARGO) build --release --workspace --bins

build-demo:
	$(CARGO) build --release $(addprefix --bin ,$(DEMO_BINS))

fixtures: build
	$(BIN)/msk-fixtures --out fixtures

demo: build-demo
	$(MAKE) -C tools/demo OUT=$(abspath $(OUT)) BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)
	$(MAKE) -C tools/pipeline OUT=$(abspath $(OUT))/pipeline BIN=$(abspath $(BIN)) \
	  FIXTURES=$(abspath fixtures) TRIALS="$(DEMO_TRIALS)"
	$(MAKE) --no-print-directory -C tools/demo view OUT=$(abspath $(OUT)) BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)

# `make pipeline` runs all six fixture trials (make -j2 pipeline for two cores).
pipeline: build
	$(MAKE) -C tools/pipeline OUT=$(abspath $(OUT))/pipeline BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)

bench-pipeline: build
	tools/bench/bench.sh $(abspath $(BIN)) $(abspath $(OUT))/bench

SKIPLOG := target/reference-skipped.txt

test:
	@mkdir -p target && rm -f $(SKIPLOG)
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace
	@if [ -s $(SKIPLOG) ]; then \
	  echo "SKIPPED reference tests (../shared/reference not found):"; sort -u $(SKIPLOG) | sed 's/^/  /'; \
	  if [ -n "$$MSK_REQUIRE_REFERENCE" ]; then exit 1; fi; \
	else echo "reference tests: none skipped"; fi

bench:
	$(CARGO) bench --workspace

# `make conformance` (not part of `make test`): OpenSim 4.6 from PyPI in its own
# virtual environment under target/, the release binaries the cases run, then
# tools/conformance over every case of tools/conformance/cases.toml, writing
# docs/conformance.md and target/conformance/results.json.
# CONFORMANCE_FLAGS="--only REGEX" runs some cases only (the report then holds those).
PYTHON ?= python3
CONFORMANCE_VENV := target/conformance-venv
CONFORMANCE_BINS := msk-model msk-ik msk-id msk-so msk-jra msk-scale msk-ehfm
CONFORMANCE_FLAGS ?=

$(CONFORMANCE_VENV)/installed:
	$(PYTHON) -m venv $(CONFORMANCE_VENV)
	$(CONFORMANCE_VENV)/bin/python -m pip install --quiet --disable-pip-version-check opensim==4.6 numpy
	touch $@

conformance: $(CONFORMANCE_VENV)/installed
	$(CARGO) build --release $(addprefix --bin ,$(CONFORMANCE_BINS))
	PYTHONPATH=tools/conformance $(CONFORMANCE_VENV)/bin/python -m conformance $(CONFORMANCE_FLAGS)

clean:
	rm -rf $(OUT)
