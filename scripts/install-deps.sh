#!/usr/bin/env bash
# Installs exactly the Debian 12 packages Tapeline needs to build, test, fuzz and run.
# As root it runs apt-get; otherwise it prints the one command to run.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config            # toolchain
  clang libclang-rt-14-dev                                # libFuzzer targets
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools  # Vulkan, lavapipe, validation, shader compiler
  libglfw3-dev libimgui-dev fonts-dejavu-core             # window + UI (DejaVu Sans: the UI font)
  libssl-dev                                              # SHA-256 of the panel file in sessions (libcrypto)
  libglm-dev libeigen3-dev libopenmesh-dev                # geometry
  libstb-dev nlohmann-json3-dev libcli11-dev libexpected-dev  # PNG, JSON, CLI, result type
  libusb-1.0-0-dev                                        # pen input
  libgtest-dev libgmock-dev libbenchmark-dev              # tests, benchmarks
  xvfb xauth                                              # window tests without a display
  glmark2-data                                            # the Stanford bunny, a real scan for the tests
  libcgal-demo                                            # CGAL's data meshes (real CAD meshes) for the tests
  time bc                                                 # peak-memory figures in the benchmark
  clang-format universal-ctags                            # the style check (scripts/check_style.sh)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages; run as root:"
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}"
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
