#!/usr/bin/env bash
# voxplore-sim campaign end to end on the test room (short budgets, deterministic runs):
#  1. a 2 planners x 2 seeds grid on two local workers: every run folder complete;
#  2. the same command again: every run skipped; another budget: every run again;
#  3. the campaign killed during its runs: no run folder half written, no run left going;
#     the restart completes it;
#  4. the Slurm route without Slurm: --backend slurm --dry-run writes the job array, and its
#     tasks run by hand (campaign task --index I) give byte-identical summaries to the pool's;
#  5. status and collect (the report over the campaign folder).
#
#   campaign_e2e.sh VOXPLORE_SIM WORK_DIR
set -u
sim=$1; work=$2
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
export VOXPLORE_CACHE_DIR="$work/cache"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; else echo "ok   $2"; fi; }
grid=(--planners splat,classic --scenes test_room --seeds 1-2 --time-budget 25)
runargs=(-- --no-reconstruction --deterministic --no-plot)

"$sim" campaign "${grid[@]}" --out pool --jobs 2 "${runargs[@]}" > pool1.log 2>&1
check '[ $? -eq 0 ]' "the campaign ran ($(tail -3 pool1.log))"
for p in splat classic; do for s in 1 2; do
  check "[ -s pool/test_room/$p/s$s/summary.json ] && [ -s pool/test_room/$p/s$s/campaign_run.json ]" "pool/test_room/$p/s$s complete"
done; done
check '[ -z "$(find pool -name ".*tmp*")" ]' "no temporary folder left"
check 'grep -q "4 runs: 4 done, 0 pending, 0 stale, 0 failed" pool1.log' "the status line counts 4 done"

"$sim" campaign "${grid[@]}" --out pool --jobs 2 "${runargs[@]}" > pool2.log 2>&1
check 'grep -q "4/4 done (4 skipped)" pool2.log' "a second start skips every run ($(grep -o 'campaign: [0-9]*/[0-9]* done ([0-9]* skipped)' pool2.log | tail -1))"
before=$(stat -c %Y pool/test_room/splat/s1/summary.json)
"$sim" campaign --planners splat --scenes test_room --seeds 1 --time-budget 20 --out pool --jobs 1 "${runargs[@]}" > pool3.log 2>&1
check 'grep -q "1/1 done (0 skipped)" pool3.log' "other settings run again"
check 'grep -q "\"settings\": \".*--time-budget 20 " pool/test_room/splat/s1/campaign_run.json' "the folder records the new settings"

# 3. Killed during its runs (a longer budget so that they are going), then restarted.
long=(--planners splat,classic --scenes test_room --seeds 1-2 --time-budget 60)
"$sim" campaign "${long[@]}" --out killed --jobs 2 "${runargs[@]}" > killed1.log 2>&1 &
cpid=$!
started=0
for _ in $(seq 1 400); do [ -n "$(find killed -maxdepth 4 -name '.s*.tmp-*' 2>/dev/null)" ] && { started=1; break; }; sleep 0.05; done
check '[ $started -eq 1 ]' "the runs started ($(tail -2 killed1.log))"
sleep 1
kill -TERM $cpid; wait $cpid 2>/dev/null
sleep 0.5
check '[ -z "$(pgrep -f -- "--out $work/killed/" || true)" ] && [ -z "$(pgrep -f -- "killed/test_room" || true)" ]' "no run goes on after the campaign was killed"
complete=1
for d in killed/test_room/*/s*; do [ -d "$d" ] && { [ -s "$d/summary.json" ] && [ -s "$d/campaign_run.json" ] || complete=0; }; done
check '[ $complete -eq 1 ]' "every run folder that exists is complete"
"$sim" campaign "${long[@]}" --out killed --jobs 2 "${runargs[@]}" > killed2.log 2>&1
check '[ $? -eq 0 ] && grep -q "4 runs: 4 done" killed2.log' "the restart completes the campaign ($(tail -1 killed2.log))"
check '[ -z "$(find killed -name ".*tmp*")" ]' "the killed run's temporary folders are gone"

# 4. The Slurm script, and its tasks run by hand.
"$sim" campaign "${grid[@]}" --out slurm --backend slurm --dry-run --slurm-throttle 1 "${runargs[@]}" > slurm.log 2>&1
check '[ $? -eq 0 ] && [ -x slurm/campaign.sbatch ]' "--dry-run wrote the job array ($(tail -1 slurm.log))"
check 'grep -q "^#SBATCH --array=0-3%1$" slurm/campaign.sbatch' "one task per run, throttled: $(grep array slurm/campaign.sbatch)"
for i in 0 1 2 3; do "$sim" campaign task --out slurm --index $i > task$i.log 2>&1 || echo "task $i: $(cat task$i.log)"; done
# The same grid on the pool, into a folder of its own, to compare with.
same=1
"$sim" campaign "${grid[@]}" --out pool_same --jobs 2 "${runargs[@]}" > pool_same.log 2>&1
for p in splat classic; do for s in 1 2; do
  for f in summary.json map.vxm; do
    cmp -s "pool_same/test_room/$p/s$s/$f" "slurm/test_room/$p/s$s/$f" || { same=0; echo "differs: $p s$s $f"; }
  done
done; done
check '[ $same -eq 1 ]' "the tasks' runs are byte-identical to the pool's (summary.json, map.vxm)"
"$sim" campaign "${grid[@]}" --out slurm --backend slurm --dry-run "${runargs[@]}" > slurm2.log 2>&1
check 'grep -q "every run is done" slurm2.log' "nothing left to submit once the tasks ran"

# 5. status and collect.
"$sim" campaign status --out pool_same > status.log 2>&1
check 'grep -q "| test_room | classic | 2 | done | 0 | 1 |" status.log' "status lists each run"
"$sim" --no-plot campaign collect --out pool_same > collect.log 2>&1
check '[ -s pool_same/report/completeness.md ] && grep -q classic pool_same/report/completeness.md && grep -q splat pool_same/report/completeness.md' "collect wrote the report over both planners"
check '[ "$(wc -l < pool_same/runs.csv)" -eq 5 ]' "runs.csv lists the 4 runs"
exit $fail
