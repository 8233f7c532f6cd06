#!/usr/bin/env bash
# Builds voxplore with sanitizers and runs the tests there.
#
#   scripts/sanitize.sh [asan]   AddressSanitizer + UndefinedBehaviorSanitizer into ./build-asan,
#                                the unit tests (not the closed-loop flights, which the normal
#                                suite runs). CI runs it after the test suite.
#   scripts/sanitize.sh tsan     ThreadSanitizer into ./build-tsan, the suites whose code runs
#                                threads (depth camera, noise bands, reconstruction, the
#                                planner's goal threads, the worker pool, the viewer's server), with
#                                scripts/tsan.supp for the uninstrumented libraries. Not in CI.
#
# Any report fails the run: undefined behaviour stops the test (-fno-sanitize-recover), and
# so does a memory error, a leak or a data race.
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-asan}"
if [ "$kind" != asan ] && [ "$kind" != tsan ]; then
  echo "sanitize.sh: unknown sanitizer '$kind'; known: asan (AddressSanitizer + UndefinedBehaviorSanitizer), tsan (ThreadSanitizer)" >&2
  exit 2
fi
if [ "$kind" = tsan ]; then
  bash scripts/install-deps.sh
  suites=(test_core_helpers test_depth_camera test_sensor_noise test_reconstruction test_splat_planner test_foxglove_server)
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DVOXPLORE_BUILD_BENCH=OFF -DVOXPLORE_BUILD_APPS=OFF >/dev/null
  cmake --build build-tsan -j "$(nproc)" --target "${suites[@]}"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
  for t in "${suites[@]}"; do
    echo "sanitize.sh tsan: $t"
    "build-tsan/tests/$t" --gtest_brief=1
  done
  echo "sanitize.sh tsan: ${#suites[@]} suites, no data race"
  exit 0
fi
bash scripts/install-deps.sh
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# The benchmarks and the real-time end-to-end flights (label e2e) are not run here: not built.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$flags" -DVOXPLORE_BUILD_BENCH=OFF \
  -DVOXPLORE_BUILD_E2E_TESTS=OFF \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j "$(nproc)"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The closed-loop flights of the suite (a minute or more each here, under the sanitizers) stay out:
# the normal suite flies them; the planners' code they run is covered here by their unit suites.
long='^ExplorationRun\.(EveryRoomOfATwoStoreyBuildingIsEnteredAndTheThesisPlannerStopsEarly|ShortDeterministicRunReplaysExploresTheRoomAndWritesItsOutputs|TheNmpcFliesTheRoomThroughTheAttitudeLoop|TheNmpcExploresTheMazeWithoutCollision|ACameraMountedForwardAndTiltedDownStillExploresTheRoom|TheFullMissionTakesOffExploresReturnsAndLands|ClassicAndRapidExploreTheRoomWithoutCollision|EsmIppAndEsmReconExploreTheRoomWithoutCollision|NbvpAndAepExploreTheRoomWithoutCollision)$'
ctest --test-dir build-asan -L unit -E "$long" --output-on-failure -j "$(nproc)"
