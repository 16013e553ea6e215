"""The algorithms the program trains, in one table: what each one is and how it is shown.

Every part that needs to know an algorithm — the settings (its defaults), the trainers (its
family, its DQN target), the study (packing, cost, report order), the reports and the app
(its names, the menu, the panel's sentence) — reads it here, so a new algorithm of a family the
program already runs is one ``Algorithm`` entry (docs/algorithm.md, section 8).

The DQN family differs only by these values (docs/algorithm.md, sections 4, 5 and 8):

| algo      | reward   | guidance_p | target     |
|-----------|----------|------------|------------|
| ddqna     | shaped   | 0.5        | Double DQN |
| ddqn-star | shaped   | 0.0        | Double DQN |
| ddqn      | standard | 0.0        | Double DQN |
| dqn       | standard | 0.0        | DQN        |

``dqn`` is ``ddqn`` without the Double (Mnih et al. 2015: the target network both picks and
rates the next move, ``max_a Q_target(s', a)``). It ablates the "Double" alone, so it keeps the
plain baseline's standard reward (-1 a step) and no A*: set against ``ddqn`` it differs only in
its target.
"""

from __future__ import annotations

from dataclasses import dataclass

from agents.errors import AgentError

#: The families: ``dqn`` runs are trained by ``agents.learning.trainer`` (stacked, with
#: checkpoints); ``sb3`` runs by Stable-Baselines3 (``agents.baselines.sb3``).
FAMILIES = ("dqn", "sb3")


@dataclass(frozen=True)
class Algorithm:
    """One trainable algorithm: its id, family, defaults and names."""

    name: str
    """The id files and the command line use (``run.yaml``'s ``algo``)."""
    family: str
    """'dqn' (this program's stacked trainer) or 'sb3' (Stable-Baselines3)."""
    reward: str
    """Its default reward: 'shaped' (paper Eq. 1) or 'standard' (-1 a step)."""
    guidance_p: float
    """Its default A* probability p (paper Eq. 5); 0: no A* guidance."""
    double: bool
    """DQN family: the Double DQN target (the online network picks the next move, the target
    network rates it; paper Eq. 4) rather than DQN's max over the target network."""
    label: str
    """Its short name in tables and reports ("DDQN*")."""
    long_name: str
    """Its name on screen ("DDQN* (DDQN, shaped reward, no A*)")."""
    menu_label: str
    """Its name where room is tight (the app's algorithm menu)."""
    explained: str
    """One sentence on how it picks its training moves (the app's panel); '' for SB3."""
    steps_guess: float
    """Rough env steps per training episode (blocked_move stay), only to start a study's
    longest jobs first."""

    @property
    def guided(self) -> bool:
        """Whether it trains with A* guidance by default."""
        return self.guidance_p > 0


#: Every algorithm, in report order (the paper's method first, then its ablations, then SB3).
#: Step guesses: ddqna from the committed paper study; the others from single runs on env-01.
ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm(
            "ddqna",
            "dqn",
            reward="shaped",
            guidance_p=0.5,
            double=True,
            label="DDQNA",
            long_name="DDQNA (DDQN + A* guidance)",
            menu_label="DDQNA (+A*)",
            explained="while training, some moves come from A* (probability p), some are random (ε)",
            steps_guess=20.0,
        ),
        Algorithm(
            "ddqn-star",
            "dqn",
            reward="shaped",
            guidance_p=0.0,
            double=True,
            label="DDQN*",
            long_name="DDQN* (DDQN, shaped reward, no A*)",
            menu_label="DDQN*",
            explained="while training, some moves are random (ε); no A* help",
            steps_guess=50.0,
        ),
        Algorithm(
            "ddqn",
            "dqn",
            reward="standard",
            guidance_p=0.0,
            double=True,
            label="DDQN",
            long_name="DDQN (plain Double DQN)",
            menu_label="DDQN",
            explained="while training, some moves are random (ε); −1 a step, no A* help",
            steps_guess=115.0,
        ),
        Algorithm(
            "dqn",
            "dqn",
            reward="standard",
            guidance_p=0.0,
            double=False,
            label="DQN",
            long_name="DQN (no Double: max over the target network)",
            menu_label="DQN",
            explained="while training, some moves are random (ε); −1 a step, no A* help, no Double",
            steps_guess=115.0,
        ),
        Algorithm("ppo", "sb3", "standard", 0.0, False, "PPO", "PPO", "PPO", "", steps_guess=40.0),
        Algorithm("a2c", "sb3", "standard", 0.0, False, "A2C", "A2C", "A2C", "", steps_guess=80.0),
    )
}
#: The algorithm when neither a flag nor a settings file names one.
DEFAULT_ALGO = "ddqna"
#: The paper's method: the reports set it against the paper's own tables.
PAPER_METHOD = "ddqna"
#: The paper's two ablations as (with, without) pairs: A* guidance (both with the shaped
#: reward) and the shaped reward (both without A*). The reports compare these pairs.
GUIDANCE_PAIR = (PAPER_METHOD, "ddqn-star")
SHAPING_PAIR = ("ddqn-star", "ddqn")


def names(family: str | None = None) -> tuple[str, ...]:
    """The algorithm ids in report order, all or of one family."""
    return tuple(a.name for a in ALGORITHMS.values() if family is None or a.family == family)


def known(name: object) -> bool:
    """Whether ``name`` is an algorithm's name (a value read from a file may be any YAML value)."""
    return isinstance(name, str) and name in ALGORITHMS


def algorithm(name: str) -> Algorithm:
    """The entry of ``name``; ``AgentError`` naming the known ones for any other."""
    if not known(name):
        raise AgentError(f"unknown algo {name!r}; use one of {', '.join(ALGORITHMS)}")
    return ALGORITHMS[name]


def is_dqn(name: str) -> bool:
    """Whether ``name`` is a DQN-family algorithm (trained by this program's trainer)."""
    return known(name) and ALGORITHMS[name].family == "dqn"


def label(name: str) -> str:
    """The short name of ``name`` ("DDQN*"), or ``name`` itself when it is no algorithm."""
    return ALGORITHMS[name].label if known(name) else name


def report_order(cells) -> list[str]:
    """``cells`` (algorithm ids, or a study's cells such as ``ddqna obs=onehot``) in report
    order: by algorithm, each one's plain cell before its variants (sorted); cells of no known
    algorithm last, sorted."""
    order = {name: i for i, name in enumerate(ALGORITHMS)}

    def key(cell: str) -> tuple[int, bool, str]:
        algo = cell.partition(" ")[0]
        return (order.get(algo, len(order)), cell != algo, cell)

    return sorted(set(cells), key=key)


def listed(family: str | None = None) -> str:
    """The ids as a sentence for help texts and messages: 'ddqna, ddqn-star, ... or a2c'."""
    ids = names(family)
    return ", ".join(ids[:-1]) + f" or {ids[-1]}" if len(ids) > 1 else ids[0]
