# The five hand-load (EHF&M) approaches of thesis chapter 4 on every trial
# (issue 11, acceptance 1), then their comparison:
#
#   make -C tools/ehfm all            (or make -j2 -C tools/ehfm all)
#
# Per trial T (outputs in $(OUT)):
#   T_ik.mot           IK of the body markers on the base model (no box markers)
#   T_phases.txt       motion cycle (msk-ehfm cycle): the handling phase
#   T/aA/...           approach A's inputs, then id.sto, residuals.sto,
#                      so/so_StaticOptimization_force.sto, jra.sto
#   T_compare.csv|.md|.svg   msk-ehfm compare of the five approaches
# Then, over all trials (msk-ehfm agreement, from the T/aN/jra.sto files):
#   agreement.csv      y = a x trend lines of every approach on REFERENCE
#   agreement_icc.csv  ICC(A,1) of the max and mean resultant across trials
#   agreement_limits.csv  table D.2: largest slope of approaches 3-5, LIMIT / a_max
#   agreement.md       the three tables (printed by `all`)
#
# Approach inputs (thesis 4.3.4):
#   1  ExternalLoads: half the box weight on each hand, merged with the plates
#   2  the model with half the box mass in each hand; plates only
#   3  the half boxes welded to the hands and to each other (WeldConstraint):
#      IK with box markers on model_ik.osim, SO on the closed chain
#   4  approach 3's IK; SO and JRA on the model without the WeldConstraint
#   5  the tracked box's handle forces, reversed on the hands, with the plates
#
# ID, SO and JRA run over the handling phase for every approach (the
# models of approaches 2 to 4 hold the box, so they only apply there), so
# the approaches are compared over the same frames, and all three low-pass
# the coordinates at LOWPASS: JRA's kinematics must be the ones SO balanced
# (msk-jra warns when they are not).
#
# Variables: TRIALS, APPROACHES, OUT, BIN, MODEL, BOX_MASS, LOWPASS,
# THRESHOLD, A5_FLAGS, WELD_FLAGS, REFERENCE, LIMIT_APPROACHES, LIMIT.

BIN ?= ../../target/release
FIXTURES ?= ../../fixtures
OUT ?= ../../out/ehfm
HERE := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))

TRIALS ?= stoop_slow stoop_natural stoop_fast squat_slow squat_natural squat_fast
APPROACHES ?= 1 2 3 4 5
MODEL ?= $(FIXTURES)/models/lifting_75kg.osim
BOX_MASS ?= 10
# Low-pass cutoff (Hz) of the coordinates in ID, SO and JRA alike.
LOWPASS ?= 6
THRESHOLD ?= 0.6
# Agreement: the trend lines' x approach (D-SI.7: 2, or the first approach
# run when 2 is not), the approaches of table D.2's largest slope (those of
# 3, 4 and 5 that run) and the safe limit (N). The agreement step needs two
# trials or more, the reference and one of 3-5: otherwise `all` skips it
# and says why (`make -C tools/ehfm all TRIALS=stoop_fast APPROACHES="1 3 5"`).
REFERENCE ?= $(if $(filter 2,$(APPROACHES)),2,$(firstword $(APPROACHES)))
LIMIT_APPROACHES ?= $(filter 3 4 5,$(APPROACHES))
LIMIT ?= 3400
# With 1 mm marker noise the interpolated box accelerations ask for box
# moments no grip within +-5 cm balances: GCV-smooth the box coordinates
# and allow +-10 cm vertically (as crates/ehfm/tests/residuals.rs).
A5_FLAGS ?= --gcv --grip 0.05 0.10 0.05
# Approaches 3 and 4: place the welds from the hand-to-box pose averaged over
# handling (the thesis uses t_1 alone; set WELD_FLAGS= for that). With one
# marker on each hand the base IK's hand pose at t_1 is a few degrees off,
# and the box welded there misses its markers by up to 18 mm later on.
WELD_FLAGS ?= --weld-average

IK := $(BIN)/msk-ik
EHFM := $(BIN)/msk-ehfm
ID := $(BIN)/msk-id
SO := $(BIN)/msk-so
JRA := $(BIN)/msk-jra
# The pipeline's six pelvis residual actuators (read, not copied).
RESIDUALS ?= $(HERE)../pipeline/residual_actuators.xml
JOINTS := L5_S1,L4_L5,L1_L2

markers = $(FIXTURES)/trials/$(1)_markers.trc
grf = $(FIXTURES)/trials/$(1)_grf.xml
# $(1) is "trial/aN".
trial_of = $(firstword $(subst /, ,$(1)))
appr_of = $(subst a,,$(lastword $(subst /, ,$(1))))
# The handling window "T0 T1" of a trial, from its phases file.
window = $(shell awk '$$1=="handling"{print $$2, $$3}' $(OUT)/$(call trial_of,$(1))_phases.txt)

# What each approach gives ID, SO and JRA.
prep_1 = external_loads.xml
prep_2 = model_so_handling.osim
prep_3 = model_so.osim
prep_4 = model_so.osim
prep_5 = external_loads.xml
prep = $(OUT)/$(1)/$(prep_$(call appr_of,$(1)))
model_of = $(if $(filter 1 5,$(call appr_of,$(1))),$(MODEL),$(call prep,$(1)))
loads_of = $(if $(filter 1 5,$(call appr_of,$(1))),$(call prep,$(1)),$(call grf,$(call trial_of,$(1))))
coords_of = $(if $(filter 3 4,$(call appr_of,$(1))),$(OUT)/$(call trial_of,$(1))/a3/ik.mot,$(OUT)/$(call trial_of,$(1))_ik.mot)

RUNS := $(foreach t,$(TRIALS),$(foreach a,$(APPROACHES),$(t)/a$(a)))

.PHONY: all ik prep id so jra compare agreement report clean
# Why the agreement step cannot run (empty: it runs).
NO_AGREEMENT = $(strip $(if $(word 2,$(TRIALS)),,one trial (the ICC needs two or more))\
  $(if $(filter $(REFERENCE),$(APPROACHES)),, reference approach $(REFERENCE) not in APPROACHES)\
  $(if $(LIMIT_APPROACHES),, none of approaches 3-5 in APPROACHES))
all: compare $(if $(NO_AGREEMENT),,agreement)
	@for t in $(TRIALS); do echo "== $$t"; cat $(OUT)/$${t}_compare.md; done
	@$(if $(NO_AGREEMENT),echo "== agreement skipped: $(NO_AGREEMENT)",echo "== agreement across $(TRIALS)"; cat $(OUT)/agreement.md)

ik: $(TRIALS:%=$(OUT)/%_ik.mot)
prep: $(foreach r,$(RUNS),$(call prep,$(r))) $(TRIALS:%=$(OUT)/%_phases.txt) \
  $(if $(filter 3 4,$(APPROACHES)),$(TRIALS:%=$(OUT)/%/a3/ik.mot) $(TRIALS:%=$(OUT)/%/a3/model_ik.osim))
id: $(RUNS:%=$(OUT)/%/id.sto)
so: $(RUNS:%=$(OUT)/%/so/so_StaticOptimization_force.sto)
jra: $(RUNS:%=$(OUT)/%/jra.sto)
compare: $(TRIALS:%=$(OUT)/%_compare.csv)
agreement: $(OUT)/agreement.csv

# Every file is named by one of the targets above, so none is an
# intermediate: a deleted stage output is remade and nothing is removed.
.SECONDEXPANSION:

$(OUT):
	mkdir -p $@

# IK of the body markers (the base model has no box markers).
$(OUT)/%_ik.mot: $$(call markers,%) $(MODEL) | $(OUT)
	$(IK) --model $(MODEL) --markers $(call markers,$*) --out $@ 2>$(OUT)/$*_ik.log
	@tail -1 $(OUT)/$*_ik.log

# The motion cycle (thesis 6.3.4.1); every approach uses this one.
$(OUT)/%_phases.txt: $$(call markers,%) $(MODEL) | $(OUT)
	$(EHFM) cycle --model $(MODEL) --markers $(call markers,$*) --threshold $(THRESHOLD) \
	  --out $(OUT)/$* > $@.tmp && mv $@.tmp $@

EHFM_COMMON = --model $(MODEL) --markers $(call markers,$*) --box-mass $(BOX_MASS) \
  --threshold $(THRESHOLD) --out $(OUT)/$*/$(1)

$(OUT)/%/a1/external_loads.xml: $$(call markers,%) $$(call grf,%) $(MODEL)
	$(EHFM) approach1 $(call EHFM_COMMON,a1) --grf $(call grf,$*) > /dev/null

$(OUT)/%/a2/model_so_handling.osim: $$(call markers,%) $(MODEL)
	$(EHFM) approach2 $(call EHFM_COMMON,a2) > /dev/null

$(OUT)/%/a3/model_so.osim $(OUT)/%/a3/model_ik.osim &: $$(call markers,%) $(OUT)/%_ik.mot $(MODEL)
	$(EHFM) approach3 $(call EHFM_COMMON,a3) --coordinates $(OUT)/$*_ik.mot $(WELD_FLAGS) > /dev/null

$(OUT)/%/a4/model_so.osim: $$(call markers,%) $(OUT)/%_ik.mot $(MODEL)
	$(EHFM) approach4 $(call EHFM_COMMON,a4) --coordinates $(OUT)/$*_ik.mot $(WELD_FLAGS) > /dev/null

$(OUT)/%/a5/external_loads.xml: $$(call markers,%) $$(call grf,%) $(MODEL)
	$(EHFM) approach5 $(call EHFM_COMMON,a5) --grf $(call grf,$*) $(A5_FLAGS) > $(OUT)/$*/a5.log

# Approach 3 (and 4): IK with the box markers on the welded model, over
# the handling phase.
$(OUT)/%/a3/ik.mot: $(OUT)/%/a3/model_ik.osim $(OUT)/%_phases.txt
	$(IK) --model $< --markers $(call markers,$*) --time $(call window,$*/a3) \
	  --out $@ 2>$(OUT)/$*/a3/ik.log
	@tail -1 $(OUT)/$*/a3/ik.log

# Inverse dynamics with the pelvis residuals (thesis table 4.2).
$(OUT)/%/id.sto: $$(call prep,$$*) $$(call coords_of,$$*) $(OUT)/$$(call trial_of,$$*)_phases.txt
	$(ID) --model $(call model_of,$*) --coordinates $(call coords_of,$*) \
	  --external-loads $(call loads_of,$*) --exclude Muscles --lowpass $(LOWPASS) \
	  --time $(call window,$*) --out $@ --residuals $(OUT)/$*/residuals.sto 2> $(OUT)/$*/id.log

# Static optimization: muscles, the model's reserves, pelvis residuals.
$(OUT)/%/so/so_StaticOptimization_force.sto: $$(call prep,$$*) $$(call coords_of,$$*) $(OUT)/$$(call trial_of,$$*)_phases.txt $(RESIDUALS)
	$(SO) --model $(call model_of,$*) --coordinates $(call coords_of,$*) \
	  --external-loads $(call loads_of,$*) --actuators $(RESIDUALS) --lowpass $(LOWPASS) \
	  --time $(call window,$*) --prefix so --out-dir $(OUT)/$*/so > $(OUT)/$*/so.log

# Joint reactions on the lower vertebra of each level, in its frame.
$(OUT)/%/jra.sto: $(OUT)/%/so/so_StaticOptimization_force.sto $(RESIDUALS)
	$(JRA) --model $(call model_of,$*) --actuators $(RESIDUALS) --coordinates $(call coords_of,$*) --forces $< \
	  --external-loads $(call loads_of,$*) --joints $(JOINTS) --on child --in child \
	  --resultant --decompose L5_S1 --decompose L4_L5 --decompose L1_L2 \
	  --lowpass $(LOWPASS) --time $(call window,$*) --out $@ 2> $(OUT)/$*/jra.log

# The comparison of the approaches on one trial (last stage).
$(OUT)/%_compare.csv: $$(foreach a,$(APPROACHES),$(OUT)/$$*/a$$(a)/jra.sto $(OUT)/$$*/a$$(a)/id.sto) $(OUT)/%_phases.txt
	$(EHFM) compare --trial $* --dir $(OUT)/$* --approaches $(shell echo $(APPROACHES) | tr ' ' ,) \
	  --phases $(OUT)/$*_phases.txt --out $@ --markdown $(OUT)/$*_compare.md \
	  --curves $(OUT)/$*_compare_curves.csv --plot $(OUT)/$*_compare.svg

# The approaches across trials (after compare, from the same JRA files).
empty :=
comma := ,
commas = $(subst $(empty) $(empty),$(comma),$(strip $(1)))
$(OUT)/agreement.csv: $(foreach t,$(TRIALS),$(foreach a,$(APPROACHES),$(OUT)/$(t)/a$(a)/jra.sto)) $(TRIALS:%=$(OUT)/%_compare.csv)
	$(EHFM) agreement --trials $(call commas,$(TRIALS)) --dir $(OUT) \
	  --approaches $(call commas,$(APPROACHES)) --reference-approach $(REFERENCE) \
	  --limit-approaches $(call commas,$(LIMIT_APPROACHES)) --limit $(LIMIT) --out $@ --icc $(OUT)/agreement_icc.csv --limits $(OUT)/agreement_limits.csv \
	  --markdown $(OUT)/agreement.md > /dev/null

# The comparison as one HTML page (tables 4.1, 4.2, figure 4.5, agreement).
VIEW := $(BIN)/msk-view
report: $(OUT)/report.html
$(OUT)/report.html: $(OUT)/agreement.csv $(TRIALS:%=$(OUT)/%_compare.csv)
	$(VIEW) report --comparison $(OUT) --out $@

clean:
	rm -rf $(OUT)

# ---------------------------------------------------------------- RRA=1 (issue 22)
# Residual reduction between IK and ID/SO/JRA for approach 1 (the base
# model with the hand loads as external forces): msk-rra tracks the trial's
# IK with approach 1's loads and the pipeline's RRA actuators and tasks
# (tools/pipeline/rra_*.xml, read in place), and approach 1's ID, SO and
# JRA read its kinematics and adjusted model. The other approaches change
# the model or the loads RRA balanced, and keep IK's coordinates.
RRA ?=
RRA_BIN ?= $(BIN)/msk-rra
RRA_ACTUATORS ?= $(HERE)../pipeline/rra_actuators.xml
RRA_TASKS ?= $(HERE)../pipeline/rra_tasks.xml
RRA_BODY ?= thorax
RRA_WINDOW ?= 0.0005
trial_span = 0 $(shell sed -n 's/.*"duration_s": *\([0-9.]*\).*/\1/p' $(FIXTURES)/trials/$(1)_events.json)

.PHONY: rra
rra: $(TRIALS:%=$(OUT)/%/rra/rra_Kinematics_q.sto)

$(OUT)/%/rra/rra_Kinematics_q.sto $(OUT)/%/rra/rra_adjusted.osim &: $(OUT)/%_ik.mot $(OUT)/%/a1/external_loads.xml $(MODEL) $(RRA_ACTUATORS) $(RRA_TASKS)
	$(RRA_BIN) --model $(MODEL) --actuators $(RRA_ACTUATORS) --replace-force-set \
	  --kinematics $< --tasks $(RRA_TASKS) --external-loads $(OUT)/$*/a1/external_loads.xml \
	  --lowpass $(LOWPASS) --time $(call trial_span,$*) --window $(RRA_WINDOW) \
	  --adjust-com-body $(RRA_BODY) --results $(OUT)/$*/rra --name rra \
	  --output-model $(OUT)/$*/rra/rra_adjusted.osim > $(OUT)/$*/rra.log

ifeq ($(RRA),1)
model_of = $(if $(filter 1,$(call appr_of,$(1))),$(OUT)/$(call trial_of,$(1))/rra/rra_adjusted.osim,$(if $(filter 5,$(call appr_of,$(1))),$(MODEL),$(call prep,$(1))))
coords_of = $(if $(filter 1,$(call appr_of,$(1))),$(OUT)/$(call trial_of,$(1))/rra/rra_Kinematics_q.sto,$(if $(filter 3 4,$(call appr_of,$(1))),$(OUT)/$(call trial_of,$(1))/a3/ik.mot,$(OUT)/$(call trial_of,$(1))_ik.mot))
endif
