#!/usr/bin/env bash
# Decode an msk-view .mcap with the Python mcap package and Foxglove's
# schemas (tools/view/decode_mcap.py), in a venv under target/.
#   tools/view/decode.sh FILE.mcap [--expect-frames N]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
venv="$root/target/view-venv"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import mcap, foxglove, jsonschema" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q -r "$here/requirements.txt"
fi
exec "$venv/bin/python" "$here/decode_mcap.py" "$@"
