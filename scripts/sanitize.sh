#!/usr/bin/env bash
# Builds voxplore with AddressSanitizer + UndefinedBehaviorSanitizer into ./build-asan and runs
# the unit tests there (not the closed-loop flights, which the normal suite runs). CI runs it
# after the test suite.
#
#   scripts/sanitize.sh [asan]
#
# Any report fails the run: undefined behaviour stops the test (-fno-sanitize-recover), and
# so does a memory error or a leak.
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-asan}"
if [ "$kind" != asan ]; then
  echo "sanitize.sh: unknown sanitizer '$kind'; known: asan (AddressSanitizer + UndefinedBehaviorSanitizer)" >&2
  exit 2
fi
bash scripts/install-deps.sh
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j "$(nproc)"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The closed-loop flights of the suite (minutes each in a release build) stay out.
long='^ExplorationRun\.(EveryRoomOfATwoStoreyBuildingIsEnteredAndTheThesisPlannerStopsEarly|ShortDeterministicRunReplaysExploresTheRoomAndWritesItsOutputs)$'
ctest --test-dir build-asan -L unit -E "$long" --output-on-failure -j "$(nproc)"
