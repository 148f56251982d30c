#!/usr/bin/env bash
# The 3D step of noncoax against LAMMPS's gran/hooke/history on the same
# packing, one thread each, interleaved (docs/performance.md, "The step
# over the dimension"); and YADE's, where `yade` is installed
# (tools/yade/install.sh), on 500 steps of the same packing.
#
#   benches/lammps/same3d.sh [ROUNDS] [N ...]     (default 3 rounds, 4000 16000)
#
# Needs `lmp` (Debian's lammps package). Prints one line per run and
# engine: particle-steps per second and contacts per particle.
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds=${1:-3}; shift || true
sizes=("${@:-4000 16000}")
command -v lmp >/dev/null || { echo "no lmp: apt-get install -y lammps" >&2; exit 1; }
cargo build --release --quiet
noncoax=target/release/noncoax
work=target/noncoax-bench/lammps
mkdir -p "$work"
for n in ${sizes[@]}; do
    data=$work/spheres-$n.data
    $noncoax bench --dimension 3 --n "$n" --steps 1 --lammps "$data" --yade "$work/spheres-$n.yade.json" >/dev/null 2>&1
    dt=$(sed -n 's/^# Time step of the state: dt = \([^;]*\);.*/\1/p' "$data")
    kn=$(sed -n 's/^# Mean pair stiffness: kbar = \(.*\)\.$/\1/p' "$data")
    for r in $(seq "$rounds"); do
        $noncoax bench --dimension 3 --n "$n" --steps 2000 --json |
            python3 -c 'import json,sys; t=json.load(sys.stdin); print("noncoax n=%d round='"$r"' particle-steps/s=%.4g contacts/particle=%.3f" % (t["n"], t["particle_steps_per_s"], t["contacts_per_particle"]))'
        lmp -in benches/lammps/in.same3d -var data "$data" -var kn "$kn" -var dt "$dt" -var steps 2000 \
            -log "$work/lammps-$n.log" -screen none
        python3 - "$work/lammps-$n.log" "$r" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
m = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", s)
z = re.findall(r"^\s*\d+\s+\d+\s+\S+\s+\S+\s+(\S+)\s*$", s, re.M)
t, st, n = float(m.group(1)), int(m.group(2)), int(m.group(3))
print("lammps  n=%d round=%s particle-steps/s=%.4g contacts/particle=%.3f" % (n, sys.argv[2], n * st / t, float(z[-1]) / 2))
PY
        if command -v yade >/dev/null; then
            yade -j 1 -n -x tools/yade/noncoax_probe3d.py state="$work/spheres-$n.yade.json" bench=500 2>/dev/null |
                python3 -c 'import json,sys
for l in sys.stdin:
    if l.startswith("{"):
        t = json.loads(l); print("yade    n=%d round='"$r"' particle-steps/s=%.4g contacts/particle=%.3f" % (t["n"], t["particle_steps_per_s"], t["contacts_per_particle"]))'
        fi
    done
done
