"""``EditorScene``: build a maze by hand or generate one, check it, save it, train on it.

Left-drag paints with the current tool (walls by default), right-drag erases. The Obstacle
tool places a dynamic obstacle with the chosen motion (or selects an existing one, whose
motion the menu then changes); the Waypoint tool adds patrol waypoints to the selected
obstacle. Validation runs after every change; an invalid maze cannot be trained, and the
panel says why.
"""

from __future__ import annotations

from pathlib import Path

import pygame
import pygame_gui

from app.editing import EditorModel, bresenham
from app.scenes.base import Scene
from app.scenes.editor_files import EditorFiles
from app.scenes.editor_search import CLOSED, FRONTIER, EditorSearch
from app.ui.forms import Field, FormWindow, WideDropDown
from app.ui.layout import FlowLayout
from app.ui.maze_view import LEGEND, MOTION_LETTERS, SELECTED, SHORTEST, WAYPOINT, Viewport, patrol_cells
from app.ui.panel import TextPanel, draw_panel
from app.ui.text import fit_text
from app.ui.theme import ACCENT, BAD, GOOD, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM
from app.ui.wording import cell_name
from sim.constants import Cell
from sim.generate import DEFAULT_DENSITY, generate_maze
from sim.maze import MOTIONS, Maze, MazeError

TOOLS = ("wall", "erase", "start", "goal", "obstacle", "waypoint")
TOOL_LABELS = {
    "wall": "Wall",
    "erase": "Erase",
    "start": "Start",
    "goal": "Goal",
    "obstacle": "Obstacle",
    "waypoint": "Waypoint",
}
TOOL_KEYS = {
    pygame.K_1: "wall",
    pygame.K_2: "erase",
    pygame.K_3: "start",
    pygame.K_4: "goal",
    pygame.K_5: "obstacle",
    pygame.K_6: "waypoint",
}
#: The motion menu's words; each starts like its letter on the obstacle (R, P, F).
MOTION_LABELS = {"random_walk": "random walk", "patrol": "patrol", "static": "fixed (does not move)"}
GENERATE_FIELDS = (
    ("rows", "Rows", "12"),
    ("cols", "Cols", "12"),
    ("density", "Density", f"{DEFAULT_DENSITY:g}"),
    ("obstacles", "Obstacles", "1"),
    ("seed", "Seed", "0"),
)


class EditorScene(EditorFiles, EditorSearch, Scene):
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
        g = self.game
        flow, pad, bh = self.toolbar()
        for label, command, tip in (
            ("Undo", self.undo, "Ctrl+Z"),
            ("Redo", self.redo, "Ctrl+Y"),
            ("Validate", self.validate, "V"),
            ("Generate…", self.open_generate, "G: a random maze, or a blank grid"),
            ("Open…", self.open_dialog, "Ctrl+O"),
            ("Save…", self.save_dialog, "Ctrl+S"),
        ):
            if self.projector and label in ("Redo", "Validate"):
                continue  # on their keys (Ctrl+Y, V): the panel says live whether the maze is valid
            self.button(flow.next(self.button_width(label)), label, command, tooltip=tip)
        self.train_button = self.button(
            flow.next(self.button_width("Train")), "Train", self.train, tooltip="T", primary=True
        )
        self.button(
            flow.next(self.button_width("Test run…")),
            "Test run…",
            self.test_run_dialog,
            tooltip="test a saved run (a local-observation agent) on this maze",
        )
        self.search_button = self.button(
            flow.next(self.button_width("A* search")),
            "A* search",
            self.toggle_search,
            tooltip="S: watch A* search, step by step",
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
                tooltip=f"key {TOOLS.index(tool) + 1}",
            )
        motion_w = max(g.text.font(g.px(16)).size(label)[0] for label in MOTION_LABELS.values()) + g.px(56)
        self.motion_menu = self.add(
            WideDropDown(
                [MOTION_LABELS[m] for m in MOTIONS],
                MOTION_LABELS[self.motion],
                palette.next(motion_w),
                g.manager,
            )
        )
        self.panel_text_top = palette.bottom + g.px(4)
        self.update_tool_buttons()

    def open_generate(self) -> None:
        """The Generate window: rows, cols, density, obstacles, seed; Generate or a blank grid."""
        if self.model.seed is not None:
            self.form_values["seed"] = str(
                self.model.seed
            )  # the seed of the maze on screen (its name ends -s<seed>)
        fields = [Field(key, label, self.form_values[key]) for key, label, _ in GENERATE_FIELDS]
        self.game.open_window(
            FormWindow(
                self.game,
                "Generate a maze",
                fields,
                [
                    ("Generate", self.generate_from),
                    ("Blank grid", self.blank_from),
                    ("Cancel", lambda v: None),
                ],
                entry_width=110,
            )
        )

    def generate_from(self, values: dict[str, str]):
        """Generate with the form's ``values``; a bad value keeps the window open."""
        self.form_values.update({k: v.strip() for k, v in values.items()})
        return None if self.generate() else False

    def blank_from(self, values: dict[str, str]):
        """A blank grid of the form's rows and cols; a bad value keeps the window open."""
        self.form_values.update({k: v.strip() for k, v in values.items()})
        return None if self.blank_from_form() else False

    def update_tool_buttons(self) -> None:
        """Show the current tool as pressed."""
        for tool, button in getattr(self, "tool_buttons", {}).items():
            if tool == self.tool:
                button.select()
            else:
                button.unselect()

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn (fits the maze area)."""
        return Viewport.fit(self.maze_rect, self.model.rows, self.model.cols)

    # ------------------------------------------------------------------ actions
    def set_tool(self, tool: str) -> None:
        """Choose the left-button tool."""
        self.tool = tool
        self.update_tool_buttons()

    def _changed(self) -> None:
        self._revalidate()

    def _revalidate(self) -> None:
        self.status_problem = self.model.problem()
        self.status_path = None if self.status_problem else self.model.shortest_path()

    def undo(self) -> None:
        """Ctrl+Z."""
        if self.model.undo():
            self._after_restore()
        else:
            self.game.notify("nothing to undo")

    def redo(self) -> None:
        """Ctrl+Y."""
        if self.model.redo():
            self._after_restore()
        else:
            self.game.notify("nothing to redo")

    def _after_restore(self) -> None:
        if self.selected not in self.model.obstacles:
            self.selected = None
        self._revalidate()

    def validate(self) -> None:
        """Check the maze: draw its A* path, or say why there is none."""
        self._revalidate()
        self.show_path = True
        if self.status_problem:
            self.game.notify(f"invalid: {self.status_problem}", seconds=8, error=True)
        else:
            self.game.notify(f"valid: the shortest path has {len(self.status_path) - 1} steps")

    def _read_form(self) -> dict:
        values = self.form_values
        try:
            out = {
                "rows": int(values["rows"]),
                "cols": int(values["cols"]),
                "density": float(values["density"]),
                "obstacles": int(values["obstacles"]),
                "seed": int(values["seed"]),
            }
        except ValueError:
            raise MazeError(
                "the generate fields need whole numbers (rows, cols, obstacles, seed) and a density like 0.25"
            ) from None
        return out

    def generate(self) -> bool:
        """Generate a random solvable maze from the form's settings (undoable); False when they are bad."""
        try:
            form = self._read_form()
            maze = generate_maze(
                form["rows"],
                form["cols"],
                density=form["density"],
                n_dynamic=form["obstacles"],
                seed=form["seed"],
            )
        except (MazeError, ValueError) as exc:
            self.game.notify(f"cannot generate: {exc}", seconds=8, error=True)
            return False
        self.model.load(maze)
        self.selected = None
        self.path = None
        self._revalidate()
        self.game.notify(f"generated {maze.name}")
        return True

    def blank_from_form(self) -> bool:
        """An empty grid of the form's rows and cols (undoable); False when they are bad."""
        try:
            form = self._read_form()
            self.model.blank(form["rows"], form["cols"])
        except MazeError as exc:
            self.game.notify(f"cannot make a blank maze: {exc}", seconds=8, error=True)
            return False
        self.selected = None
        self.path = None
        self._revalidate()
        return True

    def train(self) -> None:
        """Open the train scene on this maze; an invalid maze is refused with the reason."""
        problem = self.model.problem()
        if problem:
            self.game.notify(f"cannot train: {problem}", seconds=10, error=True)
            return
        g, maze = self.game, self.model.to_maze()
        kept = g.kept_training  # the training left with Back, if any
        same = kept is not None and not kept.family and kept.base_maze == maze

        def start_new() -> None:
            g.kept_training = None
            g.open_scene("train", maze=maze)

        def save_then_new() -> None:
            if g.save_training(kept) is not None:
                start_new()

        if kept is None or (not same and not kept.unsaved()):
            start_new()
            return
        choices = [("Continue it", lambda: g.open_scene("train", controller=kept))] if same else []
        if kept.unsaved():
            choices += [("Save it, start new", save_then_new), ("Discard it, start new", start_new)]
        else:
            choices += [("Start a new run", start_new)]
        where = "on this maze" if same else "on another maze"
        saved = "It is not saved." if kept.unsaved() else "It is saved."
        g.ask(
            f"There is a training {where}: {kept.describe()}. {saved}",
            choices + [("Cancel", None)],
            title="Train again",
        )

    def test_run_dialog(self) -> None:
        """Pick a run folder to test on this maze."""
        if self.status_problem:
            self.game.notify(f"cannot test on an invalid maze: {self.status_problem}", seconds=8, error=True)
            return
        runs = self.game.runs_dir
        self.game.open_file_dialog(
            "Test a run on this maze: pick its folder",
            self.test_run_path,
            initial=runs if runs.is_dir() else None,
            directories=True,
        )

    def test_run_path(self, path: Path) -> None:
        """Open the run folder ``path`` in the replay scene, testing on this maze; problems get a dialog."""
        path = Path(path)
        if path.is_file():
            path = path.parent
        problem = self.model.problem()
        if problem:
            self.game.notify(f"cannot test on an invalid maze: {problem}", seconds=8, error=True)
            return
        self.game.try_open_scene(
            "replay", "Cannot test this run here", run_dir=path, maze=self.model.to_maze()
        )

    # ------------------------------------------------------------------ mouse
    def apply_tool(self, cell: Cell, button: int) -> bool:
        """Apply the tool of ``button`` (1 left, 3 right) to ``cell``; True if the maze changed."""
        m = self.model
        if button == 3:
            if cell == self.selected:
                self.selected = None
            return m.erase(cell)
        tool = self.tool
        if tool == "wall":
            return m.paint_wall(cell)
        if tool == "erase":
            return m.erase(cell)
        if tool == "start":
            return m.set_start(cell)
        if tool == "goal":
            return m.set_goal(cell)
        if tool == "obstacle":
            if cell in m.obstacles:
                self.selected = cell
                self._show_motion(m.obstacles[cell][0])
                return False
            if m.place_obstacle(cell, self.motion):
                self.selected = cell
                return True
            return False
        if tool == "waypoint":
            if self.selected is None:
                self.game.notify(
                    "select an obstacle first (Obstacle tool, click it), then click its waypoints", error=True
                )
                return False
            changed = m.add_waypoint(self.selected, cell)
            if changed:
                self._show_motion("patrol")
            return changed
        return False

    def _start_drag(self, cell: Cell) -> bool:
        """A left press on the start, the goal or an obstacle picks it up (not with Erase or Waypoint)."""
        m = self.model
        if self.tool in ("erase", "waypoint"):
            return False
        if cell == m.start:
            self.drag = "start"
        elif cell == m.goal:
            self.drag = "goal"
        elif cell in m.obstacles:
            self.drag = cell
            self.selected = cell
            self._show_motion(m.obstacles[cell][0])
        else:
            return False
        m.begin()  # the whole drag is one undo step
        return True

    def _drag_to(self, cell: Cell) -> None:
        """Move what is dragged onto ``cell`` when it is free (walls are never erased by a drag)."""
        m = self.model
        if not m.free(cell):
            return
        if self.drag == "start":
            m.set_start(cell)
        elif self.drag == "goal":
            m.set_goal(cell)
        elif m.move_obstacle(self.drag, cell):
            self.drag = self.selected = cell
        self._changed()

    def choose_motion(self, motion: str) -> None:
        """The motion menu: what new obstacles get; the selected obstacle follows only when it stays
        valid (a patrol needs waypoints: it becomes one with the Waypoint tool, never without them)."""
        self.motion = motion
        m, cell = self.model, self.selected
        if cell is None or cell not in m.obstacles or m.obstacles[cell][0] == motion:
            return
        current, waypoints = m.obstacles[cell]
        if motion == "patrol" and not waypoints:
            self.game.notify(
                f"new obstacles: patrol. The selected obstacle stays {MOTION_LABELS[current]}: "
                "to make it patrol, click its route with the Waypoint tool (key 6)",
                seconds=8,
            )
            return
        m.begin()
        m.set_motion(cell, motion)
        m.end()
        self._changed()
        self.game.notify(f"the selected obstacle is now {MOTION_LABELS[motion]}")

    def _show_motion(self, motion: str) -> None:
        self.motion = motion
        if self.active:
            self.motion_menu.kill()
            rect = self.motion_menu.relative_rect
            self._widgets.remove(self.motion_menu)
            self.motion_menu = self.add(
                WideDropDown(
                    [MOTION_LABELS[m] for m in MOTIONS], MOTION_LABELS[motion], rect, self.game.manager
                )
            )

    def _stroke_to(self, cell: Cell) -> None:
        cells = [cell] if self.last_cell is None else bresenham(self.last_cell, cell)
        painting = self.stroke == 3 or self.tool in ("wall", "erase")
        changed = False
        for c in cells if painting else [cell]:
            changed |= self.apply_tool(c, self.stroke)
        self.last_cell = cell
        if changed:
            self._changed()

    def update(self, dt: float) -> None:
        """The A* search animation, if it is on."""
        self.update_search(dt)

    def handle_event(self, event, consumed: bool) -> None:
        """Mouse painting and the editor's keys."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED and event.ui_element is self.motion_menu:
            self.choose_motion({v: k for k, v in MOTION_LABELS.items()}.get(event.text, "random_walk"))
            return
        if event.type == pygame.MOUSEMOTION:
            self.hover = self.viewport.cell_at(event.pos) if self.maze_rect.collidepoint(event.pos) else None
            if self.drag is not None and self.hover is not None:
                self._drag_to(self.hover)
            elif (
                self.stroke is not None
                and self.hover is not None
                and (self.stroke == 3 or self.tool in ("wall", "erase"))
            ):
                self._stroke_to(self.hover)
        elif event.type == pygame.MOUSEBUTTONDOWN and event.button in (1, 3) and not consumed:
            if self.stroke is None and self.drag is None and self.maze_rect.collidepoint(event.pos):
                cell = self.viewport.cell_at(event.pos)
                if cell is not None and event.button == 1 and self._start_drag(cell):
                    return
                if cell is not None:
                    self.stroke = event.button
                    self.last_cell = None
                    self.model.begin()
                    self._stroke_to(cell)
        elif event.type == pygame.MOUSEBUTTONUP and self.drag is not None and event.button == 1:
            self.drag = None
            self.model.end()
            self._changed()
        elif event.type == pygame.MOUSEBUTTONUP and event.button == self.stroke:
            self.stroke = None
            self.last_cell = None
            self.model.end()
        elif event.type == pygame.MOUSEWHEEL:
            self.panel.on_wheel(pygame.mouse.get_pos(), event.y)
        elif event.type == pygame.KEYDOWN:
            self._key(event)

    def _key(self, event) -> None:
        ctrl = event.mod & (pygame.KMOD_CTRL | pygame.KMOD_META)
        key = event.key
        if ctrl and key == pygame.K_z:
            self.redo() if event.mod & pygame.KMOD_SHIFT else self.undo()
        elif ctrl and key == pygame.K_y:
            self.redo()
        elif ctrl and key == pygame.K_s:
            self.save_dialog()
        elif ctrl and key == pygame.K_o:
            self.open_dialog()
        elif ctrl:
            return
        elif key in TOOL_KEYS:
            self.set_tool(TOOL_KEYS[key])
        elif key == pygame.K_v:
            self.validate()
        elif key == pygame.K_g:
            self.open_generate()
        elif key == pygame.K_t:
            self.train()
        elif key == pygame.K_a:  # A, as in the train view (P is the patrol letter)
            self.show_path = not self.show_path
        elif key == pygame.K_s:
            self.toggle_search()
        elif key == pygame.K_c and self.selected is not None:
            self.model.begin()
            self.model.clear_waypoints(self.selected)
            self.model.end()
            self._changed()

    # ------------------------------------------------------------------ drawing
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

    def _draw_panel(self, surface: pygame.Surface) -> None:
        g, m, t = self.game, self.model, self.panel
        head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
        draw_panel(surface, self.panel_rect)
        t.begin(
            pygame.Rect(
                self.panel_rect.x,
                self.panel_text_top,
                self.panel_rect.width,
                self.panel_rect.bottom - self.panel_text_top,
            )
        )
        t.marker_size = small
        name = fit_text(g.text, m.name, head, self.panel_rect.width - 2 * t.pad, bold=True)
        if not self.projector:
            t.add(name, head, ACCENT, bold=True)
            t.add(
                f"{m.rows} x {m.cols}, {int(m.walls.sum())} walls, {len(m.obstacles)} obstacles",
                body,
                TEXT_DIM,
            )
        # on a projector the palette leaves a few rows: whether the maze can be trained comes first
        if self.status_problem:
            t.add("Cannot be trained:", body, BAD, bold=True)
            t.add(self.status_problem, small, BAD, gap_after=g.px(6))
        elif self.search is None or not self.projector:  # a search runs on a valid maze only
            steps = len(self.status_path) - 1 if self.status_path else 0
            t.add(f"Valid: shortest path {steps} steps", body, GOOD, bold=True, gap_after=g.px(6))
        if self.search is not None:
            t.add(self.search.caption(), small, TEXT, gap_after=g.px(2))
            t.add_swatches([(FRONTIER, "frontier (to look at)"), (CLOSED, "closed (done)")], small, g.px(6))
        if self.projector:
            t.add(name, body, ACCENT, bold=True)
        t.add(
            f"tool: {TOOL_LABELS[self.tool]}",
            small,
            TEXT,
            right=f"new obstacles: {MOTION_LABELS[self.motion]}",
            right_colour=TEXT,
        )
        if self.selected is not None and self.selected in m.obstacles:
            motion, waypoints = m.obstacles[self.selected]
            t.add(
                f"selected obstacle at {cell_name(self.selected)}: {MOTION_LABELS[motion]}, "
                f"{len(waypoints)} waypoints",
                small,
                TEXT,
            )
        t.add(
            cell_name(self.hover) if self.hover is not None else "point at a cell",
            small,
            TEXT_DIM,
            gap_after=g.px(6),
        )
        t.add("Colours", small, TEXT_DIM)
        t.add_swatches(
            [(colour, label) for label, colour in LEGEND]
            + [(SHORTEST, "A* path"), (WAYPOINT, "patrol route")],
            small,
        )
        t.add("letters on obstacles: R random walk, P patrol, F fixed", small, TEXT_DIM, gap_after=g.px(6))
        hints = (
            "left-drag: paint with the tool; drag S, G or an obstacle to move it",
            "right-drag: erase",
            "Generate…: a random maze or a blank grid",
        )
        for text in () if self.projector else hints:  # on a projector the maze needs the room; F1 has them
            t.add(text, small, TEXT_DIM)
        t.add("F1: every key, with what it does", small, TEXT_DIM)
        t.draw(surface, background=False)

    def help_lines(self) -> list[tuple[str, str]]:
        """Editor keys."""
        return [
            (
                "left-drag",
                "Paints with the chosen tool (walls at first); dragging S, G or an obstacle moves it.",
            ),
            ("right-drag", "Erases walls, obstacles and waypoints under the mouse."),
            ("1 … 6", "Chooses the tool: 1 wall, 2 erase, 3 start, 4 goal, 5 obstacle, 6 waypoint."),
            ("Ctrl+Z / Ctrl+Y", "Undoes the last change / does it again."),
            ("V", "Checks the maze: draws the shortest (A*) path, or says why the goal cannot be reached."),
            ("A", "Shows or hides the shortest (A*) path, as A does in the train view."),
            (
                "S",
                "Animates the A* search: it always looks next at the frontier cell with the least "
                "distance so far plus the straight-line estimate, so the first path to the goal is the shortest.",
            ),
            ("G", "Opens the Generate window: a random maze of a chosen size, or a blank grid."),
            (
                "5, click",
                "Places an obstacle that moves as the menu says (R random walk, P patrol, F fixed).",
            ),
            ("6, click", "Adds a waypoint to the selected obstacle's patrol route (it becomes a P)."),
            ("C", "Clears the selected obstacle's waypoints."),
            ("Ctrl+O / Ctrl+S", "Opens a maze file / saves this one (asks before anything is lost)."),
            ("T", "Trains an agent on this maze in the train view."),
        ]
