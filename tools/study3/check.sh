#!/usr/bin/env bash
# Checks of the study-3 workflow (make study3-check; not part of make test):
#
#   1. the whole study with -c2, timed (jobs per minute);
#   2. with -c1: the same files, byte for byte;
#   3. resumable: after deleting one SO output, the dry run plans that SO
#      job and its dependants only (its JRA, the five collect, test and fit
#      jobs of its model, the report), the rerun rewrites their files only
#      (every other file keeps its modification time), bytes unchanged;
#   4. with --slurm, the study through SLURM (tools/slurm/start.sh, the
#      profile tools/workflow/profiles/slurm): the same bytes again, timed.
#
# Outputs name their inputs by absolute path (SO and JRA headers), so every
# run writes into the same folder DIR/out, then moved aside (DIR/c2, DIR/c1,
# DIR/slurm). Throughput of each run goes to DIR/throughput.txt.
#
#   tools/study3/check.sh BIN DIR CYCLIST_MODEL [--slurm]
set -euo pipefail
export LC_ALL=C
BIN=$1
DIR=$2
CYCLIST=$3
SLURM=${4:-}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=$DIR/out
SMK=("$ROOT/target/workflow-venv/bin/snakemake" --snakefile "$ROOT/tools/study3/Snakefile"
  --directory "$OUT" --config "bin=$BIN" "cyclist_file=$CYCLIST")
# The SO output deleted in check 3, and the jobs that must then rerun.
MODEL=cyclist MASS=75 FLEX=60
DELETED=$MODEL/m$MASS/f$FLEX/so/so_StaticOptimization_force.sto
EXPECTED="collect:$MODEL/L1L2 collect:$MODEL/L2L3 collect:$MODEL/L3L4 collect:$MODEL/L4L5 collect:$MODEL/L5S1"
EXPECTED="$EXPECTED fit:$MODEL/L1L2 fit:$MODEL/L2L3 fit:$MODEL/L3L4 fit:$MODEL/L4L5 fit:$MODEL/L5S1"
EXPECTED="$EXPECTED jra:$MODEL/$MASS/$FLEX report so:$MODEL/$MASS/$FLEX"
EXPECTED="$EXPECTED test:$MODEL/L1L2 test:$MODEL/L2L3 test:$MODEL/L3L4 test:$MODEL/L4L5 test:$MODEL/L5S1"

fail() { echo "check.sh: FAIL: $*" >&2; exit 1; }
if [ -e "$DIR" ] && [ ! -e "$DIR/.study3-check" ] && [ -n "$(ls -A "$DIR")" ]; then
  fail "$DIR is not empty and not a check.sh folder"
fi
rm -rf "$DIR" && mkdir -p "$DIR" && touch "$DIR/.study3-check"
files() { (cd "$1" && find . -type f -not -path './.snakemake/*' | sort); }
same() {
  local n=0 f
  while read -r f; do cmp -s "$1/$f" "$2/$f" || { echo "  differs: $f"; n=$((n + 1)); }; done < "$3"
  [ "$n" -eq 0 ] || fail "$n files differ between $1 and $2"
  echo "  $(wc -l < "$3") files identical: $(basename "$1") = $(basename "$2")"
}
run() {
  local name=$1 log=$2 t0 t1 jobs; shift 2
  t0=$(date +%s.%N)
  "$@" > "$log" 2>&1 || { tail -20 "$log"; fail "$name failed (log: $log)"; }
  t1=$(date +%s.%N)
  jobs=$(grep -c 'Finished jobid: .* (Rule: [a-z_0-9]*)' "$log" || true)
  jobs=$((jobs - $(grep -c 'Finished jobid: .* (Rule: all)' "$log" || true)))
  awk -v n="$name" -v j="$jobs" -v t0="$t0" -v t1="$t1" -v l="$(cut -d' ' -f1 /proc/loadavg)" \
    'BEGIN {s = t1 - t0; if (j) printf "%-24s %4d jobs %7.1f s %6.1f jobs/min %6.3f s/job (load %s)\n", n, j, s, j * 60 / s, s / j, l
            else printf "%-24s           %7.1f s (load %s)\n", n, s, l}' \
    | tee -a "$DIR/throughput.txt"
}
jobs_of() {
  awk 'function emit() { if (r != "" && r != "all") print (w == "" ? r : r ":" w); r = ""; w = "" }
       /^(local)?rule [a-z_0-9]+:$/ { emit(); r = $2; sub(":$", "", r) }
       /^    wildcards: / && r != "" { w = substr($0, index($0, ":") + 2); gsub(/[a-z]+=/, "", w); gsub(", ", "/", w) }
       END { emit() }' "$1" | sort | tr '\n' ' ' | sed 's/ $//'
}

[ -x "$BIN/msk-so" ] || fail "no msk binaries in $BIN"
[ -f "$CYCLIST" ] || fail "no cyclist model $CYCLIST"
echo "1. the study with -c2"
run "snakemake -c2" "$DIR/c2.log" "${SMK[@]}" -c2
files "$OUT" > "$DIR/c2.files"
mv "$OUT" "$DIR/c2"

echo "2. the study with -c1"
run "snakemake -c1" "$DIR/c1.log" "${SMK[@]}" -c1
files "$OUT" | cmp -s - "$DIR/c2.files" || fail "-c1 and -c2 wrote different file lists"
same "$OUT" "$DIR/c2" "$DIR/c2.files"

echo "3. resume after deleting $DELETED"
find "$OUT" -type f -not -path '*/.snakemake/*' -printf '%P %T@\n' | sort > "$DIR/mtimes.before"
rm "$OUT/$DELETED"
"${SMK[@]}" -c2 -n > "$DIR/resume-dry.log" 2>&1
sed -n '/^Job stats:/,/^total/{p;/^total/q}' "$DIR/resume-dry.log" | sed 's/^/  /'
planned=$(jobs_of "$DIR/resume-dry.log")
echo "  planned: $planned"
[ "$planned" = "$EXPECTED" ] || fail "the dry run plans '$planned', not '$EXPECTED'"
run "snakemake -c2 (resume)" "$DIR/resume.log" "${SMK[@]}" -c2
ran=$(jobs_of "$DIR/resume.log")
echo "  ran: $ran"
[ "$ran" = "$EXPECTED" ] || fail "the rerun ran '$ran', not '$EXPECTED'"
find "$OUT" -type f -not -path '*/.snakemake/*' -printf '%P %T@\n' | sort > "$DIR/mtimes.after"
rewritten=$(join "$DIR/mtimes.before" "$DIR/mtimes.after" | awk '$2 != $3 {print $1}' | sort)
echo "  rewritten ($(echo "$rewritten" | wc -l) files): $(echo "$rewritten" | tr '\n' ' ')"
[ -n "$rewritten" ] || fail "the rerun rewrote nothing"
echo "$rewritten" | grep -v -E "^($MODEL/m$MASS/f$FLEX/|$MODEL/tables/|report/)" \
  && fail "files outside the rerun jobs were rewritten"
same "$OUT" "$DIR/c2" "$DIR/c2.files"

if [ "$SLURM" = --slurm ]; then
  echo "4. through SLURM (profile tools/workflow/profiles/slurm)"
  mv "$OUT" "$DIR/c1"
  "$ROOT/tools/slurm/start.sh"
  run "snakemake SLURM" "$DIR/slurm.log" "${SMK[@]}" --profile "$ROOT/tools/workflow/profiles/slurm"
  files "$OUT" | cmp -s - "$DIR/c2.files" || fail "SLURM and -c2 wrote different file lists"
  same "$OUT" "$DIR/c2" "$DIR/c2.files"
  mv "$OUT" "$DIR/slurm"
fi
echo "check.sh: all checks passed"
cat "$DIR/throughput.txt"
