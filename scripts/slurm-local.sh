#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the study tests (python/tests/test_slurm.py):
# munged, slurmctld and slurmd from Debian's munge and slurm-wlm, each with its files in DIR
# (a munge key of its own, slurm.conf, state, logs); nothing of the system's is touched.
#   slurm-local.sh start DIR   starts them and waits for the node to be idle; prints the
#                              SLURM_CONF to export
#   slurm-local.sh stop DIR    stops them
# Fails, saying why, if a daemon cannot start.
set -euo pipefail
action=${1:?usage: slurm-local.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: slurm-local.sh start|stop DIR}")
conf=$dir/slurm.conf
fail() { echo "slurm-local: $*" >&2; for log in "$dir"/*.log "$dir"/munge/*.log; do [ -f "$log" ] && tail -n 5 "$log" >&2; done; exit 1; }

if [ "$action" = stop ]; then
  [ -f "$conf" ] && SLURM_CONF=$conf scontrol shutdown >/dev/null 2>&1 || true
  for pid in "$dir"/slurmd.pid "$dir"/slurmctld.pid "$dir"/munge/munged.pid; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
  exit 0
fi
[ "$action" = start ] || fail "unknown action '$action' (start or stop)"
for program in munged slurmctld slurmd sbatch sinfo; do
  command -v "$program" >/dev/null || fail "$program is not installed (scripts/install-deps.sh installs munge and slurm-wlm)"
done
mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
chmod 700 "$dir/munge"
socket=$dir/munge/munge.socket
head -c 1024 /dev/urandom > "$dir/munge/munge.key"
chmod 600 "$dir/munge/munge.key"
munged --force --socket="$socket" --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" || fail "munged did not start"
munge -S "$socket" -n | unmunge -S "$socket" >/dev/null || fail "munge cannot encode and decode a credential"

host=$(hostname -s)
user=$(id -un)
cat > "$conf" <<CONF
ClusterName=tfc
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldPort=${TFC_SLURMCTLD_PORT:-16817}
SlurmdPort=${TFC_SLURMD_PORT:-16818}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=tfc Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$conf
slurmctld -f "$conf" || fail "slurmctld did not start"
slurmd -f "$conf" || fail "slurmd did not start"
for _ in $(seq 1 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null || true)
  [ "$state" = idle ] && { echo "SLURM_CONF=$conf"; exit 0; }
  sleep 0.5
done
fail "the node is not idle after 30 s (sinfo: ${state:-no answer})"
