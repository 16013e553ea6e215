"""The editor's mouse: painting with the tool, dragging the start, the goal and obstacles, and
the motion menu (``EditorTools``, a mixin of ``EditorScene``; what it needs of the scene is
``EditorToolsHost``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, TypeVar

import pygame
import pygame_gui

from app.scenes.editor.keys import TOOL_KEY_NAMES
from app.scenes.editor.model import EditorModel, bresenham
from app.ui.forms import WideDropDown
from app.ui.maze_view import Viewport
from app.ui.panel import TextPanel
from sim.constants import Cell
from sim.motions import MOTIONS

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

_Widget = TypeVar("_Widget")

#: The motion menu: one entry per motion of ``sim.motions.MOTIONS``, each starting like the
#: letter drawn on its obstacles (R, P, F, ...).
MOTION_LABELS = {
    "random_walk": "random walk",
    "patrol": "patrol",
    "static": "fixed (does not move)",
    "bounce": "bounce (straight on, back at a wall)",
}


class EditorToolsHost(Protocol):
    """What ``EditorTools`` needs of the scene it is mixed into (``EditorScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else). The tools'
    state is the scene's: the panel and the keys read it too."""

    game: Game
    model: EditorModel
    panel: TextPanel
    maze_rect: pygame.Rect
    motion_menu: WideDropDown
    tool: str
    motion: str
    selected: Cell | None
    #: the mouse button of the stroke in progress, and the cell it last painted
    stroke: int | None
    last_cell: Cell | None
    hover: Cell | None
    #: what is being dragged: 'start', 'goal' or an obstacle's cell
    drag: str | Cell | None
    active: bool
    _widgets: list

    @property
    def viewport(self) -> Viewport: ...

    def add(self, widget: _Widget) -> _Widget: ...

    def _changed(self) -> None: ...


class EditorTools:
    """Left-drag paints with the current tool, right-drag erases; S, G and obstacles are dragged."""

    def set_tool(self: EditorToolsHost, tool: str) -> None:
        """Choose the left-button tool."""
        self.tool = tool
        self.update_tool_buttons()

    def update_tool_buttons(self: EditorToolsHost) -> None:
        """Show the current tool as pressed."""
        for tool, button in getattr(self, "tool_buttons", {}).items():
            if tool == self.tool:
                button.select()
            else:
                button.unselect()

    def motion_widget(self: EditorToolsHost, motion: str, rect) -> WideDropDown:
        """The motion menu showing ``motion``, in ``rect``."""
        labels = [MOTION_LABELS[m] for m in MOTIONS]
        return self.add(WideDropDown(labels, MOTION_LABELS[motion], rect, self.game.manager))

    def apply_tool(self: EditorToolsHost, cell: Cell, button: int) -> bool:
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

    def _start_drag(self: EditorToolsHost, cell: Cell) -> bool:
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

    def _drag_to(self: EditorToolsHost, cell: Cell) -> None:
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

    def choose_motion(self: EditorToolsHost, motion: str) -> None:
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
                f"to make it patrol, click its route with the Waypoint tool (key {TOOL_KEY_NAMES['waypoint']})",
                seconds=8,
            )
            return
        m.begin()
        m.set_motion(cell, motion)
        m.end()
        self._changed()
        self.game.notify(f"the selected obstacle is now {MOTION_LABELS[motion]}")

    def _show_motion(self: EditorToolsHost, motion: str) -> None:
        self.motion = motion
        if self.active:
            self.motion_menu.kill()
            rect = self.motion_menu.relative_rect
            self._widgets.remove(self.motion_menu)
            self.motion_menu = self.motion_widget(motion, rect)

    def _stroke_to(self: EditorToolsHost, cell: Cell) -> None:
        cells = [cell] if self.last_cell is None else bresenham(self.last_cell, cell)
        painting = self.stroke == 3 or self.tool in ("wall", "erase")
        changed = False
        for c in cells if painting else [cell]:
            changed |= self.apply_tool(c, self.stroke)
        self.last_cell = cell
        if changed:
            self._changed()

    def mouse_event(self: EditorToolsHost, event, consumed: bool) -> bool:
        """The motion menu, painting, dragging and the panel's wheel; True when ``event`` was one."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED and event.ui_element is self.motion_menu:
            self.choose_motion({v: k for k, v in MOTION_LABELS.items()}.get(event.text, "random_walk"))
        elif event.type == pygame.MOUSEMOTION:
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
            self._press(event)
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
        else:
            return False
        return True

    def _press(self: EditorToolsHost, event) -> None:
        """A press on the maze starts a drag (left, on S, G or an obstacle) or a stroke."""
        if self.stroke is None and self.drag is None and self.maze_rect.collidepoint(event.pos):
            cell = self.viewport.cell_at(event.pos)
            if cell is not None and event.button == 1 and self._start_drag(cell):
                return
            if cell is not None:
                self.stroke = event.button
                self.last_cell = None
                self.model.begin()
                self._stroke_to(cell)
