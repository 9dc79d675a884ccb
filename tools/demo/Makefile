# The demo: the stages that exist today, run on the project's own fixtures
# (a 75 kg lifting model and a natural-speed stoop lift of a 10 kg box).
# The top-level `make demo` calls this with BIN (release binaries), FIXTURES
# and OUT set to absolute paths. Every target is a file whose inputs are its
# prerequisites: rerunning redoes only what changed, and `make -j` runs
# independent stages in parallel. Swap a stage by overriding its variable,
# e.g. `make demo IK=/path/to/other-ik`.

BIN ?= ../../target/release
FIXTURES ?= ../../fixtures
OUT ?= ../../out

MSK_MODEL ?= $(BIN)/msk-model
IK ?= $(BIN)/msk-ik
ID ?= $(BIN)/msk-id
VIEW ?= $(BIN)/msk-view

# Low-pass cutoff (Hz) of the coordinates in every dynamics stage.
LOWPASS ?= 6

MODEL := $(FIXTURES)/models/lifting_75kg.osim
# Coordinates low-pass (Hz) before velocities and accelerations are taken,
# as for inverse dynamics.
LOWPASS ?= 6
TRIAL ?= stoop_natural
TRUTH := $(FIXTURES)/trials/$(TRIAL)_coordinates.mot
MARKERS := $(FIXTURES)/trials/$(TRIAL)_markers.trc
PLATES := $(FIXTURES)/trials/$(TRIAL)_grf.xml
PLATE_DATA := $(FIXTURES)/trials/$(TRIAL)_grf.mot

R := $(OUT)/$(TRIAL)
# The pipeline's folder (tools/pipeline: loads, SO, JRA), read by `view`.
PIPELINE ?= $(OUT)/pipeline
# An EHF&M folder (tools/ehfm) for the report's approaches section; empty: none.
EHFM_DIR ?=
# The report's uncertainty section: with UNCERTAINTY=1 (`make demo
# UNCERTAINTY=1`) the pipeline's own study, <trial>_uncertainty_* in
# PIPELINE, which the report reads by itself; UNCERTAINTY_DIR names another
# folder holding the trial's study (`make uncertainty`'s out/uncertainty).
UNCERTAINTY ?=
UNCERTAINTY_DIR ?=

.PHONY: all
all: $(OUT)/model_summary.txt $(OUT)/model_summary.json \
     $(R)_ik.mot $(R)_ik_marker_errors.sto $(R)_id.sto \
     $(R)_kinematics/demo_BodyKinematics_pos_global.sto \
     $(R)_kinematics/demo_PointKinematics_hand_r_pos.sto
	@echo "demo outputs in $(OUT):"
	@cd $(OUT) && find . -type f | sort | sed 's/^/  /'

$(OUT):
	mkdir -p $@

# What the model contains.
$(OUT)/model_summary.txt: $(MODEL) | $(OUT)
	$(MSK_MODEL) inspect $(MODEL) > $@.tmp && mv $@.tmp $@
	@head -2 $@

$(OUT)/model_summary.json: $(MODEL) | $(OUT)
	$(MSK_MODEL) inspect --json $(MODEL) > $@.tmp && mv $@.tmp $@

# Inverse kinematics: the noisy markers back to joint angles.
$(R)_ik.mot $(R)_ik_marker_errors.sto &: $(MODEL) $(MARKERS) | $(OUT)
	$(IK) --model $(MODEL) --markers $(MARKERS) --out $(R)_ik.mot \
	  --marker-errors $(R)_ik_marker_errors.sto

# Inverse dynamics with the force plates (the box is not modelled here, so
# the pelvis residuals carry its weight while it is held).
$(R)_id.sto: $(MODEL) $(R)_ik.mot $(PLATES) $(PLATE_DATA)
	$(ID) --model $(MODEL) --coordinates $(R)_ik.mot --external-loads $(PLATES) \
	  --exclude Muscles --lowpass $(LOWPASS) --out $@ --residuals $(R)_residuals.sto

# Kinematics of the recovered motion, as OpenSim's analyses write them
# (coordinates low-passed first: unfiltered IK coordinates give body
# accelerations of tens of m/s^2 that jump frame to frame).
$(R)_kinematics/demo_BodyKinematics_pos_global.sto: $(MODEL) $(R)_ik.mot
	$(MSK_MODEL) body-kinematics --model $(MODEL) --coordinates $(R)_ik.mot --lowpass $(LOWPASS) \
	  --prefix demo --out-dir $(R)_kinematics

$(R)_kinematics/demo_PointKinematics_hand_r_pos.sto: $(MODEL) $(R)_ik.mot
	$(MSK_MODEL) point-kinematics --model $(MODEL) --coordinates $(R)_ik.mot --lowpass $(LOWPASS) \
	  --body hand_r --point-name hand_r --prefix demo --out-dir $(R)_kinematics

# See the trial (run after tools/pipeline, which `make demo` does): the
# MCAP for Foxglove and the HTML report, from the pipeline's outputs.
P := $(PIPELINE)/$(TRIAL)
P_SO := $(P)_so/so_StaticOptimization
.PHONY: view
view: $(OUT)/trial.mcap $(OUT)/report.html
	@echo "see the trial:"
	@echo "  $(OUT)/trial.mcap   (open in Foxglove)"
	@echo "  $(OUT)/report.html"

$(OUT)/trial.mcap: $(MODEL) $(MARKERS) $(P)_ik.mot $(P)_id.sto $(P_SO)_force.sto $(P)_jra_so.sto
	$(VIEW) mcap --model $(MODEL) --coordinates $(P)_ik.mot --lowpass $(LOWPASS) \
	  --markers $(MARKERS) --external-loads $(P)_hands1/external_loads.xml \
	  --activations $(P_SO)_activation.sto --forces $(P_SO)_force.sto \
	  --id $(P)_id.sto --residuals $(P)_residuals.sto --jra $(P)_jra_so.sto --out $@ > /dev/null

$(OUT)/report.html: $(MODEL) $(MARKERS) $(P)_ik.mot $(P)_id.sto $(P_SO)_force.sto $(P)_jra_so.sto \
  $(if $(filter 1,$(UNCERTAINTY)),$(P)_uncertainty_summary.md) \
  $(if $(UNCERTAINTY_DIR),$(UNCERTAINTY_DIR)/$(TRIAL)_summary.md)
	$(VIEW) report --dir $(PIPELINE) --trial $(TRIAL) --model $(MODEL) --markers $(MARKERS) \
	  $(if $(EHFM_DIR),--ehfm $(EHFM_DIR)) $(if $(UNCERTAINTY_DIR),--uncertainty $(UNCERTAINTY_DIR)) \
	  --out $@ > /dev/null
