#!/usr/bin/env bash
# Runs every libFuzzer target for a bounded time on a copy of its seed corpus.
# Usage: scripts/fuzz.sh BUILD_DIR SECONDS_PER_TARGET
set -euo pipefail
build=${1:?build dir}; seconds=${2:-60}
cd "$(dirname "$0")/.."
hid_seeds=$(mktemp -d)
# HID seeds: every real descriptor (mode 0, with a made-up report after it) and recording (mode 1).
if [ -d ../shared/data/hid ]; then
  i=0
  for f in ../shared/data/hid/descriptors/*/*.rdesc.bin; do
    { printf '\x00'; cat "$f"; head -c "$(stat -c %s "$f")" /dev/zero | tr '\0' '\252'; } > "$hid_seeds/d$i"; i=$((i+1))
  done
  for f in ../shared/data/hid/recordings/*.hid; do { printf '\x01'; head -c 20000 "$f"; } > "$hid_seeds/r$i"; i=$((i+1)); done
fi
declare -A corpus=([fuzz_mesh_load]=tests/fuzz/corpus/mesh [fuzz_hid]=$hid_seeds [fuzz_stroke_json]=tests/fuzz/corpus/strokes
  [fuzz_session]=tests/fuzz/corpus/session [fuzz_events]=tests/fuzz/corpus/events)
for target in "${!corpus[@]}"; do
  work=$(mktemp -d)
  cp -r "${corpus[$target]}/." "$work/"
  echo "fuzz: $target for ${seconds}s (seeds: ${corpus[$target]})"
  "$build/tests/fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -print_final_stats=1 "$work" 2>&1 | tail -n 12
  rm -rf "$work"
done
rm -rf "$hid_seeds"
