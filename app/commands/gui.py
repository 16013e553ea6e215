"""The bare ``python main.py``: open the app window, or fall back to the demo job without a display."""

from __future__ import annotations

import importlib
import os
import sys

from app import project_root
from app.core.settings import Settings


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


#: The window the app opens when the screen has room for it.
DEFAULT_WINDOW = (1280, 800)
#: Height kept free for the window's title bar and the desktop's panels.
SCREEN_MARGIN_Y = 64


def window_size_for(
    desktop: tuple[int, int] | None, default: tuple[int, int] = DEFAULT_WINDOW
) -> tuple[int, int]:
    """The first window: ``default``, made smaller to fit ``desktop`` (the screen it opens on) with its
    title bar; ``Game`` still holds the UI scale's minimum size."""
    if not desktop or desktop[0] <= 0 or desktop[1] <= 0:
        return default
    return (min(default[0], desktop[0]), min(default[1], desktop[1] - SCREEN_MARGIN_Y))


def desktop_size() -> tuple[int, int] | None:
    """The size of the first screen, or None when SDL cannot say."""
    import pygame

    try:
        pygame.display.init()
        sizes = pygame.display.get_desktop_sizes()
    except (pygame.error, AttributeError):
        return None
    return tuple(sizes[0]) if sizes else None


def run(args) -> int:
    """Open the app window (menu first); with no display, run the demo job."""
    if not display_available():
        return run_demo_instead(args)
    # pygame: only once a display is known to be there
    from app.core.game import Game
    from app.scenes.menu import MenuScene

    settings = Settings.load()  # --ui-scale wins over the remembered scale for this session
    if settings.notice:
        print(settings.notice, file=sys.stderr)
    game = Game(
        size=window_size_for(desktop_size()),
        ui_scale=args.ui_scale or settings.ui_scale or 1.0,
        autosave_dir=project_root() / "saves" / "autosave",
        settings=settings,
    )
    game.push(MenuScene(game))
    if settings.notice:
        game.notify(settings.notice, seconds=10, error=True)
    game.run()
    return 0
