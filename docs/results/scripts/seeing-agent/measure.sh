#!/bin/sh
# The seeing agent's tests against the planners, on mazes no training saw
# (docs/results/findings/seeing-agent.md). Usage: sh docs/results/scripts/seeing-agent/measure.sh RUN_DIR... (each a trained
# local-observation run); writes OUT/<run>/<size>.json and OUT/<planner>/<size>.json, OUT being
# $OUT or docs/results/seeing-agent. Test seed 0 for every agent and planner: the same obstacle
# draws for all of them. val-10x10 (mazes 200 000-200 049) picks the seed that is shipped; the
# other three families are only tested, never used to choose.
set -e
OUT=${OUT:-docs/results/seeing-agent}
PY=${PY:-.venv/bin/python}
export OMP_NUM_THREADS=1
FAMILIES="val-10x10=random:10x10:density=0.2:dynamic=1:count=50:seed=200000
10x10=random:10x10:density=0.2:dynamic=1:count=100:seed=100000
15x15=random:15x15:density=0.2:dynamic=1-3:count=60:seed=300000
20x20=random:20x20:density=0.2:dynamic=1-3:count=60:seed=400000"
test_one() { # name target size spec
    mkdir -p "$OUT/$1"
    if [ -f "$OUT/$1/$3.json" ]; then return; fi
    tmp=$(mktemp -d)
    $PY main.py test "$2" --mazes "$4" --episodes 10 --seed 0 --out "$tmp"
    mv "$tmp/test.json" "$OUT/$1/$3.json"
    rm -rf "$tmp"
}
for planner in astar-static astar-replan dstar-lite; do
    echo "$FAMILIES" | while IFS== read -r size spec; do test_one "$planner" "$planner" "$size" "$spec"; done
done
for run in "$@"; do
    echo "$FAMILIES" | while IFS== read -r size spec; do test_one "$(basename "$run")" "$run" "$size" "$spec"; done
done
