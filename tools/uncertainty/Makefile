# Monte Carlo uncertainty and Sobol sensitivity of a trial's spinal loads
# (issue 25, docs/uncertainty.md): msk-uncertainty runs the pipeline's chain
# in process SAMPLES times over sampled inputs and writes bands, peak
# distributions and indices into $(OUT).
#
#   make -C tools/uncertainty                       stoop_natural, 500 runs, every source
#   make -C tools/uncertainty SAMPLES=90 SOURCES=markers,segments
#   make -C tools/uncertainty threads-check         same seed, 1 and 2 threads, same bytes
#
# The pipeline's own run of the trial (tools/pipeline) comes first: its
# <trial>_curves.sto is the anchor the nominal in-process run must
# reproduce to 1e-9 N before any sampling.

BIN ?= ../../target/release
FIXTURES ?= ../../fixtures
OUT ?= ../../out/uncertainty
PIPELINE_OUT ?= $(OUT)/pipeline
HERE := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))

TRIAL ?= stoop_natural
# Outputs are $(OUT)/$(NAME)_bands.sto, _peaks.csv, _sobol.csv, _runs.csv, _bands.svg, _summary.md.
NAME ?= $(TRIAL)
MODEL ?= $(FIXTURES)/models/lifting_75kg.osim
SAMPLES ?= 500
SEED ?= 1
SOURCES ?= all
THREADS ?=
# SO and JRA on every STEP-th frame; the anchor check runs only at 1.
STEP ?= 1
# Runs of the thread check (a multiple of k + 2 = 10 for the eight sources).
CHECK_SAMPLES ?= 40

UNCERTAINTY_BIN ?= $(BIN)/msk-uncertainty
RESIDUALS := $(HERE)../pipeline/residual_actuators.xml
duration = $(shell sed -n 's/.*"duration_s": *\([0-9.]*\).*/\1/p' $(FIXTURES)/trials/$(1)_events.json)

ARGS = --model $(MODEL) --markers $(FIXTURES)/trials/$(TRIAL)_markers.trc \
  --grf $(FIXTURES)/trials/$(TRIAL)_grf.xml --actuators $(RESIDUALS) \
  --time 0 $(call duration,$(TRIAL)) --step $(STEP) --seed $(SEED) --sources $(SOURCES) \
  --name $(NAME)

.PHONY: all threads-check readme clean
all: $(OUT)/$(NAME)_summary.md
	@cat $(OUT)/$(NAME)_summary.md

$(PIPELINE_OUT)/$(TRIAL)_curves.sto:
	$(MAKE) -C $(HERE)../pipeline OUT=$(abspath $(PIPELINE_OUT)) BIN=$(abspath $(BIN)) \
	  FIXTURES=$(abspath $(FIXTURES)) TRIALS=$(TRIAL) curves

$(OUT)/$(NAME)_summary.md: $(PIPELINE_OUT)/$(TRIAL)_curves.sto
	@mkdir -p $(OUT)
	/usr/bin/time -f "msk-uncertainty: %e s wall, %U s user, %S s system" \
	  $(UNCERTAINTY_BIN) $(ARGS) --samples $(SAMPLES) $(if $(THREADS),--threads $(THREADS)) \
	  $(if $(filter 1,$(STEP)),--anchor $<) --out-dir $(OUT) 2> $(OUT)/$(NAME).log > $(OUT)/$(NAME)_headline.txt \
	  || { cat $(OUT)/$(NAME).log; exit 1; }
	@cat $(OUT)/$(NAME).log

# The same seed on 1 and on 2 threads: every output byte for byte.
threads-check:
	@mkdir -p $(OUT)/threads1 $(OUT)/threads2
	$(UNCERTAINTY_BIN) $(ARGS) --samples $(CHECK_SAMPLES) --threads 1 --out-dir $(OUT)/threads1 > /dev/null
	$(UNCERTAINTY_BIN) $(ARGS) --samples $(CHECK_SAMPLES) --threads 2 --out-dir $(OUT)/threads2 > /dev/null
	diff -r $(OUT)/threads1 $(OUT)/threads2 && echo "threads-check: 1 and 2 threads give identical outputs"

# The README's sentence on the L5/S1 peak.
readme: $(OUT)/$(NAME)_summary.md
	@cat $(OUT)/$(NAME)_headline.txt

clean:
	rm -rf $(OUT)
