"""The train scene as a package: ``TrainController`` (the run, no pygame), ``TrainScene``
(widgets and events) and ``TrainPanel`` (drawing). The names of the old ``app.scenes.train``
module are importable from here."""
from app.scenes.train.controller import MAX_STEP_BUDGET_S, SPEEDS, STEP_BUDGET_S, TrainController
from app.scenes.train.family import DEFAULT_FAMILY, MAX_APP_FAMILY, load_family
from app.scenes.train.panel import SOURCE_LABELS, TERM_LABELS, TrainPanel
from app.scenes.train.scene import TrainScene, runs_root

__all__ = [
    "DEFAULT_FAMILY", "MAX_APP_FAMILY", "MAX_STEP_BUDGET_S", "SOURCE_LABELS", "SPEEDS", "STEP_BUDGET_S", "TERM_LABELS",
    "TrainController", "TrainPanel", "TrainScene", "load_family", "runs_root",
]
