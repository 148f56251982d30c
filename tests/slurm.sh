#!/usr/bin/env bash
# Probes of the `quick` scene as a Slurm job array on a one-node cluster on
# this machine, compared byte for byte with a local run of the same probes.
#
# Needs root and Debian's slurm-wlm and munge (.ci/run installs them);
# skips with a message where they are missing, unless NONCOAX_REQUIRE_SLURM=1
# (set by .ci/run where it could install them): then a missing piece, a
# cluster that does not come up or an array task that did not finish fails
# the test. Starts munged, slurmctld and slurmd in a scratch folder and
# stops exactly the daemons it started.
set -euo pipefail
cd "$(dirname "$0")/.."
skip() {
    if [[ ${NONCOAX_REQUIRE_SLURM:-0} == 1 ]]; then
        echo "FAIL: $1 (NONCOAX_REQUIRE_SLURM=1)"
        exit 1
    fi
    echo "slurm test skipped: $1"
    exit 0
}
fail() {
    echo "FAIL: $1"
    for log in "$SCRATCH"/munge/munged.log "$SCRATCH"/slurmctld.log "$SCRATCH"/slurmd.log; do
        [[ -f $log ]] && { echo "--- $log"; tail -20 "$log"; }
    done
    exit 1
}
if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null || [[ ! -x /usr/sbin/munged ]]; then
    skip "sbatch/slurmctld/munged not installed (apt-get install slurm-wlm munge)"
fi
if [[ $(id -u) -ne 0 ]]; then
    skip "starting a local cluster needs root"
fi
EXE=${NONCOAX:-$PWD/target/release/noncoax}
[[ -x $EXE ]] || cargo build --release --quiet
SCRATCH=$(mktemp -d -t noncoax-slurm.XXXXXX)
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
    --log-file="$SCRATCH/munge/munged.log" --seed-file="$SCRATCH/munge/seed" --force ||
    fail "munged did not start"
for _ in $(seq 50); do [[ -f $SCRATCH/munge/munged.pid ]] && break; sleep 0.1; done
[[ -f $SCRATCH/munge/munged.pid ]] || fail "munged wrote no pid file"
pids+=("$(cat "$SCRATCH/munge/munged.pid")")
munge -S "$SOCKET" -n | unmunge -S "$SOCKET" >/dev/null || fail "munge cannot encode and decode"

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
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
up=0
for _ in $(seq 150); do
    if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then up=1; break; fi
    sleep 0.2
done
sinfo || true
[[ $up == 1 ]] || fail "the node did not come up in 30 s"

# The same prepared run twice: probes locally in one, on the array in the other.
"$EXE" prepare quick --out "$SCRATCH/local" >/dev/null
cp -r "$SCRATCH/local" "$SCRATCH/cluster"
"$EXE" probe "$SCRATCH/local" >/dev/null
"$EXE" slurm plan "$SCRATCH/cluster" --batch 10 --time 00:30:00 --submit
for _ in $(seq 1200); do
    [[ -z $(squeue -h -o %i) ]] && break
    sleep 0.5
done
[[ -z $(squeue -h -o %i) ]] || fail "the array still runs after 10 min"
# Every array task must have run its batch: otherwise the local `probe`
# below would quietly compute what the array failed to.
done_line=$("$EXE" slurm status "$SCRATCH/cluster")
echo "$done_line"
if ! [[ $done_line =~ ^([0-9]+)/([0-9]+)\ array\ tasks\ done,\ ([0-9]+)/([0-9]+)\ probe\ runs$ ]] ||
    [[ ${BASH_REMATCH[1]} != "${BASH_REMATCH[2]}" || ${BASH_REMATCH[3]} != "${BASH_REMATCH[4]}" ]]; then
    fail "the array did not run every task: $done_line"
fi
# Gathering must find every result and run nothing.
"$EXE" probe "$SCRATCH/cluster" >/dev/null 2>"$SCRATCH/gather.err"
if grep -q "^ran " "$SCRATCH/gather.err"; then
    fail "gathering the array's results ran probes: $(cat "$SCRATCH/gather.err")"
fi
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
