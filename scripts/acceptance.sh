#!/usr/bin/env bash
# Long acceptance runs, outside CI: one seed of each of the eleven FLYBO scenes with its full
# budget, in measured mode (the planner's compute time is charged to simulated time), then one
# table: coverage of the observable volume, collisions, why and when the run ended, frontiers
# still reachable, and the planner's iteration time (median and p99 from iterations.csv).
#
#   scripts/acceptance.sh [--seed N] [--out DIR] [--config RUN.yaml] [scene ...]
#
# --config passes a run config to every run: `controller: nmpc` flies the NMPC through the
# simulated attitude loop (the NMPC issue's closed-loop MAZE run: printf 'controller: nmpc\n' >
# nmpc.yaml; scripts/acceptance.sh --config nmpc.yaml --out out/acceptance-nmpc maze).
#
# Runs one scene at a time (two cores: rendering uses both). Expect 2–4 hours for all eleven.
# The figures go into docs/BENCHMARKS.md with the machine's CPU model.
set -euo pipefail
cd "$(dirname "$0")/.."
seed=1
out=out/acceptance
config=()
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --config) config=(--config "$2"); shift 2 ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) scenes+=("$1"); shift ;;
  esac
done
if [ ${#scenes[@]} -eq 0 ]; then
  scenes=(maze offices_a offices_b offices_c facility_a facility_b facility_c warehouse platform_a platform_b powerplant)
fi
[ -x build/apps/sim/voxplore-sim ] || bash scripts/build.sh
mkdir -p "$out"
for s in "${scenes[@]}"; do
  dir="$out/$s-s$seed"
  if [ -f "$dir/summary.json" ]; then echo "$s: already flown ($dir)"; continue; fi
  echo "== $s (seed $seed)"
  build/apps/sim/voxplore-sim --scene "$s" --seed "$seed" "${config[@]}" --no-reconstruction --no-plot --quiet --out "$dir"
done
python3 - "$out" "$seed" "${scenes[@]}" <<'EOF'
import csv, json, sys, os, statistics
out, seed, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]
print("| scene | coverage | collisions | end reason | end time (s) | reachable frontiers left | iterations | iteration median (ms) | iteration p99 (ms) |")
print("|---|---|---|---|---|---|---|---|---|")
for s in scenes:
    d = os.path.join(out, f"{s}-s{seed}")
    with open(os.path.join(d, "summary.json")) as f:
        j = json.load(f)
    with open(os.path.join(d, "iterations.csv")) as f:
        ms = sorted(float(r["compute_ms"]) for r in csv.DictReader(f))
    med = statistics.median(ms) if ms else float("nan")
    p99 = ms[min(len(ms) - 1, int(0.99 * len(ms)))] if ms else float("nan")
    print(f"| {s} | {100 * j['coverage']:.2f} % | {j['collisions']} | {j['end_reason']} | {j['sim_duration_s']:.0f} "
          f"| {j.get('reachable_frontiers_at_end', -1)} | {len(ms)} | {med:.0f} | {p99:.0f} |")
EOF
