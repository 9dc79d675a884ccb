#!/bin/sh
# check-identical.sh A B [ROOT_A ROOT_B]: compare two output trees file by
# file, byte for byte.
#
# Lists every file that differs, exists only in A or only in B, and exits 1
# if there is any; exits 0 when both trees hold the same files with the same
# bytes, 2 on usage errors. Used to show that a change which must not alter
# results (a restructuring) leaves `make demo`, `make pipeline` and
# `make -C tools/ehfm all` writing the same files.
#
# What is normalised before comparing (nothing else is):
# - the output root itself: a file that names its own output folder (a
#   setup file, a log line) is compared with A's and B's root paths
#   replaced by the placeholder OUT, since the two runs write to different
#   folders.
# - with ROOT_A and ROOT_B (the checkouts whose binaries and fixtures each
#   run used): those paths, which logs and `.sto` headers record (the
#   binary in a usage line, the model and trial files), are replaced by the
#   placeholder ROOT.
# - make's bookkeeping: the *.d dependency files and the .stamp files make
#   uses for ordering are not results and are skipped.
set -u

if { [ $# -ne 2 ] && [ $# -ne 4 ]; } || [ ! -d "$1" ] || [ ! -d "$2" ]; then
    echo "usage: $0 A B [ROOT_A ROOT_B]   (two output directories, two checkouts)" >&2
    exit 2
fi
a=$(cd "$1" && pwd)
b=$(cd "$2" && pwd)
ra=${3:-}
rb=${4:-}

list() {
    (cd "$1" && find . -type f ! -name '*.d' ! -name '.stamp*' | LC_ALL=C sort)
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
list "$a" >"$tmp/a"
list "$b" >"$tmp/b"

status=0
compared=0
for f in $(LC_ALL=C comm -23 "$tmp/a" "$tmp/b"); do
    echo "only in A: ${f#./}"
    status=1
done
for f in $(LC_ALL=C comm -13 "$tmp/a" "$tmp/b"); do
    echo "only in B: ${f#./}"
    status=1
done
for f in $(LC_ALL=C comm -12 "$tmp/a" "$tmp/b"); do
    compared=$((compared + 1))
    if cmp -s "$a/$f" "$b/$f"; then
        continue
    fi
    # Same bytes once each tree's own root path is replaced by OUT?
    if [ -n "$ra" ]; then
        sed -e "s#$a#OUT#g" -e "s#$ra#ROOT#g" "$a/$f" >"$tmp/fa" 2>/dev/null
        sed -e "s#$b#OUT#g" -e "s#$rb#ROOT#g" "$b/$f" >"$tmp/fb" 2>/dev/null
    else
        sed "s#$a#OUT#g" "$a/$f" >"$tmp/fa" 2>/dev/null
        sed "s#$b#OUT#g" "$b/$f" >"$tmp/fb" 2>/dev/null
    fi
    if cmp -s "$tmp/fa" "$tmp/fb"; then
        continue
    fi
    echo "differs: ${f#./}"
    status=1
done

if [ $status -eq 0 ]; then
    echo "identical: $compared files ($a vs $b)"
else
    echo "DIFFERENT ($compared files in both; $a vs $b)"
fi
exit $status
