#!/usr/bin/env bash
# Installs the Debian packages relnav needs (only those missing) and builds it.
#   scripts/setup.sh [BUILD_DIR] [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# libopenblas0-openmp: LibTorch's BLAS calls otherwise land in the reference
# libblas (measured: 6x slower training); the OpenMP build shares LibTorch's
# OpenMP runtime. libgloo-dev: the Gloo headers that LibTorch's c10d
# ProcessGroupGloo.hpp includes (libtorch-dev does not pull them in). python3:
# the bench/ scripts' result tables; pybind11-dev, python3-numpy: the Python
# package; python3-pytest, python3-torch: its tests and examples.
packages=(
  build-essential cmake pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev libgloo-dev libopenblas0-openmp libopencv-dev libcli11-dev nlohmann-json3-dev
  libgraphviz-dev graphviz fonts-dejavu-core gnuplot-nox
  libbullet-dev libosmesa6-dev libeigen3-dev libassimp-dev
  python3 python3-dev pybind11-dev python3-numpy python3-pytest python3-torch
)
# scripts/test.sh adds the packages only its tests use (RELNAV_EXTRA_PACKAGES).
read -r -a extra <<<"${RELNAV_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "[setup] installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir="${1:-build}"
shift || true
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
