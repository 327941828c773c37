#!/usr/bin/env bash
# Peak resident memory of loading the 1M-face panels (the files tapeline_bench wrote), one process each.
set -euo pipefail
tapeline=$1; dir=$2
printf '%-28s %10s %12s\n' "file" "seconds" "peak RSS MB"
for f in "$dir"/panel_1m_bin.stl "$dir"/panel_1m_bin.ply; do
  [ -f "$f" ] || continue
  out=$( { /usr/bin/time -f '%e %M' "$tapeline" info --mesh "$f" >/dev/null; } 2>&1 | tail -n 1)
  set -- $out
  printf '%-28s %10s %12.1f\n' "$(basename "$f")" "$1" "$(echo "$2 / 1024" | bc -l)"
done
