#!/usr/bin/env bash
# Runs every libFuzzer target for a bounded time on a copy of its seed corpus.
# Usage: scripts/fuzz.sh BUILD_DIR SECONDS_PER_TARGET
set -euo pipefail
build=${1:?build dir}; seconds=${2:-60}
cd "$(dirname "$0")/.."
declare -A corpus=([fuzz_mesh_load]=tests/fuzz/corpus/mesh)
for target in "${!corpus[@]}"; do
  work=$(mktemp -d)
  cp -r "${corpus[$target]}/." "$work/"
  echo "fuzz: $target for ${seconds}s (seeds: ${corpus[$target]})"
  "$build/tests/fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -print_final_stats=1 "$work" 2>&1 | tail -n 12
  rm -rf "$work"
done
