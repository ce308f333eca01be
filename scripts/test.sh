#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds the Release configuration (warnings as errors) and runs
# every test. Usage: bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release -j"$(nproc)"
ctest --preset release -j"$(nproc)"
