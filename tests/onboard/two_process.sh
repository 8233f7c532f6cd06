#!/usr/bin/env bash
# The two binaries as on the drone: voxplore-sim --onboard --fc px4 flies the small room with
# voxplore-onboard in another process, sensors over UDP multicast on loopback and the flight
# controller an emulated PX4 on a pseudo-terminal (MAVLink v2 at 921600 baud, paced), which the
# unmodified onboard binary opens as its serial port. The onboard takes off, explores, returns
# and lands, recording its LCM traffic; the recorded log then replays twice to the same map.
# Its own multicast port (parallel runs do not mix); skips (77) and says why when this machine
# refuses multicast on loopback.
# The onboard serves its viewer (--serve 0): an independent Foxglove client (npm,
# tests/interop/foxglove) decodes its channels during the flight, and the replay records them
# to MCAP (--record-mcap), which @mcap/core reads with its CRCs.
# With "can" as a fourth argument the flight controller is an emulated ArduCopter at the other
# end of the DroneCAN serial tunnel on the simulator's fake CAN bus (link: can).
# usage: two_process.sh <voxplore-sim> <voxplore-onboard> <work dir> [can]
set -u
sim=$1; onboard=$2; work=$3; variant=${4:-serial}
interop="$(cd "$(dirname "$0")/../interop/foxglove" && pwd)"
node=$(command -v node || echo node)
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
port=$(( 20000 + ($$ % 20000) ))
url="udpm://239.255.76.67:$port?ttl=0&recv_buf_size=4194304"
export VOXPLORE_CACHE_DIR="$work/cache"

if [ "$variant" = can ]; then
  fc=(--fc ardupilot --fc-transport can --fc-device "$work/fc.can")
  fc_path="$work/fc.can"
else
  fc=(--fc px4 --fc-device "$work/fc.pty" --fc-baud 921600)
  fc_path="$work/fc.pty"
fi
"$sim" --scene test_room "${fc[@]}" --write-onboard-config onboard.yaml > /dev/null || { echo "FAIL: writing the onboard config"; exit 1; }
"$onboard" --config onboard.yaml --lcm-url "$url" --record flight.lcmlog --out onboard_out --quiet --serve 0 > onboard.log 2>&1 &
onboard_pid=$!
viewer_port=""
for _ in $(seq 1 100); do
  viewer_port=$(sed -n 's|^viewer: ws://127.0.0.1:\([0-9]*\) .*|\1|p' onboard.log | head -1)
  [ -n "$viewer_port" ] && break
  sleep 0.05
done
if [ -n "$viewer_port" ]; then
  "$node" "$interop/ws_client.mjs" --url "ws://127.0.0.1:$viewer_port" --strict --timeout 120 \
    --expect /tf,/status,/map/occupied,/map/frontiers,/depth > viewer_client.json 2>&1 &
  viewer_pid=$!
fi
"$sim" --scene test_room --onboard "${fc[@]}" --lcm-url "$url" --time-budget 200 --no-reconstruction --no-plot --quiet --out sim_out > sim.log 2>&1
sim_rc=$?
wait $onboard_pid; onboard_rc=$?
viewer_rc=1
[ -n "${viewer_pid:-}" ] && { wait "$viewer_pid"; viewer_rc=$?; }
if grep -q "cannot open the LCM provider" sim.log onboard.log; then
  echo "SKIP: this machine refuses UDP multicast on loopback ($(grep -h 'cannot open' sim.log onboard.log | head -1)); add a route: ip route add 239.0.0.0/8 dev lo"
  exit 77
fi
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }
check '[ $sim_rc -eq 0 ]' "voxplore-sim exited $sim_rc (sim.log: $(tail -3 sim.log))"
check '[ $onboard_rc -eq 0 ]' "voxplore-onboard exited $onboard_rc"
check 'grep -q "\"end_reason\": \"onboard landed: landed\"" sim_out/summary.json' "the flight did not end landed: $(grep end_reason sim_out/summary.json)"
check 'grep -q "\"collisions\": 0," sim_out/summary.json' "collision"
coverage=$(sed -n 's/.*"coverage": \([0-9.]*\).*/\1/p' sim_out/summary.json | head -1)
check 'awk -v c="$coverage" "BEGIN{exit !(c >= 0.90)}"' "coverage $coverage below 0.90"
check 'grep -q "\"final_state\": \"landed\"" onboard_out/summary.json' "the onboard did not end landed"
for s in takeoff init-spin explore return land landed; do
  check "grep -q \",$s,\" onboard_out/transitions.csv" "no transition to $s"
done
check '[ -s flight.lcmlog ]' "no LCM log recorded"
# The MAVLink link, both ends: no corrupted frame, no loss, every command answered.
check 'grep -q "flight controller: .* (0 bad checksums)" sim.log' "the emulated flight controller saw bad frames: $(grep 'flight controller' sim.log)"
check 'grep -q "\"mavlink\": {\"link_ok\": true" onboard_out/summary.json' "the link was down at the end: $(grep mavlink onboard_out/summary.json)"
for k in commands_denied commands_unanswered frames_lost bad_checksums; do  # (writes fail until the simulator has made the pty)
  check "grep -q '\"$k\": 0[,}]' onboard_out/summary.json" "mavlink $k not 0: $(grep mavlink onboard_out/summary.json)"
done
check '[ ! -e "$fc_path" ]' "the flight controller's port ($fc_path) was left behind"
if [ "$variant" = can ]; then
  check 'grep -q "\"link\": \"can\"\|\"can\": {" onboard_out/summary.json' "no CAN counters in the onboard summary"
  for k in bad_crc wrong_toggle wrong_transfer_id tunnel_ignored error_frames; do  # (writes are refused until the simulator hosts the bus)
    check "grep -q '\"$k\": 0[,}]' onboard_out/summary.json" "can $k not 0: $(grep '\"can\"' onboard_out/summary.json)"
  done
  echo "$(grep -o '"can": {[^}]*}' onboard_out/summary.json)"
fi
check '[ -n "$viewer_port" ]' "the onboard did not print its viewer's address ($(head -3 onboard.log))"
check '[ $viewer_rc -eq 0 ]' "the Foxglove client did not decode the onboard's channels: $(tail -c 600 viewer_client.json)"
"$onboard" --config onboard.yaml --replay flight.lcmlog --out replay_a --record-mcap replay_a/replay.mcap > replay_a.log 2>&1 || { echo "FAIL: replay: $(cat replay_a.log)"; fail=1; }
"$node" "$interop/mcap_check.mjs" --strict replay_a/replay.mcap > replay_mcap.json 2>&1; mcap_rc=$?
check '[ $mcap_rc -eq 0 ]' "@mcap/core does not read the replay's recording: $(tail -c 600 replay_mcap.json)"
check 'grep -q "\"topic\":\"/map/occupied\",\"messageEncoding\":\"json\",\"schemaName\":\"foxglove.SceneUpdate\",\"messages\":[1-9]" replay_mcap.json' "no map in the replay's recording: $(head -c 600 replay_mcap.json)"
"$onboard" --config onboard.yaml --replay flight.lcmlog --out replay_b > replay_b.log 2>&1 || { echo "FAIL: replay: $(cat replay_b.log)"; fail=1; }
a=$(sha256sum replay_a/map.vxm | cut -d' ' -f1); b=$(sha256sum replay_b/map.vxm | cut -d' ' -f1)
check '[ -n "$a" ] && [ "$a" = "$b" ]' "the replays differ: $a vs $b"
# SIGTERM: a clean stop with the outputs written, whatever the state.
"$onboard" --config onboard.yaml --lcm-url "memq://" --out term_out --quiet > term.log 2>&1 &
term_pid=$!
sleep 1.5; kill -TERM $term_pid; wait $term_pid; term_rc=$?
check '[ $term_rc -eq 0 ]' "voxplore-onboard exited $term_rc on SIGTERM ($(cat term.log))"
check '[ -s term_out/map.vxm ] && grep -q "\"final_state\": \"preflight\"" term_out/summary.json' "no outputs after SIGTERM"
check '[ -z "$(ls term_out/*.tmp 2>/dev/null)" ]' "temporary files left after SIGTERM"
echo "coverage $coverage; onboard: $(grep -E '"(depth_integrated|plans|control_overruns)"' onboard_out/summary.json | tr -d '\n ')"
echo "$(grep 'flight controller' sim.log)"
echo "replay map.vxm sha256 $a (twice); $(cat replay_a.log)"
echo "viewer: $(grep -o '"channels":\[.*' viewer_client.json | head -c 400)"
exit $fail
