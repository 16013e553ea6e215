"""The replay scene's test episodes: run on a worker thread so the window stays live, then kept
in the run folder (``ReplayTests``, a mixin of ``ReplayScene``; what it needs of the scene is
``ReplayTestsHost``)."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from pygame_gui.elements import UITextEntryLine

from agents.errors import AgentError
from agents.runs.evaluate import EvaluationResult, evaluate, write_test_json
from agents.runs.folder import LoadedRun
from app.ui.dialogs import app_wording
from sim.maze import Maze

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

MAX_TEST_EPISODES = 1000


class ReplayTestsHost(Protocol):
    """What ``ReplayTests`` needs of the scene it is mixed into (``ReplayScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    active: bool
    run: LoadedRun
    run_dir: Path
    #: the maze the tests run on
    maze: Maze
    #: the Episodes and Seed entries, and their values while the scene is not on screen
    entries: dict[str, UITextEntryLine]
    n_episodes: str
    test_seed: str
    #: the results, what the panel says of where they were kept
    episodes: list[dict]
    summary: dict | None
    goal_rate: float
    saved_note: str
    #: the worker thread and what it leaves (the scene starts them empty)
    _thread: threading.Thread | None
    _result: EvaluationResult | None
    _error: str | None
    #: guards the hand-over between the worker and a scene closed while it runs: whether the
    #: worker is done, and whether the scene is gone (then the worker keeps the results itself)
    _handoff: threading.Lock
    _done: bool
    _closed: bool

    @property
    def on_own_maze(self) -> bool: ...

    def select(self, index: int, from_table: bool = False) -> None: ...


class ReplayTests:
    """Run tests: N episodes with epsilon 0 and no A*, the results saved as test.json."""

    @property
    def testing(self: ReplayTestsHost) -> bool:
        """True while test episodes run."""
        return self._thread is not None

    def run_tests(self: ReplayTestsHost) -> None:
        """Run N test episodes (epsilon 0, no A*) on a worker thread."""
        if self.testing:
            return
        try:
            n = int(self.entries["episodes"].get_text()) if self.active else int(self.n_episodes)
            seed = int(self.entries["seed"].get_text()) if self.active else int(self.test_seed)
        except ValueError:
            self.game.notify("episodes and seed must be whole numbers", error=True)
            return
        if not 1 <= n <= MAX_TEST_EPISODES:
            self.game.notify(f"episodes must be between 1 and {MAX_TEST_EPISODES}", error=True)
            return
        self.n_episodes, self.test_seed = str(n), str(seed)
        try:
            policy = self.run.policy(self.maze)
        except AgentError as exc:  # the network does not fit this maze (size, observation)
            self.game.show_message(app_wording(str(exc)), title="Cannot test this run")
            return
        cfg = self.run.config

        def work():
            try:
                self._result = evaluate(
                    policy,
                    self.maze,
                    episodes=n,
                    seed=seed,
                    algo=self.run.algo,
                    reward=cfg.reward,
                    **cfg.env_options(),
                )
            except Exception as exc:  # shown in the window; the thread must not die silently
                self._error = f"{type(exc).__name__}: {exc}"
            with self._handoff:
                self._done, closed = True, self._closed
            if closed:  # the replay was left before its tests ended: keep them all the same
                self._keep_quietly()

        self._result = self._error = None
        self._done = False
        self._thread = threading.Thread(target=work, name="replay-tests", daemon=True)
        self._thread.start()

    def wait_for_tests(self: ReplayTestsHost, timeout: float = 60.0) -> None:
        """Block until the test thread is done (tests, the benchmark)."""
        if self._thread is not None:
            self._thread.join(timeout)
        self._collect()

    def close_tests(self: ReplayTestsHost) -> None:
        """The scene is closed: tests still running are kept in the run folder when they end
        (by their worker), tests that ended but were not collected yet are kept now."""
        with self._handoff:
            self._closed = True
            uncollected = self._thread is not None and self._done
        if uncollected:
            self._keep_quietly()

    def _keep_quietly(self: ReplayTestsHost) -> None:
        """Write the finished tests to the run folder with no window to speak in (a closed scene)."""
        if self._error or self._result is None or not self.on_own_maze:
            return
        try:
            write_test_json(self.run_dir, self._result.summary, self._result.episodes)
        except OSError:
            pass  # the run folder went away or the disk is full; nobody is left to tell

    def _collect(self: ReplayTestsHost) -> None:
        if self._thread is None or self._thread.is_alive():
            return
        self._thread = None
        if self._error:
            self.game.show_message(f"testing failed: {self._error}", title="Testing failed")
            return
        self.episodes = self._result.episodes
        self.summary = self._result.summary
        self._summarise()
        self._save_results()
        self.select(0)

    def _save_results(self: ReplayTestsHost) -> None:
        """Keep the tests: ``test.json`` and ``test_episodes.json`` in the run folder (atomic writes).

        Tests on another maze (the editor's) are not the run's own results and are not written."""
        if not self.on_own_maze:
            self.saved_note = "on another maze: not saved in the run folder"
            return
        try:
            write_test_json(self.run_dir, self.summary, self.episodes)
        except OSError as exc:
            self.saved_note = "not saved"
            self.game.notify(f"cannot save the test results: {exc.strerror or exc}", seconds=8, error=True)
            return
        self.saved_note = "saved to test.json and test_episodes.json"
        self.game.notify(f"test results saved in {self.run_dir}")

    def _summarise(self: ReplayTestsHost) -> None:
        goals = sum(e["reason"] == "goal" for e in self.episodes)
        self.goal_rate = goals / len(self.episodes) if self.episodes else 0.0
