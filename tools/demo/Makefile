# The demo: what the toolkit does today, on the project's own fixtures.
# Called by the top-level `make demo` with BIN (release binaries), FIXTURES
# and OUT set to absolute paths. Every target is a file with its inputs as
# prerequisites, so rerunning redoes only what changed and `make -j` runs
# independent stages in parallel.

BIN ?= ../../target/release
FIXTURES ?= ../../fixtures
OUT ?= ../../out

MODEL := $(FIXTURES)/models/lifter_75kg.osim
TRIAL := $(FIXTURES)/trials/stoop_10kg_natural
COORDS := $(TRIAL)_coordinates.mot

.PHONY: all
all: $(OUT)/model_summary.txt $(OUT)/model_summary.json \
     $(OUT)/stoop_model_markers.trc $(OUT)/kinematics/demo_BodyKinematics_pos_global.sto \
     $(OUT)/kinematics/demo_PointKinematics_hand_r_pos.sto
	@echo "demo outputs in $(OUT):"
	@cd $(OUT) && find . -type f | sort | sed 's/^/  /'

$(OUT):
	mkdir -p $@

$(OUT)/model_summary.txt: $(MODEL) | $(OUT)
	$(BIN)/msk-model inspect $(MODEL) > $@.tmp && mv $@.tmp $@
	@head -2 $@

$(OUT)/model_summary.json: $(MODEL) | $(OUT)
	$(BIN)/msk-model inspect --json $(MODEL) > $@.tmp && mv $@.tmp $@

$(OUT)/stoop_model_markers.trc: $(MODEL) $(COORDS) | $(OUT)
	$(BIN)/msk-model markers --model $(MODEL) --coordinates $(COORDS) --out $@

$(OUT)/kinematics/demo_BodyKinematics_pos_global.sto: $(MODEL) $(COORDS) | $(OUT)
	$(BIN)/msk-model body-kinematics --model $(MODEL) --coordinates $(COORDS) \
	  --prefix demo --out-dir $(OUT)/kinematics

$(OUT)/kinematics/demo_PointKinematics_hand_r_pos.sto: $(MODEL) $(COORDS) | $(OUT)
	$(BIN)/msk-model point-kinematics --model $(MODEL) --coordinates $(COORDS) \
	  --body hand_r --point-name hand_r --prefix demo --out-dir $(OUT)/kinematics
