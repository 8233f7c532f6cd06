#!/usr/bin/env bash
# The onboard binary's acceptance figures, outside CI (docs/BENCHMARKS.md, issue "The onboard
# flight binary"). For each seed it flies the scene twice:
#   - in process (voxplore-sim, measured mode, the benchmark's ending);
#   - in SITL over LCM: voxplore-sim --onboard with voxplore-onboard in another process,
#     loopback multicast, the full mission.
# Then one table: coverage of both and their ratio; the onboard's CPU use (user + system over
# wall time, 200 % = both cores); depth-to-map and depth-to-plan latencies (median, p99);
# overruns; frames dropped.
#
#   scripts/onboard_acceptance.sh [--scene NAME] [--out DIR] [--fc px4|ardupilot] [--fc-baud B] [seed ...]
#                                                          (default: maze, LCM stand-in, 1 2 3)
#
# With --fc, the SITL run goes over MAVLink: the emulated flight controller on a pseudo-terminal
# at B baud (921600), paced; its folders are sitl-<fc> and onboard-<fc>, and the table gains the
# link's figures (setpoints, bytes, the UART's busy share each way).
#
# Needs both cores to itself: the SITL run is real time (10–15 minutes per MAZE seed).
set -euo pipefail
cd "$(dirname "$0")/.."
scene=maze
out=out/onboard-acceptance
fc=""
fc_baud=921600
seeds=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scene) scene="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --fc) fc="$2"; shift 2 ;;
    --fc-baud) fc_baud="$2"; shift 2 ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) seeds+=("$1"); shift ;;
  esac
done
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3)
[ -x build/apps/onboard/voxplore-onboard ] || bash scripts/build.sh
sim=build/apps/sim/voxplore-sim
onboard=build/apps/onboard/voxplore-onboard
mkdir -p "$out"
url="udpm://239.255.76.67:7671?ttl=0&recv_buf_size=4194304"
for s in "${seeds[@]}"; do
  d="$out/$scene-s$s"
  mkdir -p "$d"
  [ -f "$d/inprocess/summary.json" ] || "$sim" --scene "$scene" --seed "$s" --no-reconstruction --no-plot --quiet --out "$d/inprocess" > "$d/inprocess.log"
  sfx=${fc:+-$fc}
  fc_args=()
  [ -n "$fc" ] && fc_args=(--fc "$fc" --fc-device "$(realpath -m "$d/fc.pty")" --fc-baud "$fc_baud")
  if [ ! -f "$d/sitl$sfx/summary.json" ]; then
    "$sim" --scene "$scene" --seed "$s" "${fc_args[@]}" --write-onboard-config "$d/onboard$sfx.yaml" > /dev/null
    /usr/bin/time -v "$onboard" --config "$d/onboard$sfx.yaml" --lcm-url "$url" --out "$d/onboard$sfx" --quiet > "$d/onboard$sfx.log" 2> "$d/onboard$sfx.time" &
    pid=$!
    "$sim" --scene "$scene" --seed "$s" --onboard "${fc_args[@]}" --lcm-url "$url" --time-budget 2400 --no-reconstruction --no-plot --quiet --out "$d/sitl$sfx" > "$d/sitl$sfx.log"
    wait $pid
  fi
done
if [ -n "$fc" ]; then
  printf '| seed | in process | over LCM + MAVLink (%s, %s baud) | ratio | onboard CPU | depth → map median / p99 | depth → plan median / p99 | overruns (control, mapping) | frames dropped | link: setpoints, bytes to / from FC, UART busy to / from FC, frames lost, bad CRC | end |\n|---|---|---|---|---|---|---|---|---|---|---|\n' "$fc" "$fc_baud"
else
  printf '| seed | in process | over LCM | ratio | onboard CPU | depth → map median / p99 | depth → plan median / p99 | overruns (control, mapping) | frames dropped | end |\n|---|---|---|---|---|---|---|---|---|---|\n'
fi
for s in "${seeds[@]}"; do
  d="$out/$scene-s$s"
  /usr/bin/python3 - "$d" "$s" "${fc:+-$fc}" <<'PY'
import json, re, sys
d, seed, sfx = sys.argv[1], sys.argv[2], sys.argv[3]
a = json.load(open(d + "/inprocess/summary.json"))
b = json.load(open(d + "/sitl" + sfx + "/summary.json"))
o = json.load(open(d + "/onboard" + sfx + "/summary.json"))
t = open(d + "/onboard" + sfx + ".time").read()
num = lambda k: float(re.search(k + r": ([0-9.:]+)", t).group(1))
wall = t.split("Elapsed (wall clock) time (h:mm:ss or m:ss): ")[1].split()[0].split(":")
wall_s = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
cpu = (num("User time \\(seconds\\)") + num("System time \\(seconds\\)")) / wall_s
dropped = sum(o["depth_dropped"].values())
print(f"| {seed} | {a['coverage']*100:.2f} % | {b['coverage']*100:.2f} % | {b['coverage']/a['coverage']:.4f} | {cpu*100:.0f} % "
      f"| {o['map_latency_median_s']*1e3:.0f} / {o['map_latency_p99_s']*1e3:.0f} ms | {o['plan_latency_median_s']*1e3:.0f} / {o['plan_latency_p99_s']*1e3:.0f} ms "
      f"| {o['control_overruns']}, {o['mapping_overruns']} | {dropped} of {o['depth_received']} ", end="")
if sfx:
    m = o["mavlink"]
    line = re.search(r"flight controller: .*", open(d + "/sitl" + sfx + ".log").read()).group(0)
    busy = re.search(r"UART busy ([0-9.]+) % in, ([0-9.]+) % out", line)
    print(f"| {m['setpoints_sent']}, {m['bytes_sent']} / {m['bytes_received']} B, {busy.group(1)} / {busy.group(2)} %, "
          f"{m['frames_lost']}, {m['bad_checksums']} ", end="")
print(f"| {b['end_reason']} |")
PY
done
