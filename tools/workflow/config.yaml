# Settings of the lifting-trials workflow (tools/workflow/Snakefile).
# Override any of them with `--config key=value` (make workflow passes
# root, bin and out). Relative paths are relative to `root`, the repository.

# The samples table: one row per trial (see docs/workflow.md).
samples: tools/workflow/samples.tsv
# The msk-* release binaries.
bin: target/release

# The EHF&M approaches run on every trial (tools/ehfm/Makefile's APPROACHES).
approaches: [1, 2, 3, 4, 5]
# Low-pass cutoff (Hz) of the coordinates in ID, SO and JRA alike.
lowpass: 6
# Hand-acceleration threshold of the motion cycle (msk-ehfm cycle).
threshold: 0.6
# Approach 5: GCV-smoothed box coordinates, +-5 cm grips (+-10 cm vertically).
a5_flags: "--gcv --grip 0.05 0.10 0.05"
# Approaches 3 and 4: welds from the hand-to-box pose averaged over handling.
weld_flags: "--weld-average"
# Static optimization: msk-so, or msk-scso (stability-constrained SO).
so: msk-so
# More flags for it, e.g. --allow-infeasible (msk-scso finds the fixture
# trials' frames infeasible under its stability constraint and exits 1).
so_flags: ""
# The pelvis residual actuators ID, SO and JRA get.
residuals: tools/pipeline/residual_actuators.xml
# Joints of the JRA (each also decomposed into compression and shears).
joints: [L5_S1, L4_L5, L1_L2]
# msk-ehfm agreement: the trend lines' x approach and the safe limit (N).
reference: 2
limit: 3400
# Time normalization (msk-normalize timenorm, as tools/pipeline): the
# approaches normalized, the points over the handling cycle, the columns.
normalize_approaches: [1, 2, 3, 4, 5]
points: 101
curve_columns: [L5_S1_compression, L5_S1_shear_x, L5_S1_shear_z, L4_L5_compression, L4_L5_shear_x, L1_L2_compression, L1_L2_shear_x]
# The Monte Carlo uncertainty of each trial's loads (msk-uncertainty,
# docs/uncertainty.md): off by default; `--config uncertainty=true` (or
# WORKFLOW_CONFIG="uncertainty=true uncertainty_samples=60") adds one job per
# trial into uncertainty/. Samples: runs of the chain in all (500: under
# 5 minutes on 2 cores per trial); sources: all, or names separated by commas.
uncertainty: false
uncertainty_samples: 500
uncertainty_seed: 1
uncertainty_sources: all
uncertainty_threads: 2
