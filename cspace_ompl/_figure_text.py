"""Titles that fit: wrap a matplotlib figure's titles until none is cut off or overlaps.

A title of a subplot is centred over its axes and is as wide as its text,
whatever the axes' width: a long ``scene / query`` over a narrow box plot ran
over its neighbour, and past the figure's edge in the last column, where the
saved PNG cut it off. Constrained layout makes room for titles vertically,
never horizontally. So after a first layout each title is measured with the
renderer and, when it is wider than its room, wrapped at spaces (or, for a
long word such as ``mobile_manipulator_zero``, inside it) to the room's
width; the next draw lays the taller title out.

The room of an axes title is the axes' width when another axes shares its
rows (a grid of subplots), else the widest span centred on the axes that
stays inside the figure. The room of a figure text (``suptitle``) is the
figure's width. Both keep a margin of ``margin_px`` pixels.

Matplotlib is imported by the caller (this module only uses the objects).
"""

from __future__ import annotations

import textwrap

__all__ = ["fit_titles", "title_texts"]


def title_texts(fig) -> list:
    """The title Text artists of ``fig``: every visible axes' title, and the figure's texts."""
    out = [ax.title for ax in fig.axes if ax.get_visible() and ax.title.get_text()]
    out += [t for t in fig.texts if t.get_visible() and t.get_text()]
    return out


def _room(fig, renderer, text, margin: float) -> float:
    """Width in pixels that ``text`` may take."""
    width = fig.bbox.width
    ax = next((a for a in fig.axes if a.title is text), None)
    if ax is None:
        return width - 2 * margin
    box = ax.get_window_extent(renderer)
    shares_row = any(
        other is not ax
        and other.get_visible()
        and min(box.y1, (o := other.get_window_extent(renderer)).y1) - max(box.y0, o.y0) > 0
        for other in fig.axes
    )
    centre = (box.x0 + box.x1) / 2
    inside = 2 * min(centre - margin, width - margin - centre)
    return min(box.width, inside) if shares_row else inside


def _wrapped(text: str, ratio: float) -> str:
    """``text`` with each line refilled to ``ratio`` of its longest line's characters."""
    lines = text.split("\n")
    chars = max(8, int(max(len(line) for line in lines) * ratio))
    out = []
    for line in lines:
        out += textwrap.wrap(line, chars, break_long_words=True, break_on_hyphens=True) or [""]
    return "\n".join(out)


def fit_titles(fig, margin_px: float = 4.0, rounds: int = 4) -> int:
    """Wrap every title of ``fig`` that is wider than its room; returns how many were.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Laid out here (``draw_without_rendering``), so call it last.
    margin_px : float
        Space kept free on each side, in pixels.
    rounds : int
        Measure-and-wrap passes (a wrapped title can still be too wide when
        its words are long; each pass narrows it further).
    """
    if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure(): measure as Agg draws
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    wrapped = set()
    for _ in range(rounds):
        fig.draw_without_rendering()
        renderer = fig.canvas.get_renderer()
        changed = False
        for text in title_texts(fig):
            width = text.get_window_extent(renderer).width
            room = _room(fig, renderer, text, margin_px)
            if width <= room or room <= 0:
                continue
            new = _wrapped(text.get_text(), 0.95 * room / width)
            if new != text.get_text():
                text.set_text(new)
                wrapped.add(id(text))
                changed = True
        if not changed:
            break
    fig.draw_without_rendering()
    return len(wrapped)
