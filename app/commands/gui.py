"""The bare ``python main.py``: open the app window, or fall back to the demo job without a display."""

from __future__ import annotations

import importlib
import os
import sys


def display_available() -> bool:
    """False when there is no screen to open a window on (no X11 / Wayland on Linux, or SDL fails)."""
    if os.environ.get("SDL_VIDEODRIVER") in ("dummy", "offscreen"):
        return False
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return False
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    try:
        pygame.display.init()
    except pygame.error:
        return False
    ok = pygame.display.get_init()
    pygame.display.quit()
    return ok


def run_demo_instead(args) -> int:
    """The headless demo job, said out loud."""
    print(
        "no display found: running the headless demo job instead (python main.py --no-display does this directly)",
        file=sys.stderr,
    )
    try:
        demo = importlib.import_module("app.commands.demo")
    except ModuleNotFoundError as exc:
        if exc.name == "app.commands.demo":
            print("main.py: the demo job is not yet available", file=sys.stderr)
            return 2
        raise
    return int(demo.run(args) or 0)


def run(args) -> int:
    """Open the app window (menu first); with no display, run the demo job."""
    if not display_available():
        return run_demo_instead(args)
    from app.game import Game
    from app.scenes.menu import MenuScene
    from app.widgets import project_root

    game = Game(ui_scale=args.ui_scale or 1.0, autosave_dir=project_root() / "saves" / "autosave")
    game.push(MenuScene(game))
    game.run()
    return 0
