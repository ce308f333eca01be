#!/usr/bin/env bash
# Regenerates the bundled simulated recordings in datasets/scenes/ (simulated Kinect v1, seeded: the same
# files every time). Usage: scripts/make-scenes.sh [path/to/tipgrasp]
set -euo pipefail
cd "$(dirname "$0")/.."
TG=${1:-build/release/apps/tipgrasp}
out=datasets/scenes
rm -rf "$out"/tabletop_*
"$TG" simulate-scene --objects rivella,box,ball --seed 11 --azimuths -2.0,-1.2 --out "$out/tabletop_a" > /dev/null
"$TG" simulate-scene --objects cheezit,jug,glue,crayola --seed 12 --azimuths -1.8,-1.0 --out "$out/tabletop_b" > /dev/null
# The pen is not in the recognizer's default library: it comes out "unknown" and is planned on as a cloud.
"$TG" simulate-scene --objects toblerone,box,pen --seed 13 --azimuths -1.57 --out "$out/tabletop_c" > /dev/null
du -sh "$out"/tabletop_*
