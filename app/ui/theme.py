"""The look of the app: the colour palette, the base font sizes and the pygame-gui theme.

Sizes are given at 1x and multiplied by the UI scale (1x, 1.5x, 2x) so a projector shows
readable text.
"""

from __future__ import annotations

#: The colour palette (projector-friendly: saturated colours on a dark background).
BG = (18, 20, 26)
PANEL_BG = (30, 34, 44)
PANEL_BORDER = (70, 78, 96)
TEXT = (236, 238, 244)
TEXT_DIM = (160, 168, 186)
ACCENT = (255, 200, 60)
GOOD = (90, 220, 120)
BAD = (255, 95, 95)

#: Base font sizes at 1x.
SIZE_SMALL = 15
SIZE_BODY = 18
SIZE_HEAD = 22
SIZE_TITLE = 44


def build_theme(scale: float) -> dict:
    """The pygame-gui theme: dark, high-contrast, fonts at ``scale`` (1, 1.5 or 2)."""
    size = str(int(round(16 * scale)))
    base = {
        "colours": {
            "normal_bg": "#323a4c",
            "hovered_bg": "#46516a",
            "disabled_bg": "#23262e",
            "selected_bg": "#2f6fdf",
            "active_bg": "#2f6fdf",
            "dark_bg": "#1b1f29",
            "normal_text": "#f0f2f6",
            "hovered_text": "#ffffff",
            "disabled_text": "#7c8292",
            "selected_text": "#ffffff",
            "active_text": "#ffffff",
            "normal_border": "#5a647c",
            "hovered_border": "#9aa6c2",
            "disabled_border": "#333844",
            "selected_border": "#8fb4ff",
            "active_border": "#8fb4ff",
            "text_cursor": "#ffffff",
            "filled_bar": "#2f6fdf",
            "unfilled_bar": "#46516a",
        },
        "font": {"name": "noto_sans", "size": size},
        "misc": {
            "border_width": "1",
            "shadow_width": "0",
            "shape": "rounded_rectangle",
            "shape_corner_radius": "4",
        },
    }
    item_height = {"list_item_height": str(int(round(26 * scale)))}  # rows tall enough for the scaled font
    return {
        "defaults": base,
        "button": {"font": {"name": "noto_sans", "size": size}},
        "label": {"font": {"name": "noto_sans", "size": size}, "colours": {"dark_bg": "#00000000"}},
        "text_entry_line": {"font": {"name": "noto_sans", "size": size}},
        "text_box": {"font": {"name": "noto_sans", "size": size}},
        # pygame-gui wraps tooltips at a fixed 170 px: at 2x that was one word a line
        "tool_tip": {
            "font": {"name": "noto_sans", "size": size},
            "misc": {"rect_width": str(int(round(300 * scale)))},
        },
        "selection_list": {"font": {"name": "noto_sans", "size": size}, "misc": item_height},
        "drop_down_menu": {"font": {"name": "noto_sans", "size": size}, "misc": item_height},
        "window": {
            "font": {"name": "noto_sans", "size": size},
            "misc": {"title_bar_height": str(int(round(30 * scale)))},
        },
        "#toggle_on": {
            "colours": {"normal_bg": "#2f6fdf", "hovered_bg": "#4a86f0", "normal_border": "#8fb4ff"}
        },
        "#primary": {
            "colours": {"normal_bg": "#1f8a4c", "hovered_bg": "#27a85d", "normal_border": "#5ee08f"}
        },
    }


def theme_fonts(scale: float) -> list[dict]:
    """The fonts :func:`build_theme` uses, for ``UIManager.preload_fonts``."""
    size = int(round(16 * scale))
    return [
        {"name": "noto_sans", "point_size": size, "style": "regular", "antialiased": 1},
        {"name": "noto_sans", "point_size": size, "style": "bold", "antialiased": 1},
    ]
