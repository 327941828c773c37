#!/usr/bin/env bash
# The main job: build Tapeline and open the review app on the bundled default instrument panel.
# With a display this opens the app window (draw with the pen or the mouse; the session autosaves to
# out/session.json and is recovered after a crash). Without one it replays the bundled Fig. 9 demo headless (strokes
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
  exec build/app/tapeline app "${panel[@]}" --autosave out/session.json --recover
fi
build/app/tapeline replay "${panel[@]}" --events tests/data/app/fig9_hood.jsonl --shots out/demo \
  --session-out out/demo/session.json
echo "No display: replayed the Fig. 9 demo headless; screenshots in $(pwd)/out/demo/ (fig9_*.png), session in $(pwd)/out/demo/session.json"
