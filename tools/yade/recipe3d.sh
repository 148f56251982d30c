#!/usr/bin/env bash
# The source's recipe in 3D run by YADE's own controller over five seeds,
# against noncoax's states of the same recipe (docs/validation.md, "The
# same 3D recipe in YADE"); a seed whose file exists is not run again.
#
#   tools/yade/recipe3d.sh [WORK]        (default: runs/yade-recipe3d)
#
# Writes WORK/s<seed>.json (tools/yade/recipe3d.py) and WORK/recipe.json,
# the comparison with data/results/quick3d-seeds/states.json (noncoax's
# quick3d over seeds 1 to 5; its command is in the file).
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-runs/yade-recipe3d}
tools/yade/install.sh >/dev/null
mkdir -p "$work"
for s in 1 2 3 4 5; do
    [[ -s $work/s$s.json ]] ||
        yade -j 1 -n -x tools/yade/recipe3d.py out="$work/s$s.json" n=1000 seed=$s 2>&1 | grep '^\[noncoax\]' || true
done
python3 tools/yade/compare_recipe3d.py data/results/quick3d-seeds/states.json "$work/recipe.json" "$work"/s[1-5].json
