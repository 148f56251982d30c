#!/usr/bin/env bash
# The YADE cross-check of docs/validation.md, end to end; every stage
# resumes, so rerunning after an interruption goes on where it stopped.
#
#   tools/yade/crosscheck.sh [WORK]        (default: runs/yade-crosscheck)
#
# 1. the `default` scene's states (prepare), probed by this engine in the
#    25 directions of data/yade/crosscheck.toml with dynamic elastic twins,
#    and again with the static elastic solve;
# 2. each state exported with `noncoax export --format yade`, rebuilt in
#    YADE (the check of its first force evaluation in WORK/yade-plans/) and
#    probed there with the same procedure (tools/yade/noncoax_probe.py), as
#    many states at once as there are cores;
# 3. YADE's results put in a run folder of their own, tabulated, fitted and
#    reported by noncoax as any run;
# 4. `noncoax compare` of the two engines, and of the static solve against
#    the twins, into WORK/compare-yade/ and WORK/compare-static/.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-runs/yade-crosscheck}
tools/yade/install.sh >/dev/null
cargo build --release --quiet
noncoax=target/release/noncoax
states=(eta015 eta030 eta040)

$noncoax prepare --scene default --out "$work/default"
$noncoax study data/yade/crosscheck.toml --states-from "$work/default" --out "$work/noncoax"
$noncoax study data/yade/crosscheck-static.toml --states-from "$work/default" --out "$work/noncoax-static"

plans="$work/yade-plans"
mkdir -p "$plans"
for s in "${states[@]}"; do
    [[ -s $plans/$s.yade.json ]] || $noncoax export "$work/noncoax" "$s" --format yade --out "$plans/$s.yade.json"
    [[ -s $plans/$s.check.json ]] ||
        yade -j 1 -n -x tools/yade/noncoax_probe.py state="$plans/$s.yade.json" check=1 2>/dev/null |
        sed -n '/^{/,/^}/p' >"$plans/$s.check.json"
done

# YADE's run folder: the scene and states of this engine's, the probe
# results of YADE's.
yade_run="$work/yade"
mkdir -p "$yade_run/probes"
for f in scene.toml states.json loading.csv loading.bin; do
    cp -n "$work/noncoax/$f" "$yade_run/$f"
done
mkdir -p "$yade_run/states"
for f in "$work/noncoax/states/"*.bin; do
    ln -sf "$(realpath "$f")" "$yade_run/states/$(basename "$f")"
done
jobs=$(nproc)
for s in "${states[@]}"; do
    mkdir -p "$yade_run/probes/$s"
    yade -j 1 -n -x tools/yade/noncoax_probe.py state="$plans/$s.yade.json" out="$yade_run/probes/$s" \
        >"$yade_run/probes/$s.log" 2>&1 &
    while (($(jobs -rp | wc -l) >= jobs)); do wait -n; done
done
wait
# Every planned run must have YADE's result: `noncoax probe` would run a
# missing one in this engine, and the folder would no longer be YADE's.
for s in "${states[@]}"; do
    missing=$(python3 -c 'import json, os, sys
plan = json.load(open(sys.argv[1]))
print(sum(not os.path.exists(os.path.join(sys.argv[2], p["file"])) for p in plan["probes"]))' \
        "$plans/$s.yade.json" "$yade_run/probes/$s")
    if ((missing > 0)); then
        echo "$s: $missing YADE probe runs have no result; see $yade_run/probes/$s.log and rerun" >&2
        exit 1
    fi
done
$noncoax probe "$yade_run"
$noncoax fit "$yade_run"
$noncoax report "$yade_run"

$noncoax compare "$work/noncoax" "$yade_run" --labels noncoax,YADE --out "$work/compare-yade"
$noncoax compare "$work/noncoax" "$work/noncoax-static" --labels twins,static --out "$work/compare-static"
