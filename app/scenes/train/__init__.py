"""The train scene as a package: ``TrainController`` (the run, no pygame), ``TrainScene``
(widgets and events) and ``TrainPanel`` (drawing). The names of the old ``app.scenes.train``
module are importable from here; they load on first use, so importing the controller alone
(``app.scenes.train.controller``) never imports pygame. What the panel's text column says is
``readout``."""

from __future__ import annotations

from app.lazy import lazy_names

_WHERE = {
    "MAX_STEP_BUDGET_S": "controller",
    "SPEEDS": "controller",
    "STEP_BUDGET_S": "controller",
    "TrainController": "controller",
    "DEFAULT_FAMILY": "family",
    "MAX_APP_FAMILY": "family",
    "load_family": "family",
    "SOURCE_LABELS": "readout",
    "TERM_LABELS": "readout",
    "TrainPanel": "panel",
    "TrainScene": "scene",
    "runs_root": "scene",
}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
