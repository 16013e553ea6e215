#!/bin/sh
# table.md from the test.json files beside this script (measure.sh writes them); the labels say
# what each recipe folder (<recipe>-s<seed>) is.
PY=${PY:-.venv/bin/python}
DIR=$(dirname "$0")
$PY -m agents.study.seeing_table "$DIR" --out "$DIR/table.md" \
    --label "cp=**the seeing recipe** (shipped until mask_obstacles: seed 0)" \
    --label "mask=**the seeing recipe with mask_obstacles** (shipped: seed 0)" \
    --label "cpmask=the first row's weights, mask_obstacles in the test only" \
    --label "reach=the same, obstacle_reach (the obstacles' next cells in the view)" \
    --label "long=the same, 24 000 episodes" \
    --label "lr1e3=the same, learning rate 1e-3" \
    --label "mix=the same, trained on a mix of 10×10, 15×15 and 20×20" \
    --label "obst50=the same, obstacle term −50 (not −20)"
