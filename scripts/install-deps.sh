#!/usr/bin/env bash
# Installs every Debian (bookworm) package voxplore builds, tests and benchmarks with.
# Idempotent: packages already present are left alone; safe to run again at any time.
#
#   scripts/install-deps.sh         what the build, the tests and the benchmarks need
#   scripts/install-deps.sh fuzz    the same plus clang and libFuzzer (scripts/fuzz.sh)
#
# The interoperability tests' npm packages (exact versions in their package-lock.json) go into
# project-local folders: tests/interop/mavlink/node_modules (node-mavlink) and
# tests/interop/foxglove/node_modules (@foxglove/ws-protocol, ws, @mcap/core); the report's
# browser test drives Debian's chromium with tests/report/node_modules (playwright-core).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config
  # core maths and mapping
  libeigen3-dev liboctomap-dev
  # planning, optimisation
  libompl-dev libnlopt-cxx-dev libceres-dev
  # simulator: dynamics, ray casting, meshes, images
  libode-dev libembree-dev libassimp-dev libopencv-dev
  # onboard messaging (lcm-gen lives in liblcm-bin; lcm.pc requires glib-2.0)
  liblcm-dev liblcm-bin libglib2.0-dev
  # configuration, command line, logging, utilities
  libyaml-cpp-dev libcli11-dev libspdlog-dev libabsl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # plots written by the simulator
  python3 python3-matplotlib python3-numpy
  # watching a run: the Foxglove WebSocket server (header-only), JSON, MCAP chunk compression
  libwebsocketpp-dev libasio-dev nlohmann-json3-dev libzstd-dev
  # interoperability tests against independent implementations from the npm registry
  nodejs
  # the report's browser test (tests/report: headless, driven by playwright-core)
  chromium
  # the campaign's test on a real single-node Slurm cluster (scripts/local-slurm.sh)
  slurm-wlm munge
)

case "${1:-}" in
  "") ;;
  fuzz) packages+=(clang-14 libfuzzer-14-dev libclang-rt-14-dev) ;;
  *) echo "install-deps: unknown group '$1'; known: fuzz" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "install-deps: done"
fi

# npm comes with Node.js from some distributions and separately from Debian's.
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -qq --no-install-recommends npm
fi

# The npm packages, when their lock file changed since the last install (a copy of it marks it).
root="$(cd "$(dirname "$0")/.." && pwd)"
for dir in "$root/tests/interop/mavlink" "$root/tests/interop/foxglove" "$root/tests/report"; do
  stamp="$dir/node_modules/.voxplore-installed-lock.json"
  if [ -f "$stamp" ] && cmp -s "$dir/package-lock.json" "$stamp"; then
    echo "install-deps: npm packages of ${dir#$root/} already installed"
    continue
  fi
  echo "install-deps: npm ci in ${dir#$root/}"
  (cd "$dir" && npm ci --no-audit --no-fund --omit=peer --loglevel=error)
  cp "$dir/package-lock.json" "$stamp"
done
