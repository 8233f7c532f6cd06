#!/usr/bin/env bash
# Sets up a fresh Debian machine, builds voxplore and runs the main job.
# Until the simulator lands, the main job is the map demo: a camera flies through a
# synthetic furnished room; the map, distance field, PLY clouds and timings come out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/apps/map_demo/voxplore-map-demo --out out/map_demo "$@"
