# The project's two commands (see README.md):
#   make demo   builds in release mode and runs the demo pipeline into out/
#   make test   runs formatting, lint, every test of the workspace and the
#               documented commands (tools/docs/check-commands.sh, debug binaries)
#
# CI runs `make test` through .ci/run with MSK_REQUIRE_REFERENCE=1, which turns
# a missing ../shared/reference into a failure instead of a skip.

CARGO ?= cargo
OUT ?= out
BIN := target/release

.PHONY: demo test build build-demo fixtures bench clean pipeline bench-pipeline bench-spine conformance figures uncertainty
# `make demo TRIAL=squat_fast`: the demo's trial, for both its halves (the
# stages of tools/demo and the pipeline's loads, SO and JRA it reads).
TRIAL ?= stoop_natural
DEMO_TRIALS ?= $(TRIAL)
# The binaries the demo runs: building only these skips msk-scso, msk-scale
# and msk-fixtures (the generator), about a tenth of a fresh release build.
DEMO_BINS := msk-model msk-ik msk-id msk-ehfm msk-so msk-jra msk-normalize msk-filter-loads msk-view \
  $(if $(filter 1,$(UNCERTAINTY)),msk-uncertainty)
# `make demo UNCERTAINTY=1`: the pipeline's Monte Carlo study of the trial
# too (tools/pipeline UNCERTAINTY=1, docs/uncertainty.md), drawn in the report.

build:
	$(CARGO) build --release --workspace --bins

build-demo:
	$(CARGO) build --release $(addprefix --bin ,$(DEMO_BINS))

fixtures: build
	$(BIN)/msk-fixtures --out fixtures

demo: build-demo
	$(MAKE) -C tools/demo OUT=$(abspath $(OUT)) BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures) TRIAL=$(TRIAL)
	$(MAKE) -C tools/pipeline OUT=$(abspath $(OUT))/pipeline BIN=$(abspath $(BIN)) \
	  FIXTURES=$(abspath fixtures) TRIALS="$(DEMO_TRIALS)"
	$(MAKE) --no-print-directory -C tools/demo view OUT=$(abspath $(OUT)) BIN=$(abspath $(BIN)) \
	  FIXTURES=$(abspath fixtures) TRIAL=$(TRIAL)

# `make pipeline` runs all six fixture trials (make -j2 pipeline for two cores).
pipeline: build
	$(MAKE) -C tools/pipeline OUT=$(abspath $(OUT))/pipeline BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)

# `make uncertainty`: the Monte Carlo study of stoop_natural (500 runs, every
# source; docs/uncertainty.md) into out/uncertainty, after the pipeline's own
# run of the trial, the anchor the in-process chain must reproduce.
uncertainty: build
	$(MAKE) -C tools/uncertainty OUT=$(abspath $(OUT))/uncertainty BIN=$(abspath $(BIN)) \
	  FIXTURES=$(abspath fixtures) PIPELINE_OUT=$(abspath $(OUT))/pipeline

# `make figures` regenerates docs/figures.md from the six trials' pipeline and
# EHF&M outputs (every figure the docs state about the fixtures).
figures: build
	$(MAKE) -j2 -C tools/pipeline OUT=$(abspath $(OUT))/pipeline BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)
	$(MAKE) -j2 -C tools/ehfm all OUT=$(abspath $(OUT))/ehfm BIN=$(abspath $(BIN)) FIXTURES=$(abspath fixtures)
	python3 tools/docs/figures.py --bin $(BIN) --fixtures fixtures --pipeline $(OUT)/pipeline \
	  --ehfm $(OUT)/ehfm > docs/figures.md.tmp && mv docs/figures.md.tmp docs/figures.md

bench-pipeline: build
	tools/bench/bench.sh $(abspath $(BIN)) $(abspath $(OUT))/bench

# `make bench-spine` (not part of `make test`): the 520-muscle spine trial
# benchmark (issue 24, tools/bench/spine.py): generates the trial into
# $(OUT)/bench-spine, times every stage's release binary whole, per frame and
# over its first frame alone, runs OpenSim 4.6 on the same trial when
# OPENSIM_PYTHON has it (default: make conformance's environment; skipped
# with a note otherwise) and writes docs/bench-spine.md.
MSK_REFERENCE_DIR ?= $(abspath ../shared/reference)
SPINE_MODEL ?= $(MSK_REFERENCE_DIR)/spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim
OPENSIM_PYTHON ?= $(abspath target/conformance-venv/bin/python)
SPINE_BINS := msk-fixtures msk-model msk-scale msk-ik msk-id msk-so msk-scso msk-jra

bench-spine:
	$(CARGO) build --release $(addprefix --bin ,$(SPINE_BINS))
	$(PYTHON) tools/bench/spine.py --bin $(BIN) --model $(SPINE_MODEL) --work $(OUT)/bench-spine \
	  --opensim-python $(OPENSIM_PYTHON) --doc docs/bench-spine.md

SKIPLOG := target/reference-skipped.txt

test:
	@mkdir -p target && rm -f $(SKIPLOG)
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace
	tools/docs/check-commands.sh target/debug target/check-commands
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
# CONFORMANCE_FLAGS="--only REGEX" runs some cases only (the report then holds those);
# "--jobs 1" runs the cases one at a time (default: one per core; costs are CPU times).
PYTHON ?= python3
CONFORMANCE_VENV := target/conformance-venv
CONFORMANCE_BINS := msk-model msk-ik msk-id msk-so msk-jra msk-scale msk-ehfm msk-rra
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

# `make workflow` (not part of `make test`): the lifting-trials workflow
# (tools/workflow/Snakefile, docs/workflow.md): the samples table
# tools/workflow/samples.tsv in, every trial's chain out into $(OUT)/workflow,
# with Snakemake from PyPI in its own virtual environment under target/ and
# WORKFLOW_CORES (2) cores. `make workflow-slurm` runs the same workflow
# through SLURM (tools/slurm/start.sh starts a single-node one here).
# WORKFLOW_FLAGS: more snakemake options (-n, --forcerun so, --forceall);
# WORKFLOW_CONFIG: config overrides (samples=my.tsv so=msk-scso).
# WORKFLOW_GROUP=trial (workflow-slurm): one SLURM job per trial, its jobs
# run inside on WORKFLOW_CORES cores, instead of one SLURM job per job.
# With BIN set to another folder its binaries are used and nothing is built.
.PHONY: workflow workflow-slurm workflow-bins workflow-check
WORKFLOW_VENV := target/workflow-venv
WORKFLOW_OUT ?= $(OUT)/workflow
WORKFLOW_CORES ?= 2
WORKFLOW_FLAGS ?=
WORKFLOW_CONFIG ?=
WORKFLOW_BINS := msk-ik msk-id msk-ehfm msk-so msk-scso msk-jra msk-normalize msk-scale msk-uncertainty
WORKFLOW_BUILD := $(if $(filter target/release,$(BIN)),workflow-bins)
WORKFLOW_GROUP ?=
WORKFLOW_GROUP_RULES := ik cycle approach1 approach2 approach_weld ik_box approach5 id so jra normalize compare uncertainty
WORKFLOW_GROUP_FLAGS = $(if $(WORKFLOW_GROUP),--groups $(patsubst %,%=$(WORKFLOW_GROUP),$(WORKFLOW_GROUP_RULES)) \
  --cores $(WORKFLOW_CORES))
SNAKEMAKE = $(WORKFLOW_VENV)/bin/snakemake --snakefile $(abspath tools/workflow/Snakefile) \
  --directory $(abspath $(WORKFLOW_OUT)) --config bin=$(abspath $(BIN)) $(WORKFLOW_CONFIG)

$(WORKFLOW_VENV)/installed: tools/workflow/requirements.txt
	$(PYTHON) -m venv $(WORKFLOW_VENV)
	$(WORKFLOW_VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r $<
	touch $@

workflow-bins:
	$(CARGO) build --release $(addprefix --bin ,$(WORKFLOW_BINS))

workflow: $(WORKFLOW_VENV)/installed $(WORKFLOW_BUILD)
	@mkdir -p $(WORKFLOW_OUT)
	$(SNAKEMAKE) --cores $(WORKFLOW_CORES) $(WORKFLOW_FLAGS)

# On a real cluster: WORKFLOW_SLURM_START= (SLURM is there already) and
# WORKFLOW_PROFILE=your/profile (docs/workflow.md).
WORKFLOW_SLURM_START ?= tools/slurm/start.sh
WORKFLOW_PROFILE ?= tools/workflow/profiles/slurm

workflow-slurm: $(WORKFLOW_VENV)/installed $(WORKFLOW_BUILD)
	$(WORKFLOW_SLURM_START)
	@mkdir -p $(WORKFLOW_OUT)
	$(SNAKEMAKE) --profile $(abspath $(WORKFLOW_PROFILE)) $(WORKFLOW_GROUP_FLAGS) $(WORKFLOW_FLAGS)

# Byte-identity with tools/ehfm's Makefile, -c1 against -c2, a resumed run
# (tools/workflow/check.sh; --slurm also through SLURM).
workflow-check: $(WORKFLOW_VENV)/installed $(WORKFLOW_BUILD)
	tools/workflow/check.sh $(abspath $(BIN)) $(abspath target/workflow-check) $(CHECK_FLAGS)

# `make study3` (not part of `make test`): the thesis' study 3
# (tools/study3/Snakefile, docs/study3.md): the lifting model and the
# cyclist model ($(SPINE_MODEL)) scaled to 11 body masses, 13 static trunk
# flexions each, SO then JRA at the five lumbar levels, the four
# normalizations tested per level and task, into $(OUT)/study3; then
# docs/study3.md and docs/study3/*.svg from its report. Uses the workflow's
# virtual environment (target/workflow-venv) and STUDY3_CORES (2) cores.
# `make study3-slurm` runs it through SLURM (the workflow's profile);
# `make study3-check` checks resuming, -c1 against -c2 and (CHECK_FLAGS=--slurm)
# SLURM against local, byte for byte (tools/study3/check.sh).
.PHONY: study3 study3-slurm study3-bins study3-check
STUDY3_OUT ?= $(OUT)/study3
STUDY3_CORES ?= 2
STUDY3_FLAGS ?=
STUDY3_CONFIG ?=
STUDY3_BINS := msk-scale msk-model msk-so msk-jra msk-normalize
STUDY3_BUILD := $(if $(filter target/release,$(BIN)),study3-bins)
STUDY3_SMK = $(WORKFLOW_VENV)/bin/snakemake --snakefile $(abspath tools/study3/Snakefile) \
  --directory $(abspath $(STUDY3_OUT)) --config bin=$(abspath $(BIN)) cyclist_file=$(SPINE_MODEL) $(STUDY3_CONFIG)

study3-bins:
	$(CARGO) build --release $(addprefix --bin ,$(STUDY3_BINS))

study3: $(WORKFLOW_VENV)/installed $(STUDY3_BUILD)
	@mkdir -p $(STUDY3_OUT)
	$(STUDY3_SMK) --cores $(STUDY3_CORES) $(STUDY3_FLAGS)
	tools/study3/docs.sh $(abspath $(STUDY3_OUT))

# One SLURM job per 26 simulations (SO and JRA) by default: the jobs are
# short, and SLURM's per-job cost (2.7 s here) would dominate; set
# STUDY3_SLURM_GROUPS= for one SLURM job per job (docs/study3.md, Measured).
STUDY3_SLURM_GROUPS ?= --groups so=sim jra=sim --group-components sim=26 --cores $(STUDY3_CORES)

study3-slurm: $(WORKFLOW_VENV)/installed $(STUDY3_BUILD)
	$(WORKFLOW_SLURM_START)
	@mkdir -p $(STUDY3_OUT)
	$(STUDY3_SMK) --profile $(abspath $(WORKFLOW_PROFILE)) $(STUDY3_SLURM_GROUPS) $(STUDY3_FLAGS)
	tools/study3/docs.sh $(abspath $(STUDY3_OUT))

study3-check: $(WORKFLOW_VENV)/installed $(STUDY3_BUILD)
	tools/study3/check.sh $(abspath $(BIN)) $(abspath target/study3-check) $(SPINE_MODEL) $(CHECK_FLAGS)
