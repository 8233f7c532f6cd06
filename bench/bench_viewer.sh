#!/usr/bin/env bash
# The viewer's cost, side by side on one machine: the same deterministic run (the flights are
# identical, only the viewer differs) three times —
#   none      no viewer
#   served    --serve with a client reading every channel, and --record (MCAP)
#   stalled   --serve with a client that subscribes to everything and never reads
# and per run: wall time and real-time factor (and the ratio to "none"), the viewer's time
# building messages and its server thread's CPU time as a share of the wall time, the bytes
# per second of every channel at the default rates, what the reading client received, what
# was dropped for the stalled one, and the MCAP file's size.
#
#   bench/bench_viewer.sh [--scene maze] [--budget 900] [--planner splat] [--out DIR]
#
# Needs the build (build/apps/sim/voxplore-sim) and the npm packages of tests/interop/foxglove
# (scripts/install-deps.sh). About three MAZE runs' time.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=maze; budget=900; planner=splat; out=out/bench_viewer
while [ $# -gt 0 ]; do
  case "$1" in
    --scene) scene="$2"; shift 2 ;;
    --budget) budget="$2"; shift 2 ;;
    --planner) planner="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "bench_viewer: unknown argument $1" >&2; exit 2 ;;
  esac
done
sim=build/apps/sim/voxplore-sim
interop=tests/interop/foxglove
[ -x "$sim" ] || { echo "bench_viewer: build first (scripts/build.sh)" >&2; exit 2; }
[ -d "$interop/node_modules/ws" ] || { echo "bench_viewer: run scripts/install-deps.sh (npm packages)" >&2; exit 2; }
rm -rf "$out"; mkdir -p "$out"
common=(--scene "$scene" --planner "$planner" --seed 1 --time-budget "$budget" --deterministic --no-reconstruction --no-plot --quiet)
echo "CPU: $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(nproc) cores"

"$sim" "${common[@]}" --out "$out/none" > "$out/none.log"

serve_with() {  # name, client script, extra args...
  local name=$1 client=$2; shift 2
  "$sim" "${common[@]}" --serve 0 --serve-wait 60 "$@" --out "$out/$name" > "$out/$name.log" 2>&1 &
  local pid=$! port=""
  for _ in $(seq 1 1200); do
    port=$(sed -n 's|^viewer: ws://127.0.0.1:\([0-9]*\) .*|\1|p' "$out/$name.log" | head -1)
    [ -n "$port" ] && break
    sleep 0.1
  done
  [ -n "$port" ] || { echo "bench_viewer: $name: no port" >&2; kill $pid; exit 1; }
  node "$interop/$client" --url "ws://127.0.0.1:$port" --hold 36000 > "$out/$name.client.json" 2> "$out/$name.client.err" &
  local cpid=$!
  wait $pid
  kill $cpid 2>/dev/null || true
  wait $cpid 2>/dev/null || true
}
serve_with served reading_client.mjs --record
serve_with stalled stalled_client.mjs

python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
def summary(n):
    s = json.load(open(os.path.join(out, n, "summary.json")))
    s.update(json.load(open(os.path.join(out, n, "timing.json"))))  # wall time, RTF (deterministic runs keep them out of summary.json)
    return s
def viewer(n): return json.load(open(os.path.join(out, n, "viewer.json")))
base = summary("none")
print(f"run: {base['scene']} {base['planner']} seed 1, {base['sim_duration_s']:.0f} s simulated, deterministic, no reconstruction")
print("| run | wall s | RTF | RTF / none | view busy % of wall | server thread CPU % of wall | sent MB | dropped |")
print("|---|---|---|---|---|---|---|---|")
for n in ("none", "served", "stalled"):
    s = summary(n)
    row = f"| {n} | {s['wall_time_s']:.1f} | {s['real_time_factor']:.2f} | {s['real_time_factor'] / base['real_time_factor']:.3f} "
    if n == "none":
        row += "| – | – | – | – |"
    else:
        v = viewer(n)
        sent = sum(c.get("sent_bytes", 0) for c in v["channels"]) / 1e6
        dropped = sum(c.get("dropped", 0) for c in v["channels"])
        row += (f"| {100 * v['view_busy_s'] / s['wall_time_s']:.1f} | {100 * v['server']['io_thread_cpu_s'] / s['wall_time_s']:.1f} "
                f"| {sent:.1f} | {dropped} |")
    print(row)
v = viewer("served")
print()
print("| channel | messages | kB/s of simulated time | MB in all |")
print("|---|---|---|---|")
total = 0
for c in v["channels"]:
    total += c["bytes"]
    print(f"| {c['topic']} | {c['messages']} | {c['bytes_per_s'] / 1e3:.1f} | {c['bytes'] / 1e6:.1f} |")
print(f"| all | {sum(c['messages'] for c in v['channels'])} | {total / v['duration_s'] / 1e3:.1f} | {total / 1e6:.1f} |")
rec = v["recording"]
print(f"\nMCAP: {rec['bytes'] / 1e6:.1f} MB, {rec['messages']} messages in {rec['chunks']} chunks ({rec['path']})")
client = json.loads(open(os.path.join(out, "served.client.json")).read().splitlines()[-1])["channels"]
got = sum(c["messages"] for c in client.values())
print(f"reading client: {got} messages, {sum(c['bytes'] for c in client.values()) / 1e6:.1f} MB received")
PY
