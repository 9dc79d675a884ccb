# Settings of the study-3 workflow (tools/study3/Snakefile), in the
# conventions of tools/workflow/config.yaml: override any of them with
# `--config key=value` (make study3 passes root, bin, out and the cyclist
# model's path). Relative paths are relative to `root`, the repository.

# The msk-* release binaries.
bin: target/release
# The body masses (kg) every model is scaled to (msk-scale --mass).
masses: [50, 55, 60, 65, 70, 75, 80, 85, 90, 95, 100]
# The static trunk flexions (degrees, msk-model posture).
flexions: [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120]
# Gravity (m/s^2) turning masses into body weights (N) for the analysis.
gravity: 9.80665
# The pelvis residual actuators every SO and JRA gets (they carry the body
# weight: no ground reactions in these static tasks).
residuals: tools/pipeline/residual_actuators.xml
# The models: file, more actuator sets (reserves for coordinates no muscle
# crosses enough), and the JRA joints per lumbar level (joint, child body;
# the reactions act on and are expressed in the lower vertebra, the child).
models:
  lifting:
    file: fixtures/models/lifting_75kg.osim
    reserves: []
    levels:
      L1L2: [L1_L2, lumbar1]
      L2L3: [L2_L3, lumbar2]
      L3L4: [L3_L4, lumbar3]
      L4L5: [L4_L5, lumbar4]
      L5S1: [L5_S1, lumbar5]
  cyclist:
    # make study3 passes cyclist_file=$(SPINE_MODEL) (../shared/reference).
    file: ../shared/reference/spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim
    reserves: [tools/study3/cyclist_reserves.xml]
    levels:
      L1L2: [L1_L2_IVDjnt, lumbar1]
      L2L3: [L2_L3_IVDjnt, lumbar2]
      L3L4: [L3_L4_IVDjnt, lumbar3]
      L4L5: [L4_L5_IVDjnt, lumbar4]
      L5S1: [L5_S1_IVDjnt, lumbar5]
# The frame SO and JRA solve (the static motion's rows are identical; the
# quintic splines need 6 rows, msk-model posture writes 6, 0.01 s apart).
time: 0.02
