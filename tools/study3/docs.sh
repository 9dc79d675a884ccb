#!/usr/bin/env bash
# docs/study3.md from the workflow's report (make study3): OUT/report/study3.md
# with its discussion marker replaced by tools/study3/discussion.md (the
# differences from the thesis, how to run it, the measured throughput), and
# its figures copied to docs/study3/.
#
#   tools/study3/docs.sh OUT
set -euo pipefail
OUT=$1
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
REPORT=$OUT/report/study3.md
[ -s "$REPORT" ] || { echo "docs.sh: error: no $REPORT (run the workflow first)" >&2; exit 2; }
mkdir -p "$ROOT/docs/study3"
for f in "$OUT"/report/*.svg; do cp "$f" "$ROOT/docs/study3/$(basename "$f").tmp" && mv "$ROOT/docs/study3/$(basename "$f").tmp" "$ROOT/docs/study3/$(basename "$f")"; done
tmp=$(mktemp "$ROOT/docs/.study3.XXXXXX")
awk -v d="$ROOT/tools/study3/discussion.md" '
  /^<!-- discussion: tools\/study3\/discussion.md -->$/ { while ((getline l < d) > 0) print l; next }
  { print }' "$REPORT" > "$tmp"
chmod 644 "$tmp" && mv "$tmp" "$ROOT/docs/study3.md"
echo "docs.sh: wrote docs/study3.md and docs/study3/*.svg"
