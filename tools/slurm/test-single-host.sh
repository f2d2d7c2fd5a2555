#!/usr/bin/env bash
# The sweep on a real Slurm: installs Slurm and munge (Debian's packages), starts munged, a
# slurmctld and a slurmd with this host as the one node (its CPUs from nproc), submits
# tools/slurm/test-sweep.toml as a job array of 3 shards plus the dependent collect job
# (tools/slurm/submit.sh, with sbatch --wait), checks that the results tables equal those of
# `cagewear sweep --jobs 2`, and stops the daemons. Skips, saying so, only where there is no
# apt-get to install Slurm with. Needs root (to install, and to run the daemons) and the
# release binary (cargo build --release, or cargo test --release, first).
#
#   tools/slurm/test-single-host.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
start=$(date +%s)
say() { echo "slurm test: $*"; }

bin="$root/target/release/cagewear"
[ -x "$bin" ] || { say "no $bin: build it first (cargo build --release)"; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    if ! command -v apt-get >/dev/null; then
        say "SKIPPED: Slurm is not installed and there is no apt-get to install it with"
        exit 0
    fi
    say "installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

tmp=$(mktemp -d /tmp/cagewear-slurm.XXXXXX)
host=$(hostname -s)
conf="$tmp/slurm.conf"
export SLURM_CONF="$conf"
munge_socket="$tmp/munge/munge.socket"
stop() {
    # The daemons this script started, by their pid files.
    scontrol shutdown >/dev/null 2>&1 || true
    for p in "$tmp/slurmctld.pid" "$tmp/slurmd.pid" "$tmp/munge/munged.pid"; do
        if [ -f "$p" ]; then kill "$(cat "$p")" 2>/dev/null || true; fi
    done
    sleep 1
    rm -rf "$tmp"
}
trap stop EXIT

# munged, on a socket of its own (a munged the system runs is left alone).
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --force --key-file="$tmp/munge/munge.key" --socket="$munge_socket" \
    --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
    --seed-file="$tmp/munge/munged.seed"

cat > "$conf" <<CONF
ClusterName=cagewear-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$munge_socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -f "$conf"
slurmd -f "$conf"
# The node up and idle.
for _ in $(seq 1 60); do
    if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then break; fi
    sleep 1
done
sinfo -h -o %t | grep -qE '^(idle|mix|alloc)' || {
    say "the node did not come up:"; sinfo || true; tail -20 "$tmp/slurmctld.log" "$tmp/slurmd.log" || true; exit 1;
}
say "slurmctld and slurmd up on $host ($(nproc) CPUs), $(($(date +%s) - start)) s"

sweep="$root/tools/slurm/test-sweep.toml"
CAGEWEAR="$bin" tools/slurm/submit.sh "$sweep" "$tmp/slurm-out" 3 --wait --output="$tmp/job-%A_%a.out" >/dev/null || {
    say "a job failed:"; cat "$tmp"/job-*.out || true; exit 1;
}
# Each array task ran its own shard (its output says which), under Slurm.
for k in 0 1 2; do
    grep -q "(shard $k/3)" "$tmp"/job-*_"$k".out || {
        say "FAILED: no output of array task $k naming its shard"; ls "$tmp"; exit 1;
    }
done
"$bin" sweep "$sweep" --out "$tmp/jobs-2" --jobs 2 --quiet >/dev/null
for table in results.csv results-by-case.csv; do
    if ! cmp -s "$tmp/slurm-out/$table" "$tmp/jobs-2/$table"; then
        say "FAILED: $table from the Slurm array differs from --jobs 2's:"
        diff "$tmp/slurm-out/$table" "$tmp/jobs-2/$table" | head -20
        exit 1
    fi
done
runs=$(($(wc -l < "$tmp/slurm-out/results.csv") - 1))
say "passed: an array of 3 shards and the collect job gave results.csv ($runs runs) and results-by-case.csv identical to --jobs 2's, in $(($(date +%s) - start)) s"
