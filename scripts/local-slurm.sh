#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, for the campaign's Slurm test and for
# trying campaigns by hand: munged with a key of its own, slurmctld and slurmd from Debian's
# slurm-wlm, everything (configuration, state, spool, logs, sockets) in one folder, nothing in
# /etc. Clients find it through SLURM_CONF (printed by `env`).
#
#   scripts/local-slurm.sh start DIR    start it (waits until the node is idle); exit 77 and
#                                       the reason when the daemons cannot start here
#   scripts/local-slurm.sh env DIR      the variable to export: SLURM_CONF=DIR/slurm.conf
#   scripts/local-slurm.sh stop DIR     stop it
set -u
cmd=${1:-}; dir=${2:-}
if [ -z "$cmd" ] || [ -z "$dir" ]; then sed -n 2,11p "$0"; exit 2; fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf="$dir/slurm.conf"
skip() { echo "local-slurm: $*" >&2; exit 77; }

stop() {
  for p in slurmd slurmctld munged; do
    [ -f "$dir/$p.pid" ] && kill "$(cat "$dir/$p.pid" 2>/dev/null)" 2>/dev/null
  done
  for _ in $(seq 1 50); do
    alive=0
    for p in slurmd slurmctld munged; do [ -f "$dir/$p.pid" ] && kill -0 "$(cat "$dir/$p.pid" 2>/dev/null)" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  for p in slurmd slurmctld munged; do
    [ -f "$dir/$p.pid" ] && kill -9 "$(cat "$dir/$p.pid" 2>/dev/null)" 2>/dev/null
    rm -f "$dir/$p.pid"
  done
}

case "$cmd" in
  env) echo "SLURM_CONF=$conf" ;;
  stop) stop ;;
  start)
    for b in munged mungekey slurmctld slurmd sinfo; do
      command -v "$b" >/dev/null 2>&1 || [ -x "/usr/sbin/$b" ] || skip "$b is not installed (scripts/install-deps.sh installs slurm-wlm and munge)"
    done
    export PATH="$PATH:/usr/sbin"
    stop
    mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
    chmod 700 "$dir/munge"
    key="$dir/munge/munge.key"
    [ -s "$key" ] || mungekey --create --keyfile="$key" >/dev/null 2>&1 || dd if=/dev/urandom of="$key" bs=1024 count=1 2>/dev/null
    chmod 400 "$key"
    sock="$dir/munge/munge.socket"
    munged --force --key-file="$key" --socket="$sock" --pid-file="$dir/munged.pid" \
      --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munge.seed" >"$dir/log/munged.out" 2>&1 ||
      skip "munged does not start here: $(tail -2 "$dir/log/munged.out" "$dir/log/munged.log" 2>/dev/null | tr '\n' ' ')"
    host=$(hostname -s)
    cpus=$(nproc)
    mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
    user=$(id -un)
    port=$(( 16817 + ($$ % 1000) * 2 ))
    cat > "$conf" <<CONF
# A single-node cluster of scripts/local-slurm.sh (folder $dir).
ClusterName=voxplore-local
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MaxArraySize=100001
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$conf"
    slurmctld -f "$conf" >"$dir/log/slurmctld.out" 2>&1 || skip "slurmctld does not start here: $(tail -3 "$dir/log/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
    slurmd -f "$conf" >"$dir/log/slurmd.out" 2>&1 || skip "slurmd does not start here: $(tail -3 "$dir/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
    for _ in $(seq 1 300); do
      state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1)
      [ "$state" = idle ] && { echo "local-slurm: node $host idle ($cpus CPUs, $mem_mb MB); SLURM_CONF=$conf"; exit 0; }
      sleep 0.1
    done
    skip "the node did not come up (state '${state:-none}'): $(tail -3 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
    ;;
  *) echo "local-slurm: unknown command '$cmd' (start, env, stop)" >&2; exit 2 ;;
esac
