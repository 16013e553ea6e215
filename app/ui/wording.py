"""What the app says, in words a student can read: algorithm names, cells, Q values, rewards.

Files and the command line keep their ids (``ddqna``, zero-based ``[row, col]``); the screen
shows names ("DDQNA (DDQN + A* guidance)"), cells counted from 1 ("row 7, column 2"), a
blocked move as "blocked" rather than ``-inf``, and no ``-0.0``.
"""

from __future__ import annotations

import math

from agents.learning.algorithms import ALGORITHMS, PAPER_METHOD, algorithm, names
from agents.learning.presets import PRESETS, beyond_paper, preset_of
from agents.runs.shipped import is_shipped
from sim.rewards import RewardConfig

#: The screen's name of each algorithm id and planner (files and the command line keep the id).
ALGO_NAMES = {
    **{a.name: a.long_name for a in ALGORITHMS.values()},
    "astar-static": "A* (static: blind to obstacles)",
    "astar-replan": "A* replanning around obstacles",
    "dstar-lite": "D* Lite",
}
#: Short names where room is tight (the algorithm menu).
ALGO_SHORT = {a.name: a.menu_label for a in ALGORITHMS.values()}
#: One sentence per algorithm for the panel (the app trains the DQN family).
ALGO_EXPLAINED = {a.name: a.explained for a in ALGORITHMS.values() if a.family == "dqn"}
#: How an episode ended, in words (the files keep the ``reason`` ids).
REASONS = {
    "goal": "reached the goal",
    "dynamic": "hit a moving obstacle",
    "wall": "hit a wall",
    "corner": "cut a wall's corner",
    "max_steps": "ran out of steps (the step limit)",
}
#: The same in one word or two (the replay's episode list).
REASONS_SHORT = {
    "goal": "goal",
    "dynamic": "obstacle",
    "wall": "wall",
    "corner": "corner",
    "max_steps": "step limit",
}
#: What p and ε mean, on screen.
P_EXPLAINED = "p: chance that a training move is A*'s shortest-path move (DDQNA only)"
EPSILON_EXPLAINED = "ε: chance of a random move; it shrinks each episode as the network learns"


def _points(value: float) -> str:
    """A reward term as the screen writes it: "+10", "−5" (a true minus sign), "−0.5"."""
    text = f"{abs(value):g}"
    return ("+" if value > 0 else "\u2212") + text


def reward_explained(config) -> str:
    """How the reward of ``config``'s run (an ``AgentConfig``) adds up, in words: the paper's
    Eq. 1 with this run's own terms (the progress term, no obstacle term), or the standard
    reward. The numbers are ``sim.rewards.RewardConfig``'s."""
    terms = RewardConfig()
    if config.reward == "standard":
        steps = f"Each step earns {_points(terms.standard_step)}"
    else:
        closer = (
            f"{_points(terms.closer)} × the distance gained towards the goal (minus for a move away)"
            if config.progress_reward
            else f"{_points(terms.closer)} closer to the goal"
        )
        obstacle = (
            f", {_points(config.obstacle_penalty)} nearer an obstacle" if config.obstacle_penalty else ""
        )
        steps = (
            f"Each step earns points: {_points(terms.move)} a step, {closer}{obstacle}, and "
            f"{_points(terms.revisit)} × n for a cell visited n times before (the revisit term)"
        )
    return (
        f"{steps}; goal {_points(terms.goal)}, collision {_points(terms.collision)}. An episode's reward "
        f"is the sum over its steps, so an agent that loops for {config.max_steps} steps sinks to large negatives."
    )


def algo_name(algo: str) -> str:
    """The screen name of ``algo`` ("DDQNA (DDQN + A* guidance)" for ``ddqna``)."""
    return ALGO_NAMES.get(algo, algo)


def algo_short(algo: str) -> str:
    """A short screen name of ``algo`` (the algorithm menu)."""
    return ALGO_SHORT.get(algo, algo_name(algo))


#: The train view's algorithm menu: (choice, label). A choice is a preset of
#: ``agents.learning.presets`` or an algorithm id; the classroom default comes first, then
#: the DQN family the app trains (the paper's method is its two presets).
MENU_CHOICES = (
    ("classroom", "DDQNA classroom"),
    ("paper", "DDQNA paper"),
    *((algo, ALGO_SHORT[algo]) for algo in names("dqn") if algo != PAPER_METHOD),
)
#: The toolbar's one-click switch between the two presets: the preset it switches to when the
#: run is not already it -> (button label, its short form for a projector's narrow column, tooltip).
PRESET_SWITCH = {
    "paper": ("Paper's DDQNA", "Paper's", "one click: the paper's DDQNA (position only, A* p = 0.5)"),
    "classroom": (
        "Classroom DDQNA",
        "Classroom",
        "one click: the app's default DDQNA (it sees the obstacles; starts from the seeing agent)",
    ),
}


def preset_switch_target(config) -> str:
    """The preset the toolbar's switch offers for a run with ``config``: the classroom default
    from the paper's, the paper's from anything else."""
    return "classroom" if menu_choice(config) == "paper" else "paper"


#: The menu's entry for a DDQNA run whose settings are no preset's (changed in Settings…).
OWN_CHOICE = ("own", "DDQNA own settings")


def menu_choice(config) -> str:
    """The menu's entry for ``config``: its preset, its algorithm, or ``own``."""
    preset = preset_of(config)
    if preset is not None:
        return preset
    return OWN_CHOICE[0] if config.algo == PRESETS["paper"]["algo"] else config.algo


def menu_options(config) -> list[tuple[str, str]]:
    """The menu's (choice, label) entries, with ``OWN_CHOICE`` when ``config`` is one."""
    options = list(MENU_CHOICES)
    return options + [OWN_CHOICE] if menu_choice(config) == OWN_CHOICE[0] else options


def run_title(config, short: bool = False) -> str:
    """What the screen calls a run with ``config``: its preset, or its algorithm (``beyond_paper_text``
    says what goes beyond the paper)."""
    preset = preset_of(config)
    if preset == "classroom":
        return "DDQNA classroom"  # the line under the heading says how it goes beyond the paper
    if preset == "paper":
        return "DDQNA paper" if short else "DDQNA as in the paper"
    if beyond_paper(config):
        return f"{algo_short(config.algo)}, own settings"
    return algo_short(config.algo) if short else algo_name(config.algo)


#: What the screen calls each setting (the files keep the ``AgentConfig`` names).
SETTING_LABELS = {
    "episodes": "episodes",
    "epsilon_start": "ε at the start",
    "epsilon_end": "ε at the end",
    "epsilon_decay": "ε decay",
    "guidance_p": "A* p",
    "guidance_decay": "A* p decay",
    "gamma": "discount γ",
    "learning_rate": "learning rate",
    "blocked_move": "blocked move",
    "action_mask": "move mask",
    "obs": "observation",
    "reward": "reward",
    "max_steps": "step limit",
    "hidden": "hidden units",
    "dropout": "dropout",
    "batch_size": "batch size",
    "replay_size": "replay memory",
    "learning_starts": "learning starts after",
    "target_update_every": "target network every",
    "local_view": "view size",
    "obstacle_reach": "obstacles' next cells",
    "mask_obstacles": "mask moves into an obstacle's reach",
    "visit_cap": "visits counted up to",
    "mask_patience": "mask lets go after visits",
    "mask_risk": "mask keeps when letting go",
    "mask_corner_stay": "mask counts a blocked diagonal as staying",
    "guidance_planner": "guiding planner",
    "progress_reward": "progress reward",
    "obstacle_penalty": "nearer-obstacle term",
}
#: Plain words for a preset's settings: (setting, value) -> what the screen says.
SETTING_WORDS = {
    ("obs", "onehot"): "one-hot position",
    ("action_mask", True): "move mask",
    ("mask_obstacles", True): "no moves into an obstacle's reach",
    ("obstacle_reach", True): "sees the obstacles' next cells",
    ("guidance_planner", "replan"): "guided by A* replanned around the obstacles",
}


#: The classroom preset's settings in words (``agents.learning.presets``: the seeing recipe).
CLASSROOM_BEYOND = "beyond the paper: sees the walls and obstacles around it, move mask"


def beyond_paper_text(config) -> str | None:
    """ "beyond the paper: one-hot position, move mask" for the settings that are not the paper's
    (any other as ``step limit = 12``; None when all are the paper's)."""
    changed = beyond_paper(config)
    if not changed:
        return None
    if preset_of(config) == "classroom":  # a dozen settings: what they make of it, in one line
        return CLASSROOM_BEYOND
    words = [
        SETTING_WORDS.get((k, v), f"{SETTING_LABELS.get(k, k.replace('_', ' '))} = {setting_text(v)}")
        for k, v in changed.items()
    ]
    return "beyond the paper: " + ", ".join(words)


def setting_text(value) -> str:
    """A setting's value as a settings file spells it: ``true``, ``0.0005``, ``onehot``."""
    if isinstance(value, bool):
        return str(value).lower()
    return f"{value:g}" if isinstance(value, float) else str(value)


def training_rate_label(algo: str) -> str:
    """What the training goal rate counts for ``algo``: A* and random moves only where they are used."""
    return "training (with A* and ε)" if algorithm(algo).guided else "training (with ε)"


def count(n: int, word: str, plural: str | None = None) -> str:
    """'1 obstacle', '2 obstacles', '0 obstacles': a number and its noun, singular only for one."""
    return f"{n} {word if n == 1 else (plural or word + 's')}"


def cell_name(cell) -> str:
    """``(6, 1)`` as "row 7, column 2" (counted from 1, as a class counts)."""
    return f"row {int(cell[0]) + 1}, column {int(cell[1]) + 1}"


def fmt_number(value: float, decimals: int = 1, signed: bool = True) -> str:
    """``value`` rounded, never "-0.0"; "blocked" for a move the maze does not allow (-inf or NaN)."""
    if value is None or not math.isfinite(value):
        return "blocked"
    rounded = round(float(value), decimals) + 0.0  # + 0.0 turns -0.0 into 0.0
    if rounded == 0:
        return f"{0:.{decimals}f}"
    return f"{rounded:+.{decimals}f}" if signed else f"{rounded:.{decimals}f}"


def fmt_q(value: float) -> str:
    """One Q value for the readout ("blocked" for a blocked move)."""
    return fmt_number(value, 1)


def q_range_text(lo: float, hi: float, trained: bool = True) -> str:
    """The colour bar's two ends with as many decimals as tell them apart (an untrained network's
    values differ only in the second or third decimal); ``trained=False`` says so beside them."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "–"
    for decimals in (0, 1, 2, 3):
        a, b = fmt_number(lo, decimals), fmt_number(hi, decimals)
        if a != b:
            break
    return f"{a} … {b}" if trained else f"{a} … {b} (not trained yet)"


#: The eight moves in words (``sim.constants.Action`` order).
MOVE_WORDS = ("north", "north-east", "east", "south-east", "south", "south-west", "west", "north-west")
#: What a blocked move runs into, by ``sim.moves.classify_move`` outcome.
BLOCKED_WORDS = {"edge": "off the grid", "wall": "into a wall", "corner": "across a wall's corner"}


def explain_walk(walk, blocked_by: str | None = None, short: bool = False) -> str:
    """The network alone on the static maze (``agents.learning.diagnosis.GreedyWalk``), in words."""
    if walk.kind == "blocked":
        into = BLOCKED_WORDS.get(blocked_by or "", "into a wall")
        if short:
            return f"Network alone: stuck at {cell_name(walk.cell)}, moving {MOVE_WORDS[walk.action]} {into}."
        return (
            f"The network alone repeats a blocked move at {cell_name(walk.cell)}: it moves "
            f"{MOVE_WORDS[walk.action]} {into}, stays put and tries again until the step limit."
        )
    if walk.kind == "loop":
        if short:
            return f"Network alone: goes round {len(walk.loop)} cells from {cell_name(walk.loop[0])}."
        return (
            f"The network alone goes round in a loop of {len(walk.loop)} cells from "
            f"{cell_name(walk.loop[0])} and never reaches the goal."
        )
    steps = len(walk.path) - 1
    if short:
        return f"Network alone: reaches the goal in {steps} moves; obstacles stop it."
    return (
        f"Without obstacles the network alone reaches the goal in {steps} moves: its tests fail "
        "on the moving obstacles."
    )


#: What the explanation calls an obstacle by its motion (``sim.motions``).
OBSTACLE_WORDS = {"patrol": "patrol", "random_walk": "random walker", "static": "obstacle"}


def explain_collisions(hits, sees: bool, others: int = 1, short: bool = False) -> str:
    """The greedy test episodes that ran into an obstacle (``agents.learning.diagnosis.Collisions``),
    in words: which obstacle, where, at which step, and why this network could not help it
    (``sees``: its observation shows the obstacles). ``others``: how many obstacles in the maze
    move the same way ("the patrol" for one, "a patrol" for more)."""
    noun = OBSTACLE_WORDS.get(hits.motion or "", "obstacle")
    article = "the" if others <= 1 else "a"
    steps = hits.steps
    when = f"step {steps[0]}" if steps[0] == steps[-1] else f"steps {steps[0]} to {steps[-1]}"
    if hits.at_cell == hits.episodes:
        who = f"all {hits.episodes} test episodes hit"
    elif hits.at_cell == hits.hits:
        who = f"{hits.hits} of {hits.episodes} test episodes hit"
    else:
        who = f"{hits.hits} of {hits.episodes} test episodes hit an obstacle, {hits.at_cell}"
    where = f"{article} {noun} at {cell_name(hits.cell)} at {when}"
    if short:
        return f"Network alone: {who.replace('test episodes', 'tests')} {where}."
    why = (
        "it sees the obstacles but has not learnt to wait or go round this one yet"
        if sees
        else "this network sees only its own cell, so it cannot wait or go round"
    )
    return f"{who[0].upper()}{who[1:]} {where}: {why}."


#: Where a classroom run starts (``agents.learning.presets.PRESET_STARTS``): the screen says it,
#: so the greedy test curve's first point (episode 0) reads as what the agent knew before.
SEEING_START = "starts from the seeing agent, trained on 5000 random mazes; now learning this maze"


def started_from_text(source: str, learning: bool = True) -> str:
    """The train panel's line on where the run started: the shipped seeing agent in words
    (``learning`` False: the maze has been learnt, the line says where it started only), or
    "after the run NAME" (a saved run, "Train after...")."""
    if is_shipped(source):
        return SEEING_START if learning else SEEING_START.split(";")[0]
    return f"after the run {source}"


#: The one-click fix for a network that cannot see what it runs into.
SEEING_FIX = "Train the agent that sees"


#: The pre-trained seeing agent (``agents.runs.shipped.SEEING_AGENT``), run without training.
SEEING_BUTTON = "Seeing agent"
SEEING_TOOLTIP = "run the pre-trained seeing agent on this maze: no training"
SEEING_TITLE = "Pre-trained seeing agent (no training)"
#: The train panel's heading for it, longest first, each with what the line under it then adds
#: (the side panel at 1x and the projector's narrow column take the shorter ones).
SEEING_TITLES = (
    (SEEING_TITLE, ""),
    ("Pre-trained seeing agent", "no training: "),
    ("Seeing agent", "pre-trained, no training: "),
)
SEEING_SUBTITLE = "the network alone: ε 0, no A*"
SEEING_SUBTITLE_SHORT = "ε 0, no A*"
#: Its goal rate: every episode is the network alone, so there is no separate test rate.
SEEING_RATE = "goal rate (the network alone)"
#: ... where that does not fit on one line beside its value (a projector's narrow column).
SEEING_RATE_SHORT = "network's goal rate"
SEEING_RATE_NOTE = "mean of the last 100 episodes; each one is a test"
SEEING_EXPLAINED = (
    "This agent was trained beforehand and does not learn here: ε 0 (no random moves), A* p 0 "
    "(no A* moves), no updates of its network. It sees the cells around it, so it drives a maze of any size."
)
SEEING_FAILED = "Cannot run the seeing agent"
SEEING_LOADING = "Loading the pre-trained seeing agent…"


def start_hint(watching: bool, short: bool = False) -> str:
    """The train panel's line before the first step: how to start the training (or the watched agent)."""
    return f"press Space to {'run it' if watching else 'train'}" + ("" if short else ", N for one step")


def seeing_missing(folder) -> str:
    """The one line when the shipped seeing agent's folder is not there."""
    return f"The pre-trained seeing agent is not installed: {folder} is missing (make seeing-agent makes it)."


def seeing_finished(episodes: int, more: int) -> str:
    """What the panel and the message line say when a watched agent has run all its episodes."""
    return f"The seeing agent ran {episodes} episode{'' if episodes == 1 else 's'}. Run {more} more (Space)."
