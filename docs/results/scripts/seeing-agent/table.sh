#!/bin/sh
# docs/results/seeing-agent/table.md from the test.json files there (measure.sh writes them); the
# labels say what each recipe folder (<recipe>-s<seed>) is. Run from the project root.
PY=${PY:-.venv/bin/python}
DIR=${DIR:-docs/results/seeing-agent}
$PY -m agents.study.seeing_table "$DIR" --out "$DIR/table.md" \
    --label "visits20=**the seeing recipe: mask_obstacles, guided by astar-replan, learning rate 1e-3, visit_cap 20** (shipped: seed 0)" \
    --label "replanlr=the same with the visit window capped at 3 visits (shipped until visit_cap: seed 2)" \
    --label "replan=the same at learning rate 3e-3" \
    --label "masklr=the same with the paper's static A* guidance (1e-3)" \
    --label "mask=the same with static A* guidance at 3e-3 (shipped until guidance_planner: seed 0)" \
    --label "visitsmulti=the shipped recipe (visit_cap 20) trained on 10×10 mazes with 1–3 obstacles" \
    --label "multi=the visit-cap-3 recipe trained on 10×10 mazes with 1–3 obstacles (not 1)" \
    --label "multilong=the same, 24 000 episodes" \
    --label "wide=the visit-cap-3 recipe, hidden 256 (not 128)" \
    --label "cp=the earlier recipe (no mask_obstacles; shipped before it: seed 0)" \
    --label "cpmask=the earlier recipe's weights, mask_obstacles in the test only" \
    --label "reach=the earlier recipe, obstacle_reach (the obstacles' next cells in the view)" \
    --label "long=the earlier recipe, 24 000 episodes" \
    --label "lr1e3=the earlier recipe, learning rate 1e-3" \
    --label "mix=the earlier recipe, trained on a mix of 10×10, 15×15 and 20×20" \
    --label "obst50=the earlier recipe, obstacle term −50 (not −20)"
