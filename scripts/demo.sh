#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds the Release configuration and runs the main job on the
# bundled default data. Usage: bash scripts/demo.sh [extra tipgrasp demo options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release -j"$(nproc)" --target tipgrasp
./build/release/apps/tipgrasp demo "$@"
