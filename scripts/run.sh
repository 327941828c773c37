#!/usr/bin/env bash
# The main job: build Tapeline and show the bundled default instrument panel.
# With a display this opens the app window; without one it renders the bundled demo to out/panel.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build --target tapeline
mkdir -p out
if [ -n "${DISPLAY:-}" ] && build/app/tapeline view --help >/dev/null 2>&1; then
  exec build/app/tapeline view --mesh assets/panel/panel.ply --curves assets/panel/ground_truth.json
fi
build/app/tapeline render --mesh assets/panel/panel.ply --curves assets/panel/ground_truth.json \
  --view orbit:-30,22 --size 1920x1080 --out out/panel.png
echo "No display: rendered the bundled demo panel to $(pwd)/out/panel.png"
