#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the sweep's cluster path (issue 18).
#
# Needs root and Debian's slurm-wlm and munge installed (.ci/run installs them; this script
# installs nothing). It starts munged, slurmctld and slurmd on localhost with every file in
# a temporary folder (key, sockets, state, logs, slurm.conf), submits tests/slurm/sweep.ron
# through deploy/slurm/submit.sh as a 3-task array job and its merge job, and checks that
# the merged results.csv, summary.csv, summary.md and plots equal, byte for byte, those of
# the same sweep run locally with -j 2 (neither holds timings). The daemons it started are
# stopped on exit, whatever happens.
#   tests/slurm/run.sh [path/to/followbot]      (default: target/release/followbot)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$(realpath "${1:-$root/target/release/followbot}")"
for tool in munged slurmctld slurmd sbatch squeue scontrol; do
    command -v "$tool" > /dev/null || { echo "slurm test: $tool not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
done
[ -x "$bin" ] || { echo "slurm test: no binary at $bin (cargo build --release)" >&2; exit 1; }

work="$(mktemp -d /tmp/followbot-slurm.XXXXXX)"
pids=()
cleanup() {
    local status=$?
    # Stop what this script started, by the pids it recorded, newest first.
    for (( i=${#pids[@]}-1; i>=0; i-- )); do
        kill "${pids[$i]}" 2> /dev/null || true
    done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2> /dev/null || true
    done
    if [ $status -ne 0 ]; then
        echo "slurm test failed; daemon logs:" >&2
        tail -n 30 "$work"/*.log "$work"/out/logs/* 2> /dev/null >&2 || true
    fi
    rm -rf "$work"
    exit $status
}
trap cleanup EXIT

# munge, with its key, socket and state in the work folder.
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
munged --key-file="$work/munge.key" --socket="$work/munge.sock" \
    --pid-file="$work/munged.pid" --log-file="$work/munged.log" \
    --seed-file="$work/munge.seed" --force
for _ in $(seq 50); do [ -s "$work/munged.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/munged.pid")")

cpus="$(nproc)"
mem="$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))"
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=followbot-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=testnode NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=testnode Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF" -i
for _ in $(seq 100); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmctld.pid")")
slurmd -f "$SLURM_CONF" -N testnode
for _ in $(seq 100); do [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/slurmd.pid")")
for _ in $(seq 300); do
    state="$(scontrol show node testnode 2> /dev/null | sed -n 's/.*State=\([A-Z+]*\).*/\1/p')"
    [ "$state" = "IDLE" ] && break
    sleep 0.1
done
[ "$state" = "IDLE" ] || { echo "slurm test: the node did not come up (state '$state')" >&2; exit 1; }

# The sweep on the cluster: 3 array tasks of 1 CPU each, then the merge.
export FOLLOWBOT="$bin"
cd "$root"
mid="$(deploy/slurm/submit.sh tests/slurm/sweep.ron "$work/out" 3 --cpus-per-task=1)"
for _ in $(seq 1200); do
    [ -z "$(squeue -h 2> /dev/null)" ] && break
    sleep 0.25
done
[ -z "$(squeue -h)" ] || { echo "slurm test: jobs still queued after 300 s" >&2; squeue >&2; exit 1; }
merge_state="$(scontrol show job "$mid" | sed -n 's/.*JobState=\([A-Z]*\).*/\1/p')"
[ "$merge_state" = "COMPLETED" ] || { echo "slurm test: merge job $mid ended $merge_state" >&2; exit 1; }
tasks="$(ls "$work/out/logs" | grep -c '^sweep-')"
[ "$tasks" -eq 3 ] || { echo "slurm test: $tasks array task logs, expected 3" >&2; exit 1; }

# The same sweep locally, and the comparison.
"$bin" sweep tests/slurm/sweep.ron --out "$work/local" -j 2 --merge --quiet
for f in results.csv summary.csv summary.md plots/success_human.speed.png \
         plots/follower.max_lost_seconds_human.speed.png; do
    cmp "$work/out/$f" "$work/local/$f" || { echo "slurm test: $f differs" >&2; exit 1; }
done
runs="$(grep -c ',ok,' "$work/out/results.csv")"
[ "$runs" -eq 6 ] || { echo "slurm test: $runs runs ok, expected 6" >&2; exit 1; }
echo "slurm test: 3 array tasks + merge on a one-node cluster; merged results equal the local -j 2 sweep's (6 runs)"
