#!/usr/bin/env bash
# Sets up a fresh Debian machine, builds voxplore and runs the main job: a simulated drone
# explores the default scene (the procedural FLYBO MAZE) with SplatPlanner; the score is
# printed and the outputs, volume.png included, go to out/maze-splat-s1/.
# Extra arguments go to voxplore-sim (e.g. --scene offices_a --seed 3 --time-budget 600).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/apps/sim/voxplore-sim "$@"
