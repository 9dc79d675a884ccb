#!/bin/sh
# Times each pipeline stage the way a user would (wall clock of the release
# binary, start-up and file I/O included) on the demo trial and, when
# ../shared/reference is present, on OpenSim's reference cases, and prints
# a Markdown table of milliseconds per frame.
#   tools/bench/bench.sh [BIN] [WORKDIR]
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${1:-$ROOT/target/release}
W=${2:-$(mktemp -d)}
REF=${MSK_REFERENCE_DIR:-$ROOT/../shared/reference}
mkdir -p "$W"
now() { date +%s.%N; }
# Data rows of the .sto/.mot (after `endheader` and the column labels) or
# .trc (after its five header lines) a run wrote: the frames it computed.
frames() {
  case $1 in
    *.trc) awk 'NR>5&&NF{n++} END{print n+0}' "$1" ;;
    *) awk 'f&&NF{n++} /^endheader/{f=1;getline} END{print n+0}' "$1" ;;
  esac
}
row() { # case stage output command...: the frames are those `output` holds after the run
  c=$1; s=$2; out=$3; shift 3
  rm -f "$out"
  t0=$(now); "$@" > "$W/last.log" 2>&1 || { echo "| $c | $s | | failed (see $W/last.log) | |"; return 0; }
  t1=$(now)
  [ -s "$out" ] || { echo "| $c | $s | | no output $out | |"; return 0; }
  n=$(frames "$out")
  awk -v c="$c" -v s="$s" -v n="$n" -v a="$t0" -v b="$t1" \
    'BEGIN{printf "| %s | %s | %d | %.0f | %.3f |\n", c, s, n, (b-a)*1000, (b-a)*1000/n}'
}
echo "| case | stage | frames | total ms | ms/frame |"
echo "|---|---|---:|---:|---:|"
F=$ROOT/fixtures; M=$F/models/lifting_75kg.osim; T=stoop_natural
TR=$F/trials/${T}_markers.trc; O=$W/$T
row "lifting $T" IK "${O}_ik.mot" "$BIN/msk-ik" --model "$M" --markers "$TR" --out "${O}_ik.mot"
row "lifting $T" "plates low-pass" "${O}_grf_lowpass.mot" "$BIN/msk-filter-loads" --external-loads "$F/trials/${T}_grf.xml" --lowpass 6 --out "${O}_grf_lowpass.xml"
row "lifting $T" "EHF&M approach 1" "${O}_hands/external_loads.mot" "$BIN/msk-ehfm" approach1 --model "$M" --markers "$TR" --grf "${O}_grf_lowpass.xml" --out "${O}_hands"
L=${O}_hands/external_loads.xml
row "lifting $T" ID "${O}_id.sto" "$BIN/msk-id" --model "$M" --coordinates "${O}_ik.mot" --external-loads "$L" --exclude Muscles --lowpass 6 --out "${O}_id.sto" --residuals "${O}_res.sto"
row "lifting $T" SO "${O}_so/so_StaticOptimization_force.sto" "$BIN/msk-so" --model "$M" --coordinates "${O}_ik.mot" --external-loads "$L" --actuators "$ROOT/tools/pipeline/residual_actuators.xml" --lowpass 6 --time 0 5.8 --prefix so --out-dir "${O}_so"
row "lifting $T" JRA "${O}_jra.sto" "$BIN/msk-jra" --model "$M" --coordinates "${O}_ik.mot" --forces "${O}_so/so_StaticOptimization_force.sto" --external-loads "$L" --joints L5_S1,L4_L5,L1_L2 --on child --in child --decompose L5_S1 --lowpass 6 --time 0 5.8 --out "${O}_jra.sto"
row "lifting $T" "SCSO" "${O}_scso/scso_StaticOptimization_force.sto" "$BIN/msk-scso" --model "$M" --coordinates "${O}_ik.mot" --external-loads "$L" --actuators "$ROOT/tools/pipeline/residual_actuators.xml" --lowpass 6 --time 0 5.8 --joints L5_S1,L4_L5,L3_L4,L2_L3,L1_L2 --axes x,z --allow-infeasible --prefix scso --out-dir "${O}_scso"
if [ -d "$REF/opensim-models" ]; then
  for d in arm26 gait2354 gait2392_so_jra; do rm -rf "${W:?}/$d"; cp -r "$REF/opensim-models/$d" "$W/"; done
  A=$W/arm26
  row "arm26" IK "$A/arm26_InverseKinematics.mot" "$BIN/msk-ik" --setup "$A/arm26_Setup_InverseKinematics.xml"
  # ID and SO read the IK motion just written (the setups name it).
  row "arm26" ID "$A/FilteredResults/arm26_InverseDynamics.sto" "$BIN/msk-id" --setup "$A/arm26_Setup_InverseDynamics.xml"
  row "arm26" SO "$A/so/arm26_StaticOptimization_force.sto" "$BIN/msk-so" --setup "$A/arm26_Setup_StaticOptimization.xml" --out-dir "$A/so"
  G=$W/gait2354
  # IK rewrites the subject01_walk1_ik.mot the ID setup reads (as a user's chain does).
  row "gait2354 walk" IK "$G/subject01_walk1_ik.mot" "$BIN/msk-ik" --setup "$G/subject01_Setup_IK.xml"
  row "gait2354 walk" ID "$G/ResultsInverseDynamics/inverse_dynamics.sto" "$BIN/msk-id" --setup "$G/subject01_Setup_InverseDynamics.xml"
  S=$W/gait2392_so_jra
  # The JointReaction setup reads SO's forces from the setup's results folder.
  row "gait2392 walk" SO "$S/ResultsStaticOptimization/subject01_StaticOptimization_force.sto" "$BIN/msk-so" --setup "$S/setup_static_optimization.xml" --out-dir "$S/ResultsStaticOptimization"
  mkdir -p "$S/jra"
  row "gait2392 walk" JRA "$S/jra/subject01_JointReaction_ReactionLoads.sto" "$BIN/msk-jra" --setup "$S/setup_JointReaction.xml" --results-dir "$S/jra"
fi
