#!/usr/bin/env bash
# The 3D YADE cross-check of docs/validation.md ("The same 3D state in
# YADE"), end to end; every stage resumes, so rerunning after an
# interruption goes on where it stopped.
#
#   tools/yade/crosscheck3d.sh [WORK]        (default: runs/yade-3d)
#
# 1. `noncoax study` of quick3d with the coarsest direction set (the axes
#    of the principal frame: probes.coaxial_spacing = shear_spacing = 90):
#    1,000 spheres, three stored states, each probed with dynamic elastic
#    twins; YADE runs the six unit tensors d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂
#    (directions 0, 1, 4, 6, 7, 8 of that set);
# 2. each state exported with `noncoax export --format yade`, rebuilt in
#    YADE contact by contact (its first force evaluation compared, in
#    WORK/yade/first-force-<state>.json) and probed there with the same
#    procedure (tools/yade/noncoax_probe3d.py);
# 3. the two engines' strains compared run by run
#    (tools/yade/compare3d.py), into WORK/yade/probes-<state>.json.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-runs/yade-3d}
tools/yade/install.sh >/dev/null
cargo build --release --quiet
noncoax=target/release/noncoax
mkdir -p "$work"
sed '/^\[probes\]/,$d' data/scenes/quick3d.toml > "$work/quick3d-axes.toml"
printf '[probes]\ncoaxial_spacing = 90.0\nshear_spacing = 90.0\n' >> "$work/quick3d-axes.toml"
$noncoax study "$work/quick3d-axes.toml" --out "$work/noncoax"
out="$work/yade"
mkdir -p "$out"
only=$(for d in 0 1 4 6 7 8; do printf 'd%04d-total.json,d%04d-elastic.json,' "$d" "$d"; done)
for s in eta035 eta070 eta090; do
    [[ -s $out/$s.yade.json ]] || $noncoax export "$work/noncoax" "$s" --format yade --out "$out/$s.yade.json"
    [[ -s $out/first-force-$s.json ]] ||
        yade -j 1 -n -x tools/yade/noncoax_probe3d.py state="$out/$s.yade.json" check="$out/first-force-$s.json" >/dev/null 2>&1
    yade -j 1 -n -x tools/yade/noncoax_probe3d.py state="$out/$s.yade.json" out="$out/$s" only="${only%,}" 2>&1 | grep '^\[noncoax\]' || true
    python3 tools/yade/compare3d.py "$work/noncoax/probes/$s" "$out/$s" "$out/probes-$s.json"
done
