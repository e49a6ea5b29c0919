#!/usr/bin/env bash
# Installs what is missing, configures and builds vlp.
#   scripts/build.sh [BUILD_DIR] [extra cmake args...]
# Used by scripts/demo.sh and scripts/test.sh; safe to run repeatedly.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${1:-"$root/build"}
shift || true

"$root/deploy/install-deps.sh"
cmake -G Ninja -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
# Two cores and heavy headers (Eigen, Asio, protobuf): -j2 keeps memory sane.
cmake --build "$build_dir" -j "$(nproc)"
