#!/usr/bin/env bash
# Checks of the lifting-trials workflow (make workflow-check):
#
#   1. tools/ehfm/Makefile (make -j2) and the workflow (-c2) write the same
#      bytes in every file the Makefile writes;
#   2. the workflow with -c1 writes the same bytes as with -c2, in every file;
#   3. resumable: after deleting one SO output, the dry run plans that SO job
#      and its dependants only, the rerun rewrites their files only (every
#      other file keeps its modification time) and the bytes are unchanged;
#   4. with --slurm, the workflow through SLURM (tools/slurm/start.sh, the
#      profile tools/workflow/profiles/slurm) writes the same bytes again.
#
# Outputs name their inputs by absolute path (SO headers' msk_coordinates_file,
# JRA and ID logs, ...), so every run writes into the same folder DIR/out,
# which is then moved aside (DIR/make, DIR/c2, DIR/c1, DIR/slurm): the files
# are compared as written, without rewriting any path. Throughput (jobs per
# minute) of each run goes to DIR/throughput.txt.
#
#   tools/workflow/check.sh BIN DIR [--slurm]
set -euo pipefail
export LC_ALL=C
BIN=$1
DIR=$2
SLURM=${3:-}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=$DIR/out
SMK=("$ROOT/target/workflow-venv/bin/snakemake" --snakefile "$ROOT/tools/workflow/Snakefile"
  --directory "$OUT" --config "bin=$BIN")
# The SO output deleted in check 3, and the jobs that must then rerun.
TRIAL=stoop_natural
APPROACH=3
DELETED=$TRIAL/a$APPROACH/so/so_StaticOptimization_force.sto
EXPECTED="agreement compare:$TRIAL jra:$TRIAL/$APPROACH normalize:$TRIAL/$APPROACH so:$TRIAL/$APPROACH"

fail() { echo "check.sh: FAIL: $*" >&2; exit 1; }
# DIR is emptied first: only a folder this script made (or a new one).
if [ -e "$DIR" ] && [ ! -e "$DIR/.workflow-check" ] && [ -n "$(ls -A "$DIR")" ]; then
  fail "$DIR is not empty and not a check.sh folder"
fi
rm -rf "$DIR" && mkdir -p "$DIR" && touch "$DIR/.workflow-check"
files() { (cd "$1" && find . -type f -not -path './.snakemake/*' | sort); }
# same A B LIST: every file of LIST identical in A and B.
same() {
  local n=0 f
  while read -r f; do cmp -s "$1/$f" "$2/$f" || { echo "  differs: $f"; n=$((n + 1)); }; done < "$3"
  [ "$n" -eq 0 ] || fail "$n files differ between $1 and $2"
  echo "  $(wc -l < "$3") files identical: $(basename "$1") = $(basename "$2")"
}
# run NAME LOG CMD...: time CMD, count the jobs its log finished.
run() {
  local name=$1 log=$2 t0 t1 jobs; shift 2
  t0=$(date +%s.%N)
  "$@" > "$log" 2>&1 || { tail -20 "$log"; fail "$name failed (log: $log)"; }
  t1=$(date +%s.%N)
  jobs=$(grep -c 'Finished jobid: .* (Rule: [a-z_0-9]*)' "$log" || true)
  jobs=$((jobs - $(grep -c 'Finished jobid: .* (Rule: all)' "$log" || true)))
  awk -v n="$name" -v j="$jobs" -v t0="$t0" -v t1="$t1" -v l="$(cut -d' ' -f1 /proc/loadavg)" \
    'BEGIN {s = t1 - t0; if (j) printf "%-24s %4d jobs %7.1f s %6.1f jobs/min (load %s)\n", n, j, s, j * 60 / s, l
            else printf "%-24s           %7.1f s (load %s)\n", n, s, l}' \
    | tee -a "$DIR/throughput.txt"
}

echo "1. tools/ehfm/Makefile (make -j2) and the workflow (-c2)"
[ -x "$BIN/msk-ehfm" ] || fail "no msk binaries in $BIN"
run "make -j2 (tools/ehfm)" "$DIR/make.log" make -j2 -C "$ROOT/tools/ehfm" all OUT="$OUT" BIN="$BIN" FIXTURES="$ROOT/fixtures"
mv "$OUT" "$DIR/make"
run "snakemake -c2" "$DIR/c2.log" "${SMK[@]}" -c2
files "$DIR/make" > "$DIR/make.files"
mv "$OUT" "$DIR/c2"
same "$DIR/make" "$DIR/c2" "$DIR/make.files"
files "$DIR/c2" > "$DIR/c2.files"
echo "  the workflow's own files (normalization): $(comm -13 "$DIR/make.files" "$DIR/c2.files" | wc -l)"

echo "2. the workflow with -c1"
run "snakemake -c1" "$DIR/c1.log" "${SMK[@]}" -c1
files "$OUT" | cmp -s - "$DIR/c2.files" || fail "-c1 and -c2 wrote different file lists"
same "$OUT" "$DIR/c2" "$DIR/c2.files"

echo "3. resume after deleting $DELETED"
find "$OUT" -type f -not -path '*/.snakemake/*' -printf '%P %T@\n' | sort > "$DIR/mtimes.before"
rm "$OUT/$DELETED"
"${SMK[@]}" -c2 -n > "$DIR/resume-dry.log" 2>&1
sed -n '/^Job stats:/,/^total/{p;/^total/q}' "$DIR/resume-dry.log" | sed 's/^/  /'
# The jobs a log plans or runs, as rule:trial/approach, sorted (`all` left out).
jobs_of() {
  awk 'function emit() { if (r != "" && r != "all") print (w == "" ? r : r ":" w); r = ""; w = "" }
       /^(local)?rule [a-z_0-9]+:$/ { emit(); r = $2; sub(":$", "", r) }
       /^    wildcards: / && r != "" { w = substr($0, index($0, ":") + 2); gsub(/trial=|a=/, "", w); gsub(", ", "/", w) }
       END { emit() }' "$1" | sort | tr '\n' ' ' | sed 's/ $//'
}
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
echo "$rewritten" | grep -v -E "^($TRIAL/a$APPROACH/|${TRIAL}_compare|agreement)" \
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
