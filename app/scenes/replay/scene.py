"""``ReplayScene``: test a saved run and replay its episodes against the shortest path.

Test episodes run through ``agents.evaluate.evaluate`` (argmax Q, epsilon 0, no A*) on a
worker thread so the window stays live; the results table lists every episode, and the
chosen one plays back with play / pause / step and a scrub bar: the agent's path in purple
against the static shortest path in red, as the paper's Figures 5-6.

The tests run on the run's own maze, or on the maze in the editor (the editor's "Test run…",
or the "Editor maze" button when an editor is open below): a ``local``-observation agent can
be tried on a maze it never saw; a network that cannot drive that maze is refused in a dialog.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pygame
import pygame_gui
import yaml
from pygame_gui.elements import UIHorizontalSlider, UISelectionList, UITextEntryLine

from agents.errors import AgentError
from agents.runs.evaluate import read_test_episodes
from agents.runs.folder import load_run, read_run_family
from app.scenes.base import Scene
from app.scenes.replay.keys import REPLAY_KEYS
from app.scenes.replay.panel import PLAY_SPEEDS, ReplayPanel
from app.scenes.replay.testing import ReplayTests
from app.ui.dialogs import app_wording
from app.ui.maze_view import SHORTEST, TRAIL, Viewport
from app.ui.panel import TextPanel
from app.ui.theme import SIZE_BODY, SIZE_SMALL, TEXT
from app.ui.wording import REASONS_SHORT, fmt_number
from sim.astar import shortest_path
from sim.maze import Maze

#: The maze switch says what it does: which maze the next tests run on.
MAZE_BUTTON_EDITOR = "Test on the editor's maze"
MAZE_BUTTON_OWN = "Test on the run's maze"
#: The same on a projector, where the side column is narrow (the tooltip says the rest).
MAZE_BUTTON_SHORT = ("Run's maze", "Editor's maze")
#: The episode list keeps at least this many rows in view (the text above it scrolls first).
MIN_LIST_ROWS = 4


class ReplayScene(ReplayTests, ReplayPanel, Scene):
    """Replay of a run's test episodes."""

    name = "replay"
    title = "replay view"

    def __init__(self, game, run_dir: str | Path, maze: Maze | None = None):
        """``maze``: test on this maze instead of the run's (``AgentError`` when the network cannot drive it)."""
        super().__init__(game)
        self.run_dir = Path(run_dir)
        self.run = load_run(self.run_dir)  # AgentError with a clear line for a bad folder
        try:
            self.family_spec = read_run_family(self.run_dir)  # a multi-maze run
        except (AgentError, OSError, ValueError, yaml.YAMLError):
            self.family_spec = None
        self.maze = self.run.maze
        if maze is not None and maze != self.run.maze:
            self.run.policy(maze)  # AgentError: trained on another size with position observations, ...
            self.maze = maze
        self.shortest = shortest_path(self.maze.walls, self.maze.start, self.maze.goal) or []
        self.summary: dict | None = None
        self.episodes: list[dict] = []
        self.selected = 0
        self.t = 0
        self.playing = False
        self.play_speed = 2
        self.accumulator = 0.0
        self.n_episodes = "20"
        self.test_seed = str(self.run.seed)
        self._thread: threading.Thread | None = None
        self._result = None
        self._error: str | None = None
        self._handoff = threading.Lock()
        self._done = self._closed = False
        self.panel = TextPanel(game.text, game.px(12))
        self.saved_note = "from test.json in the run folder"
        self.goal_rate = 0.0  # ReplayTests._summarise sets it with the episodes
        try:
            recorded = read_test_episodes(self.run_dir) if self.maze is self.run.maze else []
            if recorded and all(e.get("path") for e in recorded):
                self.episodes = recorded
                self.summary = {"source": "test_episodes.json", **self._read_summary()}
        except (OSError, ValueError):
            pass
        if self.episodes:
            self._summarise()

    def _read_summary(self) -> dict:
        """The run's ``test.json`` ({} when missing or unreadable)."""
        import json

        try:
            data = json.loads((self.run_dir / "test.json").read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            return {}
        return data if isinstance(data, dict) else {}

    # ------------------------------------------------------------------ which maze
    def editor_maze(self) -> Maze | None:
        """The valid maze of the editor open below this scene, if any."""
        scene = self.game.find_scene("editor")
        if scene is None or scene.model.problem():
            return None
        return scene.model.to_maze()

    @property
    def on_own_maze(self) -> bool:
        """True while the tests run on the run's own maze."""
        return self.maze is self.run.maze

    def set_maze(self, maze: Maze | None) -> bool:
        """Test on ``maze`` (``None``: the run's own); a network that cannot drive it is shown in a dialog."""
        if self.testing:
            self.game.notify("wait for the test episodes to finish", error=True)
            return False
        if maze is None or maze == self.run.maze:
            maze = self.run.maze
        else:
            try:
                self.run.policy(maze)
            except AgentError as exc:
                self.game.show_message(app_wording(str(exc)), title="Cannot test this run on that maze")
                return False
        self.maze = maze
        self.shortest = shortest_path(maze.walls, maze.start, maze.goal) or []
        self.episodes, self.summary = [], None
        self.selected, self.t, self.playing = 0, 0, False
        self.rebuild()
        self.game.notify(
            f"testing on {maze.name}"
            + ("" if self.on_own_maze else f" (the run was trained on {self.run.maze.name})")
        )
        return True

    def toggle_maze(self) -> None:
        """The maze button: the editor's maze, or back to the run's own."""
        if not self.on_own_maze:
            self.set_maze(None)
            return
        maze = self.editor_maze()
        if maze is None:
            self.game.notify(
                "no valid maze in the editor: build or open one there, then use its Test run…", error=True
            )
            return
        self.set_maze(maze)

    def select(self, index: int, from_table: bool = False) -> None:
        """Pick episode ``index`` for replay (from its first step)."""
        if not self.episodes:
            return
        self.selected = int(min(max(index, 0), len(self.episodes) - 1))
        self.t = 0
        self.accumulator = 0.0
        self.playing = True
        if not from_table:
            self.rebuild()  # the table highlights the new row; the scrub bar gets the new length
        elif self.active:
            self._rebuild_scrub()
        self._sync_slider()

    def _rebuild_scrub(self) -> None:
        rect = self.scrub.relative_rect
        self._widgets.remove(self.scrub)
        self.scrub.kill()
        self.scrub = self.add(
            UIHorizontalSlider(rect, 0, (0, max(self.length - 1, 1)), self.game.manager, click_increment=1)
        )
        if self.length <= 1:
            self.scrub.disable()

    @property
    def episode(self) -> dict | None:
        """The episode being replayed."""
        return self.episodes[self.selected] if self.episodes else None

    @property
    def length(self) -> int:
        """Number of positions in the replayed episode (steps + 1)."""
        return len(self.episode["path"]) if self.episode else 0

    def seek(self, t: int) -> None:
        """Jump to position ``t`` of the episode."""
        self.t = int(min(max(t, 0), max(self.length - 1, 0)))
        self._sync_slider()

    def _sync_slider(self) -> None:
        if self.active and getattr(self, "scrub", None) is not None and self.length > 1:
            if int(self.scrub.get_current_value()) != self.t:
                self.scrub.set_current_value(self.t)

    def play_pause(self) -> None:
        """Space."""
        if self.episode is None:
            return
        if self.t >= self.length - 1:
            self.seek(0)
        self.playing = not self.playing

    # ------------------------------------------------------------------ widgets
    def build(self) -> None:
        """Toolbar (test settings, playback, the maze switch), maze, scrub bar and the panel with its episode table."""
        g = self.game
        flow, pad, bh = self.toolbar()
        self.entries = {}
        self.label_pos = {}
        font = g.text.font(g.px(SIZE_BODY))
        # on a projector a short entry (five digits) keeps both on the first row
        entry_w = g.px(60 if self.projector else 90)
        for key, label, value in (
            ("episodes", "episodes", self.n_episodes),
            ("seed", "seed", self.test_seed),
        ):
            label_rect, entry_rect = flow.group([font.size(label)[0] + g.px(4), entry_w])
            self.label_pos[label] = label_rect.midleft
            self.entries[key] = self.add(UITextEntryLine(entry_rect, g.manager, initial_text=value))
        self.test_button = self.button(
            flow.next(self.button_width("Run tests")),
            "Run tests",
            self.run_tests,
            primary=True,
            tooltip="R: test episodes, ε = 0, no A*; saved as test.json",
        )
        self.play_button = self.button(
            flow.next(self.button_width("Pause")),
            "Pause" if self.playing else "Play",
            self.play_pause,
            tooltip="Space",
        )
        self.button(flow.next(self.button_width("< Step")), "< Step", lambda: self._step(-1), tooltip="Left")
        self.button(flow.next(self.button_width("Step >")), "Step >", lambda: self._step(1), tooltip="Right")
        if not self.projector:  # on a projector the speed is on + and − (the panel says so)
            self.button(flow.next(self.button_width("Speed")), "Speed", self.cycle_speed, tooltip="+ / −")
        labels = MAZE_BUTTON_SHORT if self.projector else (MAZE_BUTTON_OWN, MAZE_BUTTON_EDITOR)
        width = max(self.button_width(label) for label in labels)
        self.maze_button = self.button(
            flow.next(width),
            labels[0] if not self.on_own_maze else labels[1],
            self.toggle_maze,
            tooltip="test on the run's own maze (M)"
            if not self.on_own_maze
            else "test on the maze open in the editor (M)",
        )
        if self.on_own_maze and self.editor_maze() is None:
            self.maze_button.disable()
        if self.projector:  # the scrub bar heads the side column, so the maze keeps the whole height
            if flow.rect.right - flow.x < g.px(120):
                flow.newline()
            scrub_rect = flow.next(flow.rect.right - flow.x)
            top = flow.bottom + pad
            self.maze_rect, self.panel_rect = self.split_main(top, 420, 280)
        else:
            top = flow.bottom + pad
            self.maze_rect, self.panel_rect = self.split_main(top, 420, 280, bottom_reserve=bh + pad)
            scrub_rect = pygame.Rect(pad, self.maze_rect.bottom + pad, self.maze_rect.width, bh)
        self.scrub = self.add(
            UIHorizontalSlider(scrub_rect, self.t, (0, max(self.length - 1, 1)), g.manager, click_increment=1)
        )
        if self.length <= 1:
            self.scrub.disable()
        self.panel.begin(self.panel_rect)
        self._fill_panel()
        list_top = self.panel_rect.y + self._text_height()
        list_rect = pygame.Rect(
            self.panel_rect.x + g.px(10),
            list_top,
            self.panel_rect.width - g.px(20),
            self.panel_rect.bottom - list_top - g.px(10),
        )
        self.panel_text_rect = pygame.Rect(
            self.panel_rect.x, self.panel_rect.y, self.panel_rect.width, list_top - self.panel_rect.y
        )
        self.table_items = self._rows(list_rect.width - g.px(36))
        default = self.table_items[self.selected] if self.table_items else None
        self.table = self.add(
            UISelectionList(list_rect, self.table_items, g.manager, default_selection=default)
        )
        # whole rows only: the list's inside is a multiple of its row height (no row cut at the bottom)
        edge = (
            self.table.shadow_width * 2 + self.table.border_width["top"] + self.table.border_width["bottom"]
        )
        rows = max(1, (list_rect.height - edge) // self.table.list_item_height)
        if rows * self.table.list_item_height + edge != list_rect.height:
            self.table.set_dimensions((list_rect.width, rows * self.table.list_item_height + edge))
        if self.testing:
            self.test_button.disable()

    def list_row_height(self) -> int:
        """The height of one row of the episode list (the theme's font and its padding)."""
        return int(round(26 * self.game.ui_scale))  # as the theme's list_item_height

    def _text_height(self) -> int:
        """Height of the text above the episode list: all of it when the list keeps
        ``MIN_LIST_ROWS`` rows (or all its rows) below; else at least the lines a class looks for
        (the rest scrolls with the wheel)."""
        g, t = self.game, self.panel
        rows = max(1, min(MIN_LIST_ROWS, len(self.episodes)))
        room = self.panel_rect.height - rows * self.list_row_height() - g.px(10) - g.px(8)
        full = t.content_height()
        if full <= room:
            return full
        marker = g.text.font(t.marker_size or g.px(SIZE_SMALL)).get_linesize()
        return max(min(room, full), self.essential_height + marker)

    def _rows(self, width: int) -> list[str]:
        """The episode list's rows, each as wide as ``width`` at most: the long form when every
        row fits, else the short one (no word "reward"); a row is never cut."""
        font = self.game.text.font(self.game.px(16))
        for short in (False, True):
            rows = [self._row(i, e, short) for i, e in enumerate(self.episodes)]
            if all(font.size(row)[0] <= width for row in rows):
                break
        return rows

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn."""
        return Viewport.fit(self.maze_rect, self.maze.rows, self.maze.cols)

    @staticmethod
    def _row(i: int, e: dict, short: bool = False) -> str:
        reason = REASONS_SHORT.get(e["reason"], e["reason"])
        reward = fmt_number(e["reward"], 0)
        if short:
            return f"#{i + 1}  {reason}  {e['steps']} steps  {reward}"
        return f"#{i + 1:<3}  {reason:<10} {e['steps']:>4} steps  reward {reward}"

    def _step(self, delta: int) -> None:
        self.playing = False
        self.seek(self.t + delta)

    def cycle_speed(self) -> None:
        """Next playback speed."""
        self.play_speed = (self.play_speed + 1) % len(PLAY_SPEEDS)

    def faster(self) -> None:
        """+: the next speed up (the fastest stays)."""
        self.play_speed = min(self.play_speed + 1, len(PLAY_SPEEDS) - 1)

    def slower(self) -> None:
        """−: the next speed down (the slowest stays)."""
        self.play_speed = max(self.play_speed - 1, 0)

    def next_episode(self) -> None:
        """Down: replay the next test episode."""
        self.select(self.selected + 1)

    def previous_episode(self) -> None:
        """Up: replay the previous test episode."""
        self.select(self.selected - 1)

    def handle_event(self, event, consumed: bool) -> None:
        """Table selection, scrubbing and the replay keys."""
        if event.type == pygame_gui.UI_SELECTION_LIST_NEW_SELECTION and event.ui_element is self.table:
            if event.text in self.table_items:
                self.select(self.table_items.index(event.text), from_table=True)
        elif event.type == pygame_gui.UI_HORIZONTAL_SLIDER_MOVED and event.ui_element is self.scrub:
            self.playing = False
            self.t = int(min(max(round(event.value), 0), max(self.length - 1, 0)))
        elif event.type == pygame.MOUSEBUTTONDOWN and event.button == 1 and self._track_click(event.pos):
            pass
        elif event.type == pygame.MOUSEWHEEL:
            self.panel.on_wheel(pygame.mouse.get_pos(), event.y)
        elif event.type == pygame.KEYDOWN:
            REPLAY_KEYS.run(self, event.key, event.mod)

    def _track_click(self, pos) -> bool:
        """A click on the scrub bar's track (not its handle or arrows) jumps to that step."""
        scrub = getattr(self, "scrub", None)
        if scrub is None or not scrub.is_enabled or not scrub.rect.collidepoint(pos) or self.length <= 1:
            return False
        parts = [scrub.sliding_button, scrub.left_button, scrub.right_button]
        if any(b is not None and b.rect.collidepoint(pos) for b in parts):
            return False
        left = scrub.left_button.rect.right if scrub.left_button is not None else scrub.rect.x
        right = scrub.right_button.rect.left if scrub.right_button is not None else scrub.rect.right
        half = scrub.sliding_button.rect.width / 2 if scrub.sliding_button is not None else 0
        span = max(1.0, right - left - 2 * half)
        fraction = min(max((pos[0] - left - half) / span, 0.0), 1.0)
        self.playing = False
        self.seek(round(fraction * (self.length - 1)))
        return True

    def close(self) -> None:
        """Left for good: tests still running are kept in the run folder when they end."""
        self.close_tests()

    def update(self, dt: float) -> None:
        """Collect finished tests; advance the playback with a fixed-step accumulator."""
        self._collect()
        if self.playing and self.episode is not None:
            interval = 1.0 / PLAY_SPEEDS[self.play_speed]
            self.accumulator += dt
            while self.accumulator >= interval:
                self.accumulator -= interval
                if self.t >= self.length - 1:
                    self.playing = False
                    break
                self.t += 1
            self._sync_slider()

    # ------------------------------------------------------------------ drawing
    def draw(self, surface: pygame.Surface) -> None:
        """The maze, the shortest path, the agent's path so far, obstacles and agent at step t."""
        g, r = self.game, self.game.renderer
        self.play_button.set_text("Pause" if self.playing else "Play")
        vp = self.viewport
        r.draw_maze(surface, vp, self.maze.walls, self.maze.start, self.maze.goal)
        r.draw_path(surface, vp, self.shortest, SHORTEST, max(2, vp.cell // 8))
        ep = self.episode
        if ep is not None:
            path = ep["path"]
            r.draw_path(surface, vp, path[: self.t + 1], TRAIL, max(2, vp.cell // 6))
            obstacles = [trail[min(self.t, len(trail) - 1)] for trail in ep.get("obstacle_paths") or []]
            for trail in ep.get("obstacle_paths") or []:
                r.draw_path(
                    surface, vp, trail[: self.t + 1], (120, 104, 20), max(1, vp.cell // 14), dots=False
                )
            r.draw_ends(surface, vp, self.maze.start, self.maze.goal)
            if len(obstacles) != len(self.maze.obstacles):
                obstacles = None
            r.draw_obstacle_layer(surface, vp, self.maze, obstacles)
            r.draw_agent(surface, vp, tuple(path[self.t]))
        else:
            r.draw_ends(surface, vp, self.maze.start, self.maze.goal)
            r.draw_obstacle_layer(surface, vp, self.maze)
            r.draw_agent(surface, vp, self.maze.start)
        for label, pos in self.label_pos.items():
            g.text.draw(surface, label, pos, g.px(SIZE_BODY), TEXT, anchor="midleft")
        self._draw_panel(surface)

    def help_lines(self) -> list[tuple[str, str]]:
        """Replay keys."""
        return REPLAY_KEYS.help_lines()
