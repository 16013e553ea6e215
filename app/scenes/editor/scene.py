"""``EditorScene``: build a maze by hand or generate one, check it, save it, train on it.

Left-drag paints with the current tool (walls by default), right-drag erases. The Obstacle
tool places a dynamic obstacle with the chosen motion (or selects an existing one, whose
motion the menu then changes); the Waypoint tool adds patrol waypoints to the selected
obstacle. Validation runs after every change; an invalid maze cannot be trained, and the
panel says why. The keys are the table in ``app.scenes.editor.keys``.
"""

from __future__ import annotations

from pathlib import Path

import pygame

from app.scenes.base import Scene
from app.scenes.editor.actions import GENERATE_FIELDS, EditorActions
from app.scenes.editor.files import EditorFiles
from app.scenes.editor.keys import EDITOR_KEYS, TOOL_LABELS, TOOLS
from app.scenes.editor.model import EditorModel
from app.scenes.editor.panel import EditorPanel
from app.scenes.editor.search import EditorSearch
from app.scenes.editor.tools import MOTION_LABELS, EditorTools
from app.ui.layout import FlowLayout, rows_needed
from app.ui.maze_view import MOTION_LETTERS, SELECTED, SHORTEST, WAYPOINT, Viewport, patrol_cells
from app.ui.panel import TextPanel
from app.ui.theme import ACCENT
from app.ui.wording import SEEING_BUTTON, SEEING_TOOLTIP
from sim.constants import Cell
from sim.maze import Maze


class EditorScene(EditorActions, EditorTools, EditorPanel, EditorFiles, EditorSearch, Scene):
    """The maze editor."""

    name = "editor"
    title = "editor"

    def __init__(
        self, game, maze: Maze | None = None, path: str | Path | None = None, from_autosave: bool = False
    ):
        """``from_autosave``: the maze is the restored autosave (saving it removes the autosave)."""
        super().__init__(game)
        self.model = EditorModel(maze)
        self.path = Path(path) if path else None
        self.tool = "wall"
        self.motion = "random_walk"
        self.selected: Cell | None = None
        self.show_path = True
        self.stroke: int | None = None  # mouse button of the stroke in progress
        self.last_cell: Cell | None = None
        self.hover: Cell | None = None
        self.drag: str | Cell | None = None  # 'start', 'goal' or an obstacle's cell while one is dragged
        self.panel = TextPanel(game.text, game.px(12))
        self.form_values = {key: value for key, _, value in GENERATE_FIELDS}
        if maze is not None:
            self.form_values.update(
                rows=str(maze.rows), cols=str(maze.cols), obstacles=str(len(maze.obstacles))
            )
            if maze.seed is not None:
                self.form_values["seed"] = str(maze.seed)
        self.status_problem: str | None = None
        self.status_path: list[Cell] | None = None
        # The maze the last autosave wrote; a maze opened from a file, or a blank one, is not worth one until edited.
        self._autosaved: Maze | None = self.model.to_maze() if (maze is None or path is not None) else None
        self.owns_autosave = from_autosave
        if maze is None or path is not None:
            self.mark_saved()  # a blank grid or a file as it is on disk: nothing to lose yet
        self._revalidate()

    # ------------------------------------------------------------------ layout
    def build(self) -> None:
        """Toolbar, then the maze and the side panel headed by the tool palette, for the window size and UI scale."""
        g, keys = self.game, EDITOR_KEYS
        flow, pad, bh = self.toolbar()
        for label, action in (
            ("Undo", "undo"),
            ("Redo", "redo"),
            ("Validate", "validate"),
            ("Generate…", "open_generate"),
            ("Open…", "open_dialog"),
            ("Save…", "save_dialog"),
        ):
            if self.projector and label in ("Redo", "Validate"):
                continue  # on their keys (Ctrl+Y, V): the panel says live whether the maze is valid
            button_rect = flow.next(self.button_width(label))
            self.button(button_rect, label, getattr(self, action), tooltip=keys.tooltip(action))
        # (label, action, its key or "", what it does)
        rare = (
            (
                "Test run…",
                self.test_run_dialog,
                "",
                "test a saved run (a local-observation agent) on this maze",
            ),
            (
                "Train after…",
                self.train_after_dialog,
                "",
                "train this maze after a saved run: its agent goes on from that run's network",
            ),
            (SEEING_BUTTON, self.seeing_agent, keys.key_name("seeing_agent"), SEEING_TOOLTIP),
        )
        # on a projector the toolbar keeps to two rows: the three least used buttons go behind More…
        widths = [self.button_width(label) for label in ("Train", *(r[0] for r in rare), "A* search")]
        row = (flow.y - flow.rect.y) // (bh + flow.gap)  # the toolbar's row so far, from 0
        fold = (
            self.projector and row + rows_needed(flow.rect.width, widths, flow.gap, flow.x - flow.rect.x) > 2
        )
        self.train_button = self.button(
            flow.next(self.button_width("Train")),
            "Train",
            self.train,
            tooltip=keys.tooltip("train"),
            primary=True,
        )
        for label, action, key, what in () if fold else rare:
            self.button(
                flow.next(self.button_width(label)), label, action, tooltip=f"{key}: {what}" if key else what
            )
        self.search_button = self.button(
            flow.next(self.button_width("A* search")),
            "A* search",
            self.toggle_search,
            tooltip=keys.tooltip("toggle_search"),
        )
        self.more_button = None
        if fold:
            self.more_button = self.button(
                flow.next(self.button_width("More…")),
                "More…",
                # each button says here what it does: behind More… there is no tooltip to hover
                lambda: self.game.ask(
                    "More for this maze:\n"
                    + "\n".join(
                        f"{label}{f' ({key})' if key else ''}: {what}" for label, _, key, what in rare
                    ),
                    [(label, action) for label, action, _, _ in rare] + [("Cancel", None)],
                    title="More",
                    primary=None,
                ),
                tooltip=", ".join(label for label, _, _, _ in rare),
            )
        if self.search is not None:
            self.search_button.select()
        top = flow.bottom + pad
        self.maze_rect, self.panel_rect = self.split_main(top, 340, 260)
        # the tool palette heads the side panel, so the toolbar keeps to two rows at 2x
        inner = self.panel_rect.inflate(-2 * g.px(10), 0)
        palette = FlowLayout(pygame.Rect(inner.x, inner.y + g.px(10), inner.width, inner.height), bh, g.px(6))
        self.tool_buttons = {}
        for tool in TOOLS:
            label = TOOL_LABELS[tool]
            self.tool_buttons[tool] = self.button(
                palette.next(self.button_width(label)),
                label,
                lambda t=tool: self.set_tool(t),
                tooltip=keys.tooltip("set_tool", tool),
            )
        motion_w = max(g.text.font(g.px(16)).size(label)[0] for label in MOTION_LABELS.values()) + g.px(56)
        self.motion_menu = self.motion_widget(self.motion, palette.next(motion_w))
        self.panel_text_top = palette.bottom + g.px(4)
        self.update_tool_buttons()

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn (fits the maze area)."""
        return Viewport.fit(self.maze_rect, self.model.rows, self.model.cols)

    def _changed(self) -> None:
        self._revalidate()

    def _revalidate(self) -> None:
        self.status_problem = self.model.problem()
        self.status_path = None if self.status_problem else self.model.shortest_path()

    # ------------------------------------------------------------------ per frame
    def update(self, dt: float) -> None:
        """The A* search animation, if it is on."""
        self.update_search(dt)

    def handle_event(self, event, consumed: bool) -> None:
        """Mouse painting and the editor's keys (``EDITOR_KEYS``)."""
        if self.mouse_event(event, consumed):
            return
        if event.type == pygame.KEYDOWN:
            EDITOR_KEYS.run(self, event.key, event.mod)

    def draw(self, surface: pygame.Surface) -> None:
        """The grid, obstacles, patrol routes (the cells they really walk), the A* path and the side panel."""
        m, r = self.model, self.game.renderer
        vp = self.viewport
        r.draw_maze(surface, vp, m.walls, m.start, m.goal)
        if self.search is not None:  # the search draws its own path when it reaches the goal
            self.search.draw(r, surface, vp)
            r.draw_ends(surface, vp, m.start, m.goal)
        elif self.show_path and self.status_path:
            r.draw_path(surface, vp, self.status_path, SHORTEST)
            r.draw_ends(surface, vp, m.start, m.goal)
        for cell, (_motion, waypoints) in m.obstacles.items():
            if waypoints:
                r.draw_path(
                    surface,
                    vp,
                    patrol_cells(m.walls, cell, waypoints),
                    WAYPOINT,
                    max(1, vp.cell // 12),
                    dots=False,
                )
                for w in waypoints:
                    r.draw_ring(surface, vp, w, WAYPOINT)
        r.draw_obstacles(surface, vp, list(m.obstacles))
        for cell, (motion, _) in m.obstacles.items():
            if vp.cell >= 20:
                r.draw_letter(surface, vp, cell, MOTION_LETTERS[motion], (40, 34, 0))
        if self.selected is not None:
            r.draw_outline(surface, vp, self.selected, SELECTED)
        if self.hover is not None:
            r.draw_outline(surface, vp, self.hover, ACCENT, 2)
        self._draw_panel(surface)

    def help_lines(self) -> list[tuple[str, str]]:
        """Editor keys."""
        return EDITOR_KEYS.help_lines()
