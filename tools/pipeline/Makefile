# The main job (issue 10): markers of a box lift to L5/S1 compression.
#
#   IK -> plates low-passed as the coordinates are (msk-filter-loads)
#      -> hand loads (EHF&M approach 1, merged with the filtered plates;
#      APPROACH picks another of the five)
#      -> ID (with pelvis residuals) -> SO -> JRA (L5/S1, L4/L5, L1/L2,
#      compression and shear) -> time-normalized curves, peaks, SVG plot
#
# Every target is a file whose prerequisites are its inputs, so `make -j2`
# runs trials in parallel and rerunning a stage redoes only what follows it
# (touch $(OUT)/stoop_natural_ik.mot and only that trial's later stages rerun).
# Swap a stage by overriding its variable:
#   make -C tools/pipeline SO=msk-scso        stability-constrained SO
#   make -C tools/pipeline APPROACH=5         EHF&M approach 1 to 5 (below)
#   make -C tools/pipeline TRIALS="stoop_fast squat_fast" OUT=/tmp/p
#   make -C tools/pipeline TIME="1.5 2.0"     a time window (the curves: the handling phase inside it)
#   make -C tools/pipeline RRA=1              residual reduction between IK and ID/SO
#   make -C tools/pipeline UNCERTAINTY=1      Monte Carlo bands and Sobol indices per trial
#
# Paths below are relative to this directory unless overridden (the root
# Makefile passes absolute ones).

BIN ?= ../../target/release
FIXTURES ?= ../../fixtures
OUT ?= ../../out/pipeline
HERE := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))

TRIALS ?= stoop_slow stoop_natural stoop_fast squat_slow squat_natural squat_fast
MODEL ?= $(FIXTURES)/models/lifting_75kg.osim
APPROACH ?= 1
ifeq ($(filter $(APPROACH),1 2 3 4 5),)
$(error APPROACH=$(APPROACH): expected one of the EHF&M approaches 1, 2, 3, 4, 5)
endif
# Approach 5 (the tracked box's handle forces): GCV-smooth the box and allow
# its grip +-10 cm vertically, as tools/ehfm does (see A5_FLAGS there).
A5_FLAGS ?= --gcv --grip 0.05 0.10 0.05
# Approaches 3 and 4: welds from the hand-to-box pose averaged over handling.
WELD_FLAGS ?= --weld-average
# Low-pass cutoff for the coordinates in ID, SO and JRA (Hz), as the thesis' 6 Hz.
LOWPASS ?= 6
# Time window START END (s); empty: the whole trial.
TIME ?=
BOX_MASS ?= 10

IK ?= $(BIN)/msk-ik
FILTER_LOADS ?= $(BIN)/msk-filter-loads
EHFM ?= $(BIN)/msk-ehfm
ID ?= $(BIN)/msk-id
SO ?= msk-so
JRA ?= $(BIN)/msk-jra
NORMALIZE ?= $(BIN)/msk-normalize

# SO=msk-scso (or msk-so) names a workspace binary; anything else is a path.
SO_BIN := $(if $(filter msk-so msk-scso,$(SO)),$(BIN)/$(SO),$(SO))
SO_PREFIX := $(if $(filter msk-scso,$(notdir $(SO))),scso,so)
# Likewise every file another APPROACH than 1 changes carries it
# (T_id_a5.sto, T_so_a5/, T_jra_so_a5.sto, T_curves_a5.sto, T_peaks_a5.csv).
A := $(if $(filter 1,$(APPROACH)),,_a$(APPROACH))
# The curves, peaks and plot of another SO than msk-so carry its prefix
# (T_curves_scso.sto, T_peaks_scso.csv): every file the SO choice changes
# has its own name, so SO=msk-scso into a folder where msk-so ran does not
# leave msk-so's peaks standing for msk-scso's.
C := $(if $(filter so,$(SO_PREFIX)),,_$(SO_PREFIX))$(A)
# msk-so and msk-scso filter as ID and JRA do (another SO binary gets no
# flag); every stage gets the same window, TIME_FLAG.
# msk-scso: the stability of the five lumbar levels (the thesis' SCSO); its
# default, every joint, asks the hips for a stiffness their muscles lack.
SCSO_JOINTS ?= --joints L5_S1,L4_L5,L3_L4,L2_L3,L1_L2 --axes x,z
SO_FLAGS := $(if $(filter msk-so msk-scso,$(notdir $(SO))),--lowpass $(LOWPASS)) \
  $(if $(filter msk-scso,$(notdir $(SO))),$(SCSO_JOINTS))
RESIDUALS := $(HERE)residual_actuators.xml
JOINTS := L5_S1,L4_L5,L1_L2
TIME_FLAG = $(if $(BOX_MODEL),--time $$($(call cycle_start,$(1))) $$($(call cycle_end,$(1))),\
  $(if $(TIME),--time $(TIME),--time $(call trial_span,$(1))))
# The whole trial, 0 to its duration (from the fixture's events file).
trial_span = 0 $(shell sed -n 's/.*"duration_s": *\([0-9.]*\).*/\1/p' $(FIXTURES)/trials/$(1)_events.json)

markers = $(FIXTURES)/trials/$(1)_markers.trc
# What the EHF&M approach gives ID, SO and JRA (thesis 4.3.4; tools/ehfm's
# header): 1 and 5 external hand loads merged with the plates, on the base
# model; 2 the model with half the box in each hand, 3 the half boxes welded
# to the hands and to each other (IK with the box markers on the welded
# model), 4 approach 3's IK on the model without the weld, each on the
# plates alone and over the handling phase only, since their models hold
# the box (with TIME, the part of the handling phase inside it).
hands_file_1 = external_loads.xml
hands_file_2 = model_so_handling.osim
hands_file_3 = model_so.osim
hands_file_4 = model_so.osim
hands_file_5 = external_loads.xml
hands = $(OUT)/$(1)_hands$(APPROACH)/$(hands_file_$(APPROACH))
approach_flags_1 = --grf $(OUT)/$(1)_grf_lowpass.xml
approach_flags_2 =
approach_flags_3 = --coordinates $(OUT)/$(1)_ik.mot $(WELD_FLAGS)
approach_flags_4 = --coordinates $(OUT)/$(1)_ik.mot $(WELD_FLAGS)
approach_flags_5 = --grf $(OUT)/$(1)_grf_lowpass.xml $(A5_FLAGS)
BOX_MODEL := $(filter 2 3 4,$(APPROACH))
# The coordinates and model ID, SO and JRA read (RRA=1 redefines both, below).
coords = $(if $(filter 3 4,$(APPROACH)),$(OUT)/$(1)_hands$(APPROACH)/ik.mot,$(OUT)/$(1)_ik.mot)
stage_model = $(if $(BOX_MODEL),$(call hands,$(1)),$(MODEL))
loads = $(if $(BOX_MODEL),$(OUT)/$(1)_grf_lowpass.xml,$(call hands,$(1)))
plates = $(FIXTURES)/trials/$(1)_grf.xml $(FIXTURES)/trials/$(1)_grf.mot

.PHONY: all ik loads id so jra curves clean rra
all: id curves
	@echo "pipeline outputs in $(OUT):"
	@for t in $(TRIALS); do echo "  $$t: L5/S1 peaks"; sed 's/^/    /' $(OUT)/$${t}_peaks$(C).csv | head -4; done

ik: $(TRIALS:%=$(OUT)/%_ik.mot)
loads: $(foreach t,$(TRIALS),$(call hands,$(t)))
id: $(TRIALS:%=$(OUT)/%_id$(A).sto)
so: $(TRIALS:%=$(OUT)/%_$(SO_PREFIX)$(A)/$(SO_PREFIX)_StaticOptimization_force.sto)
jra: $(TRIALS:%=$(OUT)/%_jra_$(SO_PREFIX)$(A).sto)
curves: $(TRIALS:%=$(OUT)/%_peaks$(C).csv) $(TRIALS:%=$(OUT)/%_L5S1$(C).svg)

$(OUT):
	mkdir -p $@

.SECONDARY:
.SECONDEXPANSION:

# Inverse kinematics of the noisy markers.
$(OUT)/%_ik.mot: $$(call markers,%) $(MODEL) | $(OUT)
	$(IK) --model $(MODEL) --markers $(call markers,$*) --out $@ \
	  --marker-errors $(OUT)/$*_ik_marker_errors.sto 2>$(OUT)/$*_ik.log
	@tail -1 $(OUT)/$*_ik.log

# The force plates low-passed with the coordinates' filter and cutoff, as a
# lab filters its plate data before inverse dynamics.
$(OUT)/%_grf_lowpass.xml: $$(call plates,%) | $(OUT)
	$(FILTER_LOADS) --external-loads $(FIXTURES)/trials/$*_grf.xml --lowpass $(LOWPASS) \
	  --out $@ 2> $(OUT)/$*_grf_lowpass.log

# The hand loads or box model of the EHF&M approach (approach 1: half the
# box weight on each hand during handling, merged with the plates); stdout
# holds the phases (used as the cycle below).
$(OUT)/%_hands$(APPROACH)/$(hands_file_$(APPROACH)): $$(call markers,%) $(OUT)/%_grf_lowpass.xml \
  $(if $(filter 3 4,$(APPROACH)),$(OUT)/%_ik.mot) $(MODEL) | $(OUT)
	$(EHFM) approach$(APPROACH) --model $(MODEL) --markers $(call markers,$*) \
	  --box-mass $(BOX_MASS) $(call approach_flags_$(APPROACH),$*) \
	  --out $(OUT)/$*_hands$(APPROACH) > $(OUT)/$*_phases.txt

# Approaches 3 and 4: IK with the box markers on the welded model over the
# handling phase.
$(OUT)/%_hands$(APPROACH)/ik.mot: $(OUT)/%_hands$(APPROACH)/$(hands_file_$(APPROACH))
	$(IK) --model $(OUT)/$*_hands$(APPROACH)/model_ik.osim --markers $(call markers,$*) \
	  $(call TIME_FLAG,$*) --out $@ 2>$(OUT)/$*_hands$(APPROACH)/ik.log
	@tail -1 $(OUT)/$*_hands$(APPROACH)/ik.log

LOADS = $(call loads,$*)

# Inverse dynamics; the pelvis residuals measure what the loads miss.
$(OUT)/%_id$(A).sto: $$(call coords,$$*) $$(call hands,%) $$(call stage_model,$$*)
	$(ID) --model $(call stage_model,$*) --coordinates $< --external-loads $(LOADS) \
	  --exclude Muscles --lowpass $(LOWPASS) $(call TIME_FLAG,$*) \
	  --out $@ --residuals $(OUT)/$*_residuals$(A).sto 2> $(OUT)/$*_id$(A).log

# Static optimization (muscles, the model's limb reserves, pelvis residuals).
$(OUT)/%_$(SO_PREFIX)$(A)/$(SO_PREFIX)_StaticOptimization_force.sto: $$(call coords,$$*) $$(call hands,%) $$(call stage_model,$$*) $(RESIDUALS)
	$(SO_BIN) --model $(call stage_model,$*) --coordinates $< --external-loads $(LOADS) \
	  --actuators $(RESIDUALS) $(SO_FLAGS) $(call TIME_FLAG,$*) \
	  --prefix $(SO_PREFIX) --out-dir $(OUT)/$*_$(SO_PREFIX)$(A) > $(OUT)/$*_$(SO_PREFIX)$(A).log

# Joint reactions on the lower vertebra of each level, in its frame, with
# compression along its y axis and the two shears.
$(OUT)/%_jra_$(SO_PREFIX)$(A).sto: $(OUT)/%_$(SO_PREFIX)$(A)/$(SO_PREFIX)_StaticOptimization_force.sto $$(call coords,$$*) $(RESIDUALS)
	$(JRA) --model $(call stage_model,$*) --actuators $(RESIDUALS) --coordinates $(call coords,$*) --forces $< \
	  --external-loads $(LOADS) --joints $(JOINTS) --on child --in child \
	  --resultant --decompose L5_S1 --decompose L4_L5 --decompose L1_L2 \
	  --lowpass $(LOWPASS) $(call TIME_FLAG,$*) --out $@ 2> $(OUT)/$*_jra$(A).log

# Time normalization over the handling cycle (box on to box off, from the
# hand-acceleration threshold), 101 points, and the plot of L5/S1. With
# TIME, the part of the handling phase inside the window (msk-normalize
# refuses a window that misses the handling phase, naming both).
cycle_start = awk -v w="$(TIME)" '$$1=="handling"{s=$$2; if (w!="") {split(w,t," "); if (t[1]+0>s+0) s=t[1]}; print s}' $(OUT)/$(1)_phases.txt
cycle_end = awk -v w="$(TIME)" '$$1=="handling"{e=$$3; if (w!="") {split(w,t," "); if (t[2]+0<e+0) e=t[2]}; print e}' $(OUT)/$(1)_phases.txt
# Approaches 2 to 4 ran over the handling phase only: their cycle is the
# frames JRA wrote (the first and last inside it, a frame interval or less
# from its ends).
cycle_flags = $(if $(BOX_MODEL),,--start $$($(call cycle_start,$(1))) --end $$($(call cycle_end,$(1))))
$(OUT)/%_curves$(C).sto $(OUT)/%_L5S1$(C).svg &: $(OUT)/%_jra_$(SO_PREFIX)$(A).sto $$(call hands,%)
	$(NORMALIZE) timenorm $< -n 101 \
	  $(call cycle_flags,$*) \
	  --columns L5_S1_compression,L5_S1_shear_x,L5_S1_shear_z,L4_L5_compression,L4_L5_shear_x,L1_L2_compression,L1_L2_shear_x \
	  -o $(OUT)/$*_curves$(C).sto
	$(NORMALIZE) timenorm $< -n 101 \
	  $(call cycle_flags,$*) \
	  --columns L5_S1_compression -o $(OUT)/$*_L5S1_curve$(C).sto --plot $(OUT)/$*_L5S1$(C).svg

$(OUT)/%_peaks$(C).csv: $(OUT)/%_curves$(C).sto
	$(NORMALIZE) peaks $< -o $@

clean:
	rm -rf $(OUT)

# ---------------------------------------------------------------- RRA=1 (issue 22)
# Residual reduction between IK and ID/SO/JRA: msk-rra tracks the IK
# coordinates (FIR low-pass at LOWPASS, as RRATool filters) with the pelvis
# residual actuators and a coordinate actuator per independent coordinate
# (rra_actuators.xml, rra_tasks.xml), shifts RRA_BODY's mass centre to
# remove the average residual moments, and ID, SO and JRA then read its
# kinematics (<trial>_rra/rra_Kinematics_q.sto) and adjusted model, as
# they read IK's. `make rra` runs RRA alone (any RRA value).
RRA ?=
RRA_BIN ?= $(BIN)/msk-rra
RRA_ACTUATORS ?= $(HERE)rra_actuators.xml
RRA_TASKS ?= $(HERE)rra_tasks.xml
RRA_BODY ?= thorax
# Half of RRATool's recommended 1 ms: CMC ramps each control from the
# previous interval's value, and on the light hands under the moving hand
# loads that lag leaves errors proportional to the window (3 deg at 1 ms on
# stoop_fast's wrists, 1.6 deg at 0.5 ms).
RRA_WINDOW ?= 0.0005

rra: $(TRIALS:%=$(OUT)/%_rra/rra_Kinematics_q.sto)

$(OUT)/%_rra/rra_Kinematics_q.sto $(OUT)/%_rra/rra_adjusted.osim &: $(OUT)/%_ik.mot $(OUT)/%_hands$(APPROACH)/external_loads.xml $(MODEL) $(RRA_ACTUATORS) $(RRA_TASKS)
	$(RRA_BIN) --model $(MODEL) --actuators $(RRA_ACTUATORS) --replace-force-set \
	  --kinematics $< --tasks $(RRA_TASKS) --external-loads $(LOADS) --lowpass $(LOWPASS) \
	  $(call TIME_FLAG,$*) --window $(RRA_WINDOW) --adjust-com-body $(RRA_BODY) \
	  --results $(OUT)/$*_rra --name rra --output-model $(OUT)/$*_rra/rra_adjusted.osim \
	  > $(OUT)/$*_rra.log

ifeq ($(RRA),1)
ifneq ($(BOX_MODEL),)
$(error RRA=1 runs on the base model: APPROACH 1 or 5, not $(APPROACH))
endif
coords = $(OUT)/$(1)_rra/rra_Kinematics_q.sto
stage_model = $(OUT)/$(1)_rra/rra_adjusted.osim
endif

# ------------------------------------------------------- UNCERTAINTY=1 (issue 25)
# After each trial's curves, the Monte Carlo study of its loads
# (tools/uncertainty: UNCERTAINTY_SAMPLES runs of every source, bands, peak
# intervals, P(peak > 3400 N), Sobol indices) as $(OUT)/<trial>_uncertainty_*,
# the trial's curves file as the anchor of the in-process chain.
UNCERTAINTY ?=
UNCERTAINTY_SAMPLES ?= 500

uncertainty: $(TRIALS:%=$(OUT)/%_uncertainty_summary.md)

$(OUT)/%_uncertainty_summary.md: $(OUT)/%_curves.sto
	$(MAKE) --no-print-directory -C $(HERE)../uncertainty TRIAL=$* NAME=$*_uncertainty \
	  BIN=$(abspath $(BIN)) FIXTURES=$(abspath $(FIXTURES)) MODEL=$(abspath $(MODEL)) \
	  PIPELINE_OUT=$(abspath $(OUT)) OUT=$(abspath $(OUT)) SAMPLES=$(UNCERTAINTY_SAMPLES)

ifeq ($(UNCERTAINTY),1)
ifneq ($(A),)
$(error UNCERTAINTY=1 anchors its chain on approach 1's curves: APPROACH=1, not $(APPROACH))
endif
all: uncertainty
endif
