#!/usr/bin/env bash
# Installs every Debian 12 package tipgrasp needs. Idempotent; apt-get only; needs root (or sudo).
# Package choices and their reasons: see README.md "Dependencies".
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev liburdfdom-dev libfcl-dev liboctomap-dev libqhull-dev libnanoflann-dev
  libassimp-dev libpcl-dev libopencv-dev libsqlite3-dev libceres-dev libtbb-dev
  # Perception's optional sources (both on by default): ROS bags (rosbag_storage, sensor_msgs) and OpenNI2.
  librosbag-storage-dev libsensor-msgs-dev libopenni2-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  # Tests only: forward kinematics against a second implementation (Orocos KDL via kdl_parser).
  liborocos-kdl-dev libkdl-parser-dev
  # Simulated execution (robot_io): MuJoCo 2.2.2. KUKA RSI's XML packets: tinyxml2 (urdfdom's parser too).
  libmujoco-dev libtinyxml2-dev
  # The grasp service (tipgrasp serve): HTTP/1.1 with cpp-httplib.
  libcpp-httplib-dev
  # The sanitizer build and its libFuzzer targets (CMakePresets.json "asan", fuzz/).
  clang-14 libclang-rt-14-dev
  # Reference values (Debian's own Python, /usr/bin/python3); scikit-learn for bench/compare_sklearn.py.
  python3-numpy python3-scipy python3-sklearn
)

# Strip comments from the list above.
pkgs=()
for p in "${PACKAGES[@]}"; do [[ "$p" == \#* ]] || pkgs+=("$p"); done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-debian: all ${#pkgs[@]} packages already installed"
  exit 0
fi

echo "setup-debian: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup-debian: done"
