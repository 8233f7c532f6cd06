#!/usr/bin/env bash
# voxplore-sim's viewer against independent clients (npm, tests/interop/foxglove):
#  1. a run served live (--serve 0) and recorded (--record): @foxglove/ws-protocol's client
#     subscribes to every channel and decodes messages of each (strict schema checks);
#  2. at the same time a client that subscribes to everything and never reads: the run still
#     finishes, and what could not be sent to it is dropped and counted (viewer.json);
#  3. @mcap/core reads the recording, checks its CRCs and finds every channel with the message
#     counts the run reported;
#  4. a client sending garbage gets an error status and is disconnected.
#
#   sim_viewer_test.sh VOXPLORE_SIM NODE WORK_DIR
set -euo pipefail
sim="$1"
node="$2"
work="$3"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node_modules/@foxglove/ws-protocol" ] || [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "FAIL: the npm packages are missing in $here/node_modules: run scripts/install-deps.sh" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# Heavy depth traffic (a quarter of the pixels at 20 Hz: ~3.6 MB/s) so that the stalled client
# falls behind.
"$sim" --scene test_room --planner splat --seed 1 --time-budget 30 --no-plot --quiet --no-reconstruction \
  --serve 0 --serve-wait 60 --record --view-rate depth=20 --view-rate depth_decimation=2 \
  --out "$work/run" >"$work/sim.out" 2>"$work/sim.err" &
sim_pid=$!
pids+=("$sim_pid")
port=""
for _ in $(seq 1 600); do
  port="$(sed -n 's|^viewer: ws://127.0.0.1:\([0-9]*\) .*|\1|p' "$work/sim.out" | head -1)"
  [ -n "$port" ] && break
  if ! kill -0 "$sim_pid" 2>/dev/null; then cat "$work/sim.err" >&2; echo "FAIL: voxplore-sim ended before serving" >&2; exit 1; fi
  sleep 0.1
done
[ -n "$port" ] || { echo "FAIL: no 'viewer: ws://...' line from voxplore-sim" >&2; exit 1; }
url="ws://127.0.0.1:$port"
echo "serving on $url"

# The garbage client first (the run waits for a subscription, which it never makes).
"$node" "$here/ws_client.mjs" --url "$url" --garbage --timeout 20 >"$work/garbage.json"
echo "garbage: $(cat "$work/garbage.json")"

# The stalled client subscribes (and so starts the run), then the checking client.
"$node" "$here/stalled_client.mjs" --url "$url" --hold 300 >"$work/stalled.out" 2>&1 &
pids+=("$!")
for _ in $(seq 1 200); do grep -q subscribed "$work/stalled.out" && break; sleep 0.05; done
grep -q subscribed "$work/stalled.out" || { cat "$work/stalled.out" >&2; echo "FAIL: the stalled client did not subscribe" >&2; exit 1; }
"$node" "$here/ws_client.mjs" --url "$url" --strict --min-messages 1 --timeout 120 >"$work/client.json" || {
  cat "$work/client.json" >&2
  echo "FAIL: the Foxglove client did not receive and decode every channel" >&2
  exit 1
}

wait "$sim_pid" || { cat "$work/sim.err" >&2; echo "FAIL: voxplore-sim exited with $?" >&2; exit 1; }
"$node" "$here/mcap_check.mjs" --strict "$work/run/run.mcap" >"$work/mcap.json" || {
  cat "$work/mcap.json" >&2
  echo "FAIL: @mcap/core does not read the recording" >&2
  exit 1
}

python3 - "$work" <<'PY'
import json, sys, os
work = sys.argv[1]
viewer = json.load(open(os.path.join(work, "run", "viewer.json")))
client = json.loads(open(os.path.join(work, "client.json")).read().splitlines()[-1])
mcap = json.loads(open(os.path.join(work, "mcap.json")).read().splitlines()[-1])
garbage = json.loads(open(os.path.join(work, "garbage.json")).read().splitlines()[-1])
ok = True
def check(cond, what):
    global ok
    print(("ok   " if cond else "FAIL ") + what)
    ok &= bool(cond)
topics = [c["topic"] for c in viewer["channels"]]
check(sorted(topics) == sorted(c["topic"] for c in client["channels"]), "the client was advertised every channel: " + ", ".join(topics))
for c in client["channels"]:
    check(c["messages"] >= 1 and c["invalid"] == 0, f"client: {c['topic']} {c['messages']} valid messages ({c['schemaName']})")
check(client["time_messages"] >= 1, f"client: {client['time_messages']} time messages")
built = {c["topic"]: c["messages"] for c in viewer["channels"]}
recorded = {c["topic"]: c["messages"] for c in mcap["channels"]}
check(built == recorded, f"the recording holds every message built: {recorded}")
check(mcap["message_count"] == sum(built.values()), f"{mcap['message_count']} messages in the MCAP statistics")
dropped = sum(c.get("dropped", 0) for c in viewer["channels"])
check(dropped > 0, f"{dropped} messages dropped for the client that never reads, and the run finished")
check(viewer["server"]["clients_accepted"] == 3, f"{viewer['server']['clients_accepted']} clients accepted (garbage, stalled, checking)")
check(viewer["server"]["clients_disconnected_for_input"] == 1, "the garbage client was disconnected")
check(garbage.get("closed") and any(s.get("level") == 2 for s in garbage.get("status", [])), "garbage: an error status, then closed")
summary = json.load(open(os.path.join(work, "run", "summary.json")))
check(summary["collisions"] == 0, "the run flew without collision")
sys.exit(0 if ok else 1)
PY
rm -f "$work/run/run.mcap"  # ~100 MB; kept only when a check failed
