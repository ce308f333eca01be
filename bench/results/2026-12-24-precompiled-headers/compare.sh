#!/usr/bin/env bash
# Builds the given targets from scratch in Release (warnings as errors), without and then with precompiled
# headers (TIPGRASP_PCH), one after the other on the same machine, and prints each build's wall time and the
# compile time summed over its steps (from .ninja_log).
# Usage: bash compare.sh [targets...]   (default: test_grasping test_learning test_kinematics)
set -euo pipefail
cd "$(dirname "$0")/../../.."
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(test_grasping test_learning test_kinematics)
for pch in OFF ON; do
  d=$(mktemp -d)/build-pch-$pch
  cmake -S . -B "$d" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTIPGRASP_WERROR=ON -DTIPGRASP_PCH=$pch \
    -DTIPGRASP_BUILD_BENCH=OFF > "$d.configure.log"
  s=$(date +%s.%N)
  cmake --build "$d" -j"$(nproc)" --target "${targets[@]}" > "$d.build.log"
  e=$(date +%s.%N)
  echo "TIPGRASP_PCH=$pch: wall $(echo "$e - $s" | bc) s, summed $(awk 'NR>1{s+=($2-$1)} END{print s/1000}' "$d/.ninja_log") s ($d)"
done
