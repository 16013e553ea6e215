"""``mask_risk``: what the move mask keeps once it lets go of the obstacles' reach (out of
patience on the cell, or no safe move left); ``any``, the default, keeps every static move."""

from __future__ import annotations

import numpy as np
import pytest

from sim.env import MazeEnv

N, NE, E, SE, S, SW, W, NW = range(8)


def allowed(mask: np.ndarray) -> set[int]:
    return {int(a) for a in np.flatnonzero(mask)}


def test_reach_never_lets_a_move_onto_an_obstacle_through(make_maze):
    """Out of patience, and where no safe move is left, ``reach`` rules out the move onto the
    obstacle's own cell (a sure collision) and keeps the moves into its reach (a gamble)."""
    maze = make_maze(["S....", ".....", "..O..", ".....", "....G"], motion="static")
    for risk, onto in (("any", True), ("reach", False)):
        env = MazeEnv(maze, mask_obstacles=True, mask_patience=2, mask_risk=risk)
        env.reset(seed=0)
        env.visit_counts[(1, 2)] = 2  # out of patience there
        static = allowed(MazeEnv(maze).action_mask((1, 2)))
        assert allowed(env.action_mask((1, 2))) == (static if onto else static - {S})
    # no safe move left (the walker's reach covers the other two): the fallback keeps off it too
    boxed = make_maze(["#S..", "#O..", "...G"])
    for risk, expected in (("any", {E, SE, S}), ("reach", {E, SE})):
        env = MazeEnv(boxed, mask_obstacles=True, mask_risk=risk)
        _, info = env.reset(seed=0)
        assert allowed(info["action_mask"]) == expected
    # a move onto the obstacle that is the only one left stays allowed (the mask is never empty)
    env = MazeEnv(make_maze(["S#.", "O#.", "..G"], motion="static"), mask_obstacles=True, mask_risk="reach")
    _, info = env.reset(seed=0)
    assert allowed(info["action_mask"]) == {S}


def test_shortest_and_fresh_break_a_loop_the_network_would_keep_to(make_maze):
    """A policy that goes back west whenever it may paces at the start to the step limit under
    ``any`` and ``reach``; out of patience ``reach-shortest`` keeps only the way on (the blind
    planner's move) and ``reach-fresh`` only the least-visited cell, so both reach the goal."""
    maze = make_maze(["S.....G", "#######", "O......"], motion="static")

    def walk(risk: str) -> tuple[str, int]:
        env = MazeEnv(maze, mask_obstacles=True, mask_patience=2, mask_risk=risk, max_steps=200)
        _, info = env.reset(seed=0)
        while True:
            action = W if info["action_mask"][W] else E
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                return info["reason"], env.steps

    assert walk("any")[0] == walk("reach")[0] == "max_steps"
    for risk in ("reach-shortest", "reach-fresh"):
        reason, steps = walk(risk)
        assert reason == "goal" and steps < 30, risk


def test_reach_shortest_keeps_every_shortest_move_and_no_other(make_maze):
    """Out of patience ``reach-shortest`` keeps the moves whose step and cost-to-goal add up to
    the cell's: the diagonal across an open room, both ways round a block of equal length."""
    room = make_maze(["S...", "....", "..O.", "...G"], motion="static")
    env = MazeEnv(room, mask_obstacles=True, mask_patience=1, mask_risk="reach-shortest")
    _, info = env.reset(seed=0)  # the start is its first visit: out of patience at once
    assert allowed(info["action_mask"]) == {SE}
    block = make_maze(["S..", ".#.", "..G", "O.."], motion="static")
    env = MazeEnv(block, mask_obstacles=True, mask_patience=1, mask_risk="reach-shortest")
    _, info = env.reset(seed=0)
    assert allowed(info["action_mask"]) == {E, S}


def test_mask_risk_is_checked():
    """An unknown value is refused naming the choices; the rules need the mask they narrow."""
    from sim.options import EnvOptions

    with pytest.raises(
        ValueError, match="mask_risk must be 'any', 'reach', 'reach-shortest' or 'reach-fresh'"
    ):
        EnvOptions(mask_obstacles=True, mask_risk="never")
    with pytest.raises(ValueError, match="set mask_obstacles too"):
        EnvOptions(mask_risk="reach")
    with pytest.raises(
        ValueError, match="'reach-shortest' chooses moves out of patience; set mask_patience too"
    ):
        EnvOptions(mask_obstacles=True, mask_risk="reach-shortest")
    assert EnvOptions().mask_risk == "any"


def test_mask_corner_stay_rules_out_a_diagonal_that_leaves_the_agent_in_the_patrols_way(make_maze):
    """A diagonal whose corner cell holds an obstacle keeps the agent in place (the corner
    rule). Judged by its target it looked like a way past a patrol that walks onto the agent
    next; ``mask_corner_stay`` judges it by the agent's own cell, so the mask rules it out."""
    rows = ["......", ".SO...", "......", ".....G"]
    patrol = [{"cell": [1, 2], "motion": "patrol", "waypoints": [[1, 2], [1, 0]]}]
    maze = make_maze(rows, obstacles=patrol)
    for stay in (False, True):
        env = MazeEnv(maze, mask_obstacles=True, mask_corner_stay=stay)
        _, info = env.reset(seed=0)
        # the patrol at (1, 2) is next on (1, 1), the agent's cell: E walks into it, and the
        # two diagonals past its corner (NE, SE) leave the agent where the patrol steps next
        expected = {N, S, SW, W, NW} if stay else {N, NE, SE, S, SW, W, NW}
        assert allowed(info["action_mask"]) == expected, stay
    # what the old judgement let through: the diagonal stays put and the patrol walks onto it
    env = MazeEnv(maze, mask_obstacles=True)
    env.reset(seed=0)
    *_, info = env.step(NE)
    assert info["blocked"] and info["reason"] == "dynamic"


def test_mask_corner_stay_judges_mask_risks_moves_by_where_they_leave_the_agent(make_maze):
    """Out of patience ``reach-shortest`` keeps the shortest-path moves; the diagonal an obstacle
    blocks at its corner is one on the walls but leaves the agent where it is, so with
    ``mask_corner_stay`` it is no step along the path and the other moves are let through."""
    maze = make_maze(["SO..", "....", "....", "...G"], motion="static")
    for stay, expected in ((False, {SE}), (True, {S, SE})):
        env = MazeEnv(
            maze, mask_obstacles=True, mask_patience=1, mask_risk="reach-shortest", mask_corner_stay=stay
        )
        _, info = env.reset(seed=0)  # out of patience at once; E is onto the obstacle
        assert allowed(info["action_mask"]) == expected, stay


def test_mask_corner_stay_is_checked():
    """It narrows the obstacle mask, and only a blocked move that stays is what it judges."""
    from sim.options import EnvOptions

    with pytest.raises(ValueError, match="mask_corner_stay changes what mask_obstacles rules out"):
        EnvOptions(mask_corner_stay=True)
    with pytest.raises(ValueError, match="under blocked_move 'collide' that move ends the episode"):
        EnvOptions(mask_obstacles=True, mask_corner_stay=True, blocked_move="collide")
