#!/usr/bin/env bash
# Check an msk-view report in a real browser and save a full-page screenshot.
#
#   tools/view/screenshot.sh out/report.html [docs/report.png]
#
# Headless Chromium (Debian package `chromium`) loads the page twice:
#  1. --dump-dom with --enable-logging=stderr: any console message at
#     level warning or error ("CONSOLE" lines), or a failed load, fails;
#     the rendered DOM must hold at least one <svg>, each with a <title>
#     and drawn content (a path, circle or rect beyond the background).
#  2. --screenshot at the page's full height (the height measured from
#     the dumped DOM's layout is not available headless, so the window is
#     sized from the number of figures and tables, then the PNG trimmed of
#     trailing white rows when ImageMagick is present).
# Exits non-zero on any failure; prints the PNG path last.
set -euo pipefail
html=$(realpath "$1")
png=${2:-docs/report.png}
mkdir -p "$(dirname "$png")"
png=$(realpath -m "$png")
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "screenshot.sh: chromium not found (apt-get install -y chromium)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run
       --disable-extensions --user-data-dir="$tmp/profile" --enable-logging=stderr --v=0)

"$browser" "${flags[@]}" --dump-dom "file://$html" > "$tmp/dom.html" 2> "$tmp/console.log" || {
  echo "screenshot.sh: chromium failed to load $html" >&2; cat "$tmp/console.log" >&2; exit 1; }
if grep -E "CONSOLE|Uncaught|ERR_FILE_NOT_FOUND|net::ERR" "$tmp/console.log" >&2; then
  echo "screenshot.sh: console errors on $html" >&2; exit 1
fi
python3 - "$tmp/dom.html" <<'PY'
import re, sys
dom = open(sys.argv[1], encoding="utf-8").read()
svgs = re.findall(r"<svg\b.*?</svg>", dom, re.S)
if not svgs:
    sys.exit("screenshot.sh: no figure in the rendered page")
for k, s in enumerate(svgs):
    title = re.search(r"<title>(.*?)</title>", s, re.S)
    drawn = len(re.findall(r"<(path|circle|line)\b", s)) + max(0, len(re.findall(r"<rect\b", s)) - 1)
    if not title or not title.group(1).strip():
        sys.exit(f"screenshot.sh: figure {k} has no title")
    if drawn < 3 or not re.search(r'class="series"|class="cells"', s):
        sys.exit(f"screenshot.sh: figure {k} ({title.group(1)!r}) is empty")
print(f"{len(svgs)} figures, each with a title and drawn data")
PY
# Page height: figures are at most ~1000 px, tables ~22 px a row.
figures=$(grep -o "<svg" "$tmp/dom.html" | wc -l)
rows=$(grep -o "<tr" "$tmp/dom.html" | wc -l)
height=$(( 400 + figures * 520 + rows * 26 ))
"$browser" "${flags[@]}" --window-size=1100,"$height" --screenshot="$tmp/shot.png" "file://$html" 2> "$tmp/console2.log" >/dev/null
if grep -E "CONSOLE|Uncaught|net::ERR" "$tmp/console2.log" >&2; then
  echo "screenshot.sh: console errors while taking the screenshot" >&2; exit 1
fi
if command -v convert >/dev/null && convert -version 2>/dev/null | grep -q ImageMagick; then
  convert "$tmp/shot.png" -background white -gravity north -trim +repage -bordercolor white -border 10 "$png"
else
  cp "$tmp/shot.png" "$png"
fi
echo "$png"
