#!/usr/bin/env bash
# The clients' own code on every shipped example's Crazyflie exports: cflib from PyPI
# (pinned) packs the cflib files, numpy reads the Crazyswarm CSVs as Crazyswarm's loader
# does (check_exports.py). Offline but for the one pip install. Usage: run.sh <formshift binary>
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../../../.."
formshift="$1"
work=$(mktemp -d)
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install -q "cflib==0.1.34" numpy
folders=()
for reference in "$root"/crates/formshift-cli/tests/reference/*/; do
  name=$(basename "$reference")
  [ -f "$reference/plan.json" ] || continue
  scenario="$root/examples/$name.toml"
  [ -f "$scenario" ] || scenario="$root/examples/$name.json"
  out="$work/$name"
  mkdir -p "$out"
  cp "$reference/plan.json" "$out/plan.json"
  "$formshift" export "$out/plan.json" --format cflib --scenario "$scenario" --out "$out/cflib.json" > /dev/null
  "$formshift" export "$out/plan.json" --format crazyswarm --scenario "$scenario" --out "$out/crazyswarm" > /dev/null
  # The compressed format holds ±32.767 m: a plan beyond it is refused (exit 2), said.
  if ! "$formshift" export "$out/plan.json" --format cflib --compressed --scenario "$scenario" --out "$out/cflib-compressed.json" > /dev/null 2> "$out/compressed.err"; then
    grep -q "beyond the ±32.767 m the compressed format holds" "$out/compressed.err" || { cat "$out/compressed.err"; exit 1; }
    echo "$name: not in the compressed format's range, refused as it should be"
  fi
  folders+=("$out")
done
"$work/venv/bin/python" "$here/check_exports.py" "${folders[@]}"
rm -rf "$work"
