#!/usr/bin/env bash
# Builds and runs every test: the style check, a -Werror release build, an ASan+UBSan build, and a bounded
# libFuzzer run.
# Usage: scripts/test.sh            (the README's test command; CI runs exactly this)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)

bash scripts/check_style.sh

echo "== release build (-Werror) =="
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTAPELINE_WERROR=ON
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$jobs"

echo "== AddressSanitizer + UBSan build =="
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DTAPELINE_WERROR=ON -DTAPELINE_SANITIZE=ON -DTAPELINE_BENCH=OFF
cmake --build build-asan -j "$jobs"
ctest --test-dir build-asan --output-on-failure -j "$jobs"

echo "== libFuzzer (bounded run) =="
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTAPELINE_FUZZ=ON -DTAPELINE_TESTS=OFF -DTAPELINE_BENCH=OFF
cmake --build build-fuzz -j "$jobs" --target fuzz_targets
bash scripts/fuzz.sh build-fuzz "${TAPELINE_FUZZ_SECONDS:-60}"
