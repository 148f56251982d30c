#!/usr/bin/env bash
# Probes of the `quick` scene as a Slurm job array on a one-node cluster on
# this machine, compared byte for byte with a local run of the same probes.
#
# Needs root and Debian's slurm-wlm and munge (.ci/run installs them);
# skips with a message where sbatch is missing. Starts munged, slurmctld and
# slurmd in a scratch folder and stops exactly the daemons it started.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null; then
    echo "slurm test skipped: sbatch/slurmctld not installed (apt-get install slurm-wlm munge)"
    exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
    echo "slurm test skipped: starting a local cluster needs root"
    exit 0
fi
EXE=${NONCOAX:-$PWD/target/release/noncoax}
[[ -x $EXE ]] || cargo build --release --quiet
SCRATCH=$(mktemp -d /tmp/noncoax-slurm.XXXXXX)
chmod 755 "$SCRATCH"
pids=()
cleanup() {
    for f in "$SCRATCH"/slurmd.pid "$SCRATCH"/slurmctld.pid; do
        [[ -f $f ]] && kill "$(cat "$f")" 2>/dev/null || true
    done
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    sleep 1
    rm -rf "$SCRATCH"
}
trap cleanup EXIT

# munge: a key of our own and a daemon of our own on a private socket.
mkdir -p "$SCRATCH/munge"
dd if=/dev/urandom of="$SCRATCH/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$SCRATCH/munge" 2>/dev/null || true
chmod 700 "$SCRATCH/munge"; chmod 400 "$SCRATCH/munge/munge.key"
SOCKET="$SCRATCH/munge/munge.socket"
runuser -u munge -- /usr/sbin/munged --key-file="$SCRATCH/munge/munge.key" \
    --socket="$SOCKET" --pid-file="$SCRATCH/munge/munged.pid" \
    --log-file="$SCRATCH/munge/munged.log" --seed-file="$SCRATCH/munge/seed" --force
for _ in $(seq 50); do [[ -f $SCRATCH/munge/munged.pid ]] && break; sleep 0.1; done
pids+=("$(cat "$SCRATCH/munge/munged.pid")")
munge -S "$SOCKET" -n | unmunge -S "$SOCKET" >/dev/null

HOST=$(hostname -s)
CPUS=$(nproc)
MEM=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
mkdir -p "$SCRATCH/spool/ctld" "$SCRATCH/spool/d"
cat > "$SCRATCH/slurm.conf" <<CONF
ClusterName=noncoax-test
SlurmctldHost=$HOST
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SlurmUser=root
SlurmdUser=root
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
StateSaveLocation=$SCRATCH/spool/ctld
SlurmdSpoolDir=$SCRATCH/spool/d
SlurmctldPidFile=$SCRATCH/slurmctld.pid
SlurmdPidFile=$SCRATCH/slurmd.pid
SlurmctldLogFile=$SCRATCH/slurmctld.log
SlurmdLogFile=$SCRATCH/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$SCRATCH/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
    sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
    sleep 0.2
done
sinfo

# The same prepared run twice: probes locally in one, on the array in the other.
"$EXE" prepare quick --out "$SCRATCH/local" >/dev/null
cp -r "$SCRATCH/local" "$SCRATCH/cluster"
"$EXE" probe "$SCRATCH/local" >/dev/null
"$EXE" slurm plan "$SCRATCH/cluster" --batch 10 --time 00:30:00 --submit
for _ in $(seq 1200); do
    [[ -z $(squeue -h -o %i) ]] && break
    sleep 0.5
done
"$EXE" slurm status "$SCRATCH/cluster"
"$EXE" probe "$SCRATCH/cluster" >/dev/null
status=0
for f in "$SCRATCH"/local/probes/*.csv; do
    name=$(basename "$f")
    if cmp -s "$f" "$SCRATCH/cluster/probes/$name"; then
        echo "ok: $name identical from the job array and the local run"
    else
        echo "FAIL: $name differs between the job array and the local run"; status=1
    fi
done
# The array really ran the probes: every result came from a Slurm task.
logs=$(ls "$SCRATCH"/cluster/slurm/logs/*.out 2>/dev/null | wc -l)
tasks=$(python3 -c "import json;print(len(json.load(open('$SCRATCH/cluster/slurm/tasks.json'))['batches']))")
if [[ $logs -ne $tasks ]]; then
    echo "FAIL: $logs task logs for $tasks array tasks"; status=1
fi
grep -h "ran" "$SCRATCH"/cluster/slurm/logs/*.out | head -3
exit $status
