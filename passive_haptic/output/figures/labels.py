"""Arrow labels that do not collide: a greedy placer for the tags of force arrows.

Each label belongs to an arrow from `tail` to `tip` (data coordinates). Candidate positions lie
around the tip: beyond it along the arrow, on either side along the arrow's normal, and on the
diagonals between, at a few distances (points, so the choice does not depend on the dpi); then
beside the arrow's middle. The placer measures every candidate's text box with the figure's
renderer once the layout is final, and takes the first one, in that order, with the least
cost, where

    cost = 100·(outside the axes) + 10·(boxes of placed labels or fixed texts it overlaps)
           + 3·(arrow segments it crosses)

so a label never covers another label or a fixed text when some candidate avoids them, and
crosses an arrow only when every position near its own does. Placed labels become obstacles of
the next ones (place the most important first).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.transforms import Bbox

DISTANCES_PT = (7.0, 12.0, 19.0, 28.0)
PAD_PX = 1.5  # a box counts as overlapping within this margin
SEGMENT_SAMPLES = 60
GID = "arrow-label"  # the placed texts' gid (tests find them by it)


@dataclasses.dataclass
class ArrowLabel:
    """A label to place at an arrow's tip.

    Attributes:
      text: the label.
      tip, tail: the arrow's ends (data coordinates).
      style: keyword arguments for `Axes.text` (colour, size, weight).
    """

    text: str
    tip: np.ndarray
    tail: np.ndarray
    style: dict[str, Any] = dataclasses.field(default_factory=dict)


def _directions(u: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """(unit offset direction, along-fraction of the arrow) candidates, in order of preference:
    beyond the tip, the two normals, the four diagonals at the tip, then the two normals at
    the arrow's middle (along-fraction 0.5)."""
    n = np.array([-u[1], u[0]])
    diag = [(u + n) / math.sqrt(2), (u - n) / math.sqrt(2), (-u + n) / math.sqrt(2), (-u - n) / math.sqrt(2)]
    return [(u, 1.0), (n, 1.0), (-n, 1.0)] + [(d, 1.0) for d in diag] + [(n, 0.5), (-n, 0.5)]


def _hits_segment(box: Bbox, a: np.ndarray, b: np.ndarray) -> bool:
    pts = a + np.linspace(0.0, 1.0, SEGMENT_SAMPLES)[:, None] * (b - a)
    return bool(
        np.any((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1))
    )


def place(
    ax, labels: Sequence[ArrowLabel], segments: Sequence[tuple[Any, Any]] = (), obstacles: Sequence[Any] = ()
) -> list:
    """Adds the labels to `ax` where they collide least (see the module docstring).

    Call once the figure's layout is final (after `tight_layout`): positions are chosen in
    display space and stored in data coordinates.

    Args:
      ax: the axes.
      labels: in order of placement.
      segments: arrow segments to keep clear of, ((x0, y0), (x1, y1)) in data coordinates
        (every label's own arrow is added).
      obstacles: texts already drawn that labels must not cover.

    Returns:
      the placed `Text` objects, in the order of `labels`.
    """
    fig = ax.figure
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()  # final limits (aspect) and text extents
    renderer = fig.canvas.get_renderer()
    to_px = ax.transData.transform
    px_per_pt = fig.dpi / 72.0
    frame = ax.get_window_extent(renderer)
    segs = [(to_px(np.asarray(a, float)), to_px(np.asarray(b, float))) for a, b in segments]
    segs += [(to_px(lab.tail), to_px(lab.tip)) for lab in labels]
    boxes = [t.get_window_extent(renderer).padded(PAD_PX) for t in obstacles]
    placed = []
    for lab in labels:
        tail, tip = to_px(lab.tail), to_px(lab.tip)
        d = tip - tail
        u = d / np.linalg.norm(d) if np.linalg.norm(d) > 0 else np.array([0.0, 1.0])
        text = ax.text(0.0, 0.0, lab.text, ha="center", va="center", gid=GID, **lab.style)
        best: tuple[float, np.ndarray] | None = None
        for dist in DISTANCES_PT:
            for direction, along in _directions(u):
                base = tail + along * d
                # Push the box centre out by its half-extent along `direction` as well, so
                # `dist` is the gap between the anchor and the box, whatever the text's size.
                text.set_position(ax.transData.inverted().transform(base))
                w, h = text.get_window_extent(renderer).size
                half = 0.5 * (abs(direction[0]) * w + abs(direction[1]) * h)
                centre = base + direction * (dist * px_per_pt + half)
                text.set_position(ax.transData.inverted().transform(centre))
                box = text.get_window_extent(renderer)
                cost = (
                    100.0 * (not frame.contains(box.x0, box.y0) or not frame.contains(box.x1, box.y1))
                    + 10.0 * sum(box.overlaps(b) for b in boxes)
                    + 3.0 * sum(_hits_segment(box, a, b) for a, b in segs)
                )
                if best is None or cost < best[0]:
                    best = (cost, centre)
                if cost == 0.0:
                    break
            if best is not None and best[0] == 0.0:
                break
        assert best is not None
        text.set_position(ax.transData.inverted().transform(best[1]))
        boxes.append(text.get_window_extent(renderer).padded(PAD_PX))
        placed.append(text)
    return placed


__all__ = ["ArrowLabel", "GID", "place"]
