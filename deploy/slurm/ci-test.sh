#!/bin/bash
# The Slurm test of .ci/run: brings up a real single-node Slurm on this
# machine (Debian's slurm-wlm and munge; as root, without systemd), submits a
# 4-task array of a small campaign and its merge job with submit.sh, waits,
# and checks that the merged result is byte for byte the unsharded run's.
#
#   deploy/slurm/ci-test.sh EOM_BINARY
#
# Installs the packages with apt-get if they are missing; if that fails, the
# test fails and says why. The daemons are stopped when it ends, pass or fail.
set -euo pipefail
eom=$(realpath "${1:?usage: $0 EOM_BINARY}")
here=$(cd "$(dirname "$0")" && pwd)
runs=12 shards=4 seed=7
fail() {
    echo "slurm test FAILED: $*" >&2
    exit 1
}
start=$(date +%s)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    log=$(mktemp)
    if ! { apt-get update -q && apt-get install -y -q slurm-wlm munge; } >"$log" 2>&1; then
        tail -20 "$log" >&2
        fail "apt-get could not install slurm-wlm and munge (log above)"
    fi
fi

scratch=$(mktemp -d /tmp/eom-slurm.XXXXXX)
host=$(hostname -s)
cpus=$(nproc)
mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
mkdir -p "$scratch/state" "$scratch/spool" "$scratch/log" /run/munge
cat >"$scratch/slurm.conf" <<EOF
ClusterName=eomci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$scratch/slurm.conf

stop() {
    for f in slurmd slurmctld; do
        [ -f "$scratch/$f.pid" ] && kill "$(cat "$scratch/$f.pid")" 2>/dev/null || true
    done
    [ -f "$scratch/munged.pid" ] && kill "$(cat "$scratch/munged.pid")" 2>/dev/null || true
    sleep 1
}
trap stop EXIT

if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key || fail "no munge key and mungekey could not make one"
fi
munged --force --pid-file="$scratch/munged.pid" || fail "munged did not start"
slurmctld -c || fail "slurmctld did not start (log: $(tail -5 "$scratch/log/slurmctld.log" 2>/dev/null))"
slurmd -c || fail "slurmd did not start (log: $(tail -5 "$scratch/log/slurmd.log" 2>/dev/null))"
for _ in $(seq 60); do
    state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 1
done
[ "$state" = idle ] || fail "the node is not idle after 60 s (state '$state'); slurmd log: $(tail -5 "$scratch/log/slurmd.log")"
echo "single-node Slurm up on $host ($cpus CPUs) in $(($(date +%s) - start)) s"

campaign=$scratch/campaign
read -r array merge < <(EOM="$eom" "$here/submit.sh" "$campaign" $runs $shards $seed)
echo "submitted array job $array and merge job $merge (afterok)"
for _ in $(seq 600); do
    [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
    sleep 1
done
[ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] || fail "jobs still queued after 600 s: $(squeue)"
jobstate=$(scontrol show job "$merge" | grep -o 'JobState=[A-Z_]*' || true)
[ "$jobstate" = JobState=COMPLETED ] || fail "merge job $merge: $jobstate; outputs: $(cat "$campaign"/*.out 2>/dev/null | tail -20)"
for k in $(seq 0 $((shards - 1))); do
    [ -f "$campaign/shard-$k/campaign.json" ] || fail "shard $k wrote nothing"
done

whole=$scratch/whole
"$eom" disperse --runs $runs --seed $seed --out "$whole" --quiet >/dev/null || fail "the unsharded run failed"
files=(runs.parquet statistics.json)
for f in "$whole"/figures/*; do files+=("figures/$(basename "$f")"); done
for f in "${files[@]}"; do
    cmp -s "$whole/$f" "$campaign/merged/$f" || fail "merged $f differs from the unsharded run's"
done
rm -rf "$campaign" "$whole"
echo "slurm test passed: $shards-task array + merge of $runs runs equals the unsharded run (${#files[@]} files byte for byte) in $(($(date +%s) - start)) s"
