#!/bin/sh
# check-commands.sh BIN OUT: run the commands and variables the README,
# docs/*.md and the Makefile headers show, with the binaries of BIN (a
# folder: target/debug in `make test`, target/release by hand) into OUT
# (emptied first), and fail, naming the command, when one fails.
#
# The commands are the documented ones with the documented variables; what
# differs is only where they write (OUT instead of out/ or /tmp) and, to
# keep `make test` within minutes on debug binaries, short time windows on
# the dynamics stages (TIME / --time), which every command documents.
# Exit 0 when every command ran, 1 when one failed, 2 on usage errors.
set -u

if [ $# -ne 2 ] || [ ! -d "$1" ]; then
    echo "usage: $0 BIN OUT   (a folder of msk binaries, an output folder)" >&2
    exit 2
fi
BIN=$(cd "$1" && pwd)
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$2" && mkdir -p "$2" || exit 2
OUT=$(cd "$2" && pwd)
F=$ROOT/fixtures
M=$F/models/lifting_75kg.osim
T=$F/trials/stoop_natural
R=$ROOT/tools/pipeline/residual_actuators.xml
N=0

# run NAME COMMAND...: run it with its output in OUT/NAME.log; stop on failure.
run() {
    name=$1
    shift
    N=$((N + 1))
    start=$(date +%s)
    if ! "$@" >"$OUT/$name.log" 2>&1; then
        echo "FAILED ($name): $*" >&2
        tail -20 "$OUT/$name.log" >&2
        exit 1
    fi
    echo "ok $name ($(($(date +%s) - start)) s)"
}

# expect FILE...: the command said it writes these.
expect() {
    for f in "$@"; do
        [ -s "$f" ] || { echo "FAILED: $f was not written" >&2; exit 1; }
    done
}

W="--time 1.9 2.0"

# README, "Fidelity and speed": each binary's example (out/ is OUT).
run inspect "$BIN/msk-model" inspect "$M" --json
run ik "$BIN/msk-ik" --model "$M" --markers "${T}_markers.trc" --out "$OUT/stoop_natural_ik.mot" \
    --marker-errors "$OUT/ik_errors.sto" --time 1.8 2.1
expect "$OUT/stoop_natural_ik.mot" "$OUT/ik_errors.sto"
run muscle-analysis "$BIN/msk-model" muscle-analysis --model "$M" --coordinates "$OUT/stoop_natural_ik.mot" \
    --lowpass 6 --out-dir "$OUT/ma" $W
run filter-loads "$BIN/msk-filter-loads" --external-loads "${T}_grf.xml" --lowpass 6 --out "$OUT/grf_6hz.xml"
expect "$OUT/grf_6hz.xml"
run id "$BIN/msk-id" --model "$M" --coordinates "$OUT/stoop_natural_ik.mot" --external-loads "$OUT/grf_6hz.xml" \
    --exclude Muscles --lowpass 6 --out "$OUT/id.sto" --residuals "$OUT/residuals.sto" $W
expect "$OUT/id.sto" "$OUT/residuals.sto"
run so "$BIN/msk-so" --model "$M" --coordinates "$OUT/stoop_natural_ik.mot" --external-loads "$OUT/grf_6hz.xml" \
    --actuators "$R" --lowpass 6 --out-dir "$OUT/so" $W
expect "$OUT/so/lifting_75kg_StaticOptimization_force.sto" "$OUT/so/lifting_75kg_manifest.txt"
run scso "$BIN/msk-scso" --model "$M" --coordinates "$OUT/stoop_natural_ik.mot" --external-loads "$OUT/grf_6hz.xml" \
    --actuators "$R" --lowpass 6 --joints L5_S1,L4_L5 --axes x,z --out-dir "$OUT/scso" $W
run jra "$BIN/msk-jra" --model "$M" --coordinates "$OUT/stoop_natural_ik.mot" --external-loads "$OUT/grf_6hz.xml" \
    --forces "$OUT/so/lifting_75kg_StaticOptimization_force.sto" --actuators "$R" --lowpass 6 \
    --joints L5_S1 --decompose L5_S1:y --out "$OUT/jra.sto" $W
expect "$OUT/jra.sto"
run ehfm-help "$BIN/msk-ehfm" cycle --help
run cycle "$BIN/msk-ehfm" cycle --model "$M" --markers "${T}_markers.trc" --out "$OUT/cycle"
expect "$OUT/cycle/phases.txt"
run scale "$BIN/msk-scale" --model "$M" --mass 82 --out "$OUT/lifting_82kg.osim"
run normalize-help "$BIN/msk-normalize" timenorm --help
run view-help sh -c "'$BIN/msk-view' mcap --help && '$BIN/msk-view' report --help"

# tools/pipeline/Makefile's header: TIME, SO=msk-scso, APPROACH=1 to 5, TRIALS.
P="make -C $ROOT/tools/pipeline BIN=$BIN FIXTURES=$F OUT=$OUT/pipeline TRIALS=stoop_natural"
run pipeline-time $P TIME="1.9 2.3"
expect "$OUT/pipeline/stoop_natural_peaks.csv"
run pipeline-scso $P TIME="1.9 2.3" SO=msk-scso
expect "$OUT/pipeline/stoop_natural_jra_scso.sto" "$OUT/pipeline/stoop_natural_peaks_scso.csv"
run pipeline-approach1 $P TIME="1.9 2.3" APPROACH=1
for a in 2 3 4 5; do
    run pipeline-approach$a $P TIME="1.9 2.3" APPROACH=$a
    expect "$OUT/pipeline/stoop_natural_peaks_a$a.csv" "$OUT/pipeline/stoop_natural_jra_so_a$a.sto"
done

# docs/ehfm.md: one trial, three approaches (the agreement step skipped, said why).
run ehfm-one-trial make -C "$ROOT/tools/ehfm" all BIN="$BIN" FIXTURES="$F" OUT="$OUT/ehfm" \
    TRIALS=stoop_fast APPROACHES="1 3 5"
grep -q "agreement skipped: one trial" "$OUT/ehfm-one-trial.log" || {
    echo "FAILED: make -C tools/ehfm all TRIALS=stoop_fast did not say why agreement was skipped" >&2
    exit 1
}

# README: `make demo TRIAL=squat_fast` gives both halves of the demo that
# trial (checked on the commands make would run, without the release build;
# the dry run stops at the view, whose inputs a dry run does not make).
N=$((N + 1))
make -n -C "$ROOT" demo TRIAL=squat_fast OUT="$OUT/demo" >"$OUT/demo-trial.log" 2>&1
grep -q 'TRIALS="squat_fast"' "$OUT/demo-trial.log" && grep -q "TRIAL=squat_fast" "$OUT/demo-trial.log" || {
    echo "FAILED: make demo TRIAL=squat_fast does not pass the trial to both halves" >&2
    exit 1
}

echo "check-commands: $N documented commands ran"
