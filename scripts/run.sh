#!/usr/bin/env bash
# The main job: build Tapeline and open the review app on the bundled default instrument panel.
# With a display this opens the app window (draw with the pen or the mouse; the session autosaves to
# out/session.json, the next start goes on from it, and after a crash the next start offers to recover it). Without one it replays the bundled Fig. 9 demo headless (strokes
# beside the hood's feature curves, a typed 15 mm offset, the loop closed, cut and moved out) and writes its
# screenshots and session to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build --target tapeline
mkdir -p out
panel=(--mesh assets/panel/panel.ply --curves assets/panel/ground_truth.json)
if [ -n "${DISPLAY:-}" ] && build/app/tapeline app --help >/dev/null 2>&1; then
  # The last session goes on where it ended; after a crash the app offers its autosave instead (a dialog).
  resume=()
  if [ -f out/session.json ] && [ ! -f out/session.json.open ]; then resume=(--session out/session.json); fi
  exec build/app/tapeline app "${panel[@]}" "${resume[@]}" --autosave out/session.json
fi
build/app/tapeline replay "${panel[@]}" --events tests/data/app/fig9_hood.jsonl --shots out/demo \
  --session-out out/demo/session.json
echo "No display: replayed the Fig. 9 demo headless; screenshots in $(pwd)/out/demo/ (fig9_*.png), session in $(pwd)/out/demo/session.json"
