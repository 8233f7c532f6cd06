#!/usr/bin/env bash
# The campaign on a real Slurm: a single-node cluster of Debian's slurm-wlm and munge started
# here (scripts/local-slurm.sh), a tiny campaign (2 planners x the test room x 2 seeds, short
# deterministic runs) submitted as a job array, waited for and collected; its tables and every
# run's summary.json and map.vxm must be those of the same grid on the local pool. Skips (77)
# and says why only where the daemons cannot start.
#
#   slurm_e2e.sh VOXPLORE_SIM WORK_DIR
set -u
sim=$1; work=$2
here="$(cd "$(dirname "$0")" && pwd)"
cluster="$here/../../scripts/local-slurm.sh"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
export VOXPLORE_CACHE_DIR="$work/cache"
bash "$cluster" start "$work/cluster"
rc=$?
if [ $rc -eq 77 ]; then echo "SKIP: no Slurm cluster here (above: why)"; exit 77; fi
[ $rc -eq 0 ] || { echo "FAIL: local-slurm.sh start exited $rc"; exit 1; }
trap 'bash "$cluster" stop "$work/cluster"' EXIT
export "$(bash "$cluster" env "$work/cluster")"
export PATH="$PATH:/usr/sbin"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; else echo "ok   $2"; fi; }
grid=(--planners splat,classic --scenes test_room --seeds 1-2 --time-budget 20)
runargs=(-- --no-reconstruction --deterministic --no-plot --threads 1)

"$sim" campaign "${grid[@]}" --out slurm --backend slurm --slurm-throttle 2 "${runargs[@]}" > submit.log 2>&1
check '[ $? -eq 0 ] && [ -s slurm/slurm_job_id ]' "submitted as a job array ($(tail -1 submit.log))"
job=$(cat slurm/slurm_job_id 2>/dev/null)
for _ in $(seq 1 600); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 0.5
done
check '[ -z "$(squeue -h -j "$job" 2>/dev/null)" ]' "the array's tasks ended"
"$sim" campaign status --out slurm > status.log 2>&1
check 'grep -q "4 runs: 4 done, 0 pending, 0 stale, 0 failed" status.log' "every run done through Slurm: $(tail -1 status.log)"
check '[ -s slurm/logs/task-0.out ] && [ -s slurm/logs/task-3.out ]' "a log file per task"

"$sim" campaign "${grid[@]}" --out local --jobs 2 "${runargs[@]}" > local.log 2>&1
check '[ $? -eq 0 ]' "the same grid on the local pool"
same=1
for p in splat classic; do for s in 1 2; do
  for f in summary.json map.vxm; do
    cmp -s "local/test_room/$p/s$s/$f" "slurm/test_room/$p/s$s/$f" || { same=0; echo "differs: $p s$s $f"; }
  done
done; done
check '[ $same -eq 1 ]' "Slurm's runs are byte-identical to the pool's (summary.json, map.vxm)"
"$sim" --no-plot campaign collect --out slurm > collect_slurm.log 2>&1
"$sim" --no-plot campaign collect --out local > collect_local.log 2>&1
check 'cmp -s slurm/report/completeness.csv local/report/completeness.csv && cmp -s slurm/report/completeness.md local/report/completeness.md' "the same tables from Slurm and from the pool"
"$sim" campaign "${grid[@]}" --out slurm --backend slurm "${runargs[@]}" > resubmit.log 2>&1
check 'grep -q "every run is done" resubmit.log' "submitting again submits nothing"
exit $fail
