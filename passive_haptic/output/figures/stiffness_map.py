"""The renderable-stiffness map of one law: a heatmap of wall stiffness × update rate.

One panel per wall damping value (one panel when the map has no damping key): x = wall
stiffness k (one column per value, log-spaced in the grid), y = virtual-environment update rate
f_VE. A cell's colour is the share of its seeds meeting every criterion (`all`), from red (none)
through yellow to green (every seed); its text gives `passed/seeds` and, when some seed misses,
the criterion that limits the cell and the bound of it (`suite.stiffness_map`: the criterion
missed most often, a tie going to the larger relative miss). An empty cell (no run finished,
e.g. after Ctrl-C) is grey and says so.

The figure takes plain data (anything with the attributes of `suite.stiffness_map.Cell`), so
the output layer stays below the studies. Drawn on a `matplotlib.figure.Figure` (no pyplot, no
backend switch).
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

CMAP = "RdYlGn"
EMPTY_COLOR = "0.85"
PANEL_WIDTH_IN = 1.25  # per stiffness column
PANEL_HEIGHT_IN = 0.85  # per rate row


class CellLike(Protocol):
    """What the figure reads of a cell (`suite.stiffness_map.Cell` has it)."""

    stiffness_N_per_m: float
    update_rate_hz: float
    damping_N_s_per_m: float | None
    seeds: int
    passed: int
    worst_criterion: str
    worst_bound: str


def stiffness_text(value: float) -> str:
    """1e3 → `1e3`, 2.5e4 → `2.5e4`, 500.0 → `500`: short tick labels for k."""
    if value == 0 or abs(value) < 1e3:
        return f"{value:g}"
    exponent = math.floor(math.log10(abs(value)))
    return f"{value / 10**exponent:.3g}e{exponent}"


def short_bound(label: str) -> str:
    """`on_surface: first contact ≤ s [mm]` → `first contact`."""
    rest = label.partition(": ")[2]
    for stop in (" ≤", " ≥", " ["):
        rest = rest.split(stop, 1)[0]
    return rest.strip()


def cell_text(cell: CellLike) -> str:
    """`3/6` and, when a seed misses, the worst criterion and its bound on the lines below."""
    if not cell.seeds:
        return "no runs"
    text = f"{cell.passed}/{cell.seeds}"
    if cell.worst_criterion:
        text += f"\n{cell.worst_criterion}"
        bound = short_bound(cell.worst_bound) if cell.worst_bound else ""
        if bound:
            text += f"\n{bound}"
    return text


def map_figure(cells: Sequence[CellLike], controller: str, scenario_name: str = "") -> Figure:
    """Draws one law's map.

    Args:
      cells: the law's cells (any order; every cell of the grid it ran, empty ones with 0 seeds).
      controller: the law's name, for the title.
      scenario_name: the map's scenario, for the title.

    Returns:
      the figure: one heatmap panel per damping value and a colour bar.

    Raises:
      ValueError: no cells.
    """
    if not cells:
        raise ValueError("map_figure: no cells to draw")
    ks = sorted({c.stiffness_N_per_m for c in cells})
    rates = sorted({c.update_rate_hz for c in cells})
    dampings = sorted({c.damping_N_s_per_m for c in cells}, key=lambda b: -1.0 if b is None else b)
    by_key = {(c.damping_N_s_per_m, c.stiffness_N_per_m, c.update_rate_hz): c for c in cells}
    cmap = colormaps[CMAP]
    norm = Normalize(vmin=0.0, vmax=1.0)
    width = max(6.5, PANEL_WIDTH_IN * len(ks)) * len(dampings) + 1.4
    height = max(3.0, PANEL_HEIGHT_IN * len(rates)) + 1.6
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(1, len(dampings), squeeze=False)[0]
    for ax, b in zip(axes, dampings):
        share = np.full((len(rates), len(ks)), np.nan)
        for i, f in enumerate(rates):
            for j, k in enumerate(ks):
                cell = by_key.get((b, k, f))
                if cell is not None and cell.seeds:
                    share[i, j] = cell.passed / cell.seeds
        masked = np.ma.masked_invalid(share)
        ax.set_facecolor(EMPTY_COLOR)
        image = ax.imshow(masked, cmap=cmap, norm=norm, origin="lower", aspect="auto")
        for i, f in enumerate(rates):
            for j, k in enumerate(ks):
                cell = by_key.get((b, k, f))
                text = cell_text(cell) if cell is not None else "no runs"
                value = share[i, j]
                dark = math.isfinite(value) and (value < 0.2 or value > 0.85)
                ax.text(
                    j,
                    i,
                    text,
                    ha="center",
                    va="center",
                    fontsize="small",
                    color="white" if dark else "black",
                    gid="map-cell",
                )
        ax.set_xticks(range(len(ks)), [stiffness_text(k) for k in ks])
        ax.set_yticks(range(len(rates)), [f"{f:g}" for f in rates])
        ax.set_xlabel("wall stiffness k [N/m]")
        ax.set_ylabel("virtual-environment rate f_VE [Hz]")
        ax.set_title("" if b is None else f"wall damping b = {b:g} N·s/m", fontsize="medium")
    seeds = max(c.seeds for c in cells)
    fig.suptitle(
        f"{controller} on {scenario_name or 'a scenario'}\n"
        f"share of {seeds} seed(s) meeting all criteria; in each cell: passed/seeds, the worst "
        "criterion and its bound",
        fontsize="medium",
    )
    colorbar = fig.colorbar(image, ax=list(axes), fraction=0.04, pad=0.02)
    colorbar.set_label("share of seeds meeting all")
    return fig


__all__ = ["cell_text", "map_figure", "stiffness_text", "short_bound"]
