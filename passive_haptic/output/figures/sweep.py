"""The sweep figure: a few key metrics against the first grid key that varies.

One panel per metric (title and unit, metres shown in mm), x = the first varying grid key (its
unit from the schema), one line per combination of the others: colour encodes the next
varying key (the controller when several run), line style (and marker) the one after; further
keys are folded into the line style. Earlier colours are drawn wider, so coinciding lines
both show. The legend sits below the panels, never over the data; the title
names the scenario and the run count, the subtitle the grid keys held constant. Failed runs
(`error` set) are left out and counted in the title.

The figure takes plain data (the rows `suite.sweep` writes as CSV: {column: value}), so the
output layer stays below the studies. Drawn on a `matplotlib.figure.Figure` (no pyplot, no
backend switch).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.typing import LineStyleType

from passive_haptic.config import schema

# (metric, title, y-label, factor from the metric's SI value to the y-label's unit)
PANELS = (
    ("max_penetration_m", "max penetration into the wall", "max δ [mm]", 1e3),
    ("contact_count", "contacts (entries into the wall)", "contacts [count]", 1.0),
    ("passivity_min_J", "passivity observer, minimum", "min W [J]", 1.0),
    ("mean_tangential_hand_force_N", "mean tangential hand force (retarding)", "Fh,t [N]", 1.0),
)
COLORS = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:gray",
    "tab:olive",
    "tab:cyan",
)
LINESTYLES: tuple[LineStyleType, ...] = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 3)))
MARKERS = ("o", "s", "^", "D", "v", "P")
CONTROLLER = "controller"


def value_text(value: Any) -> str:
    """A grid value for a legend or tick: numbers with :g, lists as [a, b], else str."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return "" if value is None else str(value)


def key_unit(dotted: str) -> str:
    """The unit of a dotted scenario key from the schema ("" for none or an unknown key)."""
    section, _, name = dotted.rpartition(".")
    keys = schema.SECTIONS.get(section, ())
    key = next((k for k in keys if k.name == name), None) or schema.Key(name, "float")
    unit = key.unit_text()
    return "" if unit == "—" else unit


def axis_label(dotted: str) -> str:
    """`wall.update_rate_hz [Hz]`, or the bare key when it has no unit."""
    unit = key_unit(dotted)
    return f"{dotted} [{unit}]" if unit else dotted


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _distinct(rows: Sequence[Mapping], key: str) -> list[str]:
    seen: list[str] = []
    for r in rows:
        text = value_text(r.get(key))
        if text not in seen:
            seen.append(text)
    return seen


def sweep_figure(rows: Sequence[Mapping], param_keys: Sequence[str], scenario_name: str = "") -> Figure:
    """Draws the sweep summary.

    Args:
      rows: one per run: the grid keys, `controller`, the flattened metrics, `error`.
      param_keys: the grid keys in the order given (`--grid`).
      scenario_name: the base scenario's name, for the title.

    Returns:
      the figure (2 × 2 panels, legend below).
    """
    varying = [k for k in param_keys if len(_distinct(rows, k)) > 1]
    constant = [k for k in param_keys if k not in varying]
    series_keys = ([CONTROLLER] if len(_distinct(rows, CONTROLLER)) > 1 else []) + varying[1:]
    x_key = varying[0] if varying else CONTROLLER
    if x_key == CONTROLLER:
        series_keys = [k for k in series_keys if k != CONTROLLER]
    color_key = series_keys[0] if series_keys else None
    style_keys = series_keys[1:]
    ok = [r for r in rows if not r.get("error")]
    x_values = _distinct(rows, x_key)
    numeric = bool(rows) and all(_is_number(r.get(x_key)) for r in rows)
    colors = _distinct(rows, color_key) if color_key else [""]
    styles = sorted({tuple(value_text(r.get(k)) for k in style_keys) for r in rows})

    def x_of(row: Mapping) -> float:
        return float(row[x_key]) if numeric else float(x_values.index(value_text(row.get(x_key))))

    groups: dict[tuple[str, tuple[str, ...]], list[Mapping]] = {}
    for r in ok:
        color = value_text(r.get(color_key)) if color_key else ""
        groups.setdefault((color, tuple(value_text(r.get(k)) for k in style_keys)), []).append(r)

    fig = Figure(figsize=(11, 8.2))
    axes = fig.subplots(2, 2, squeeze=False)
    for ax, (metric, title, ylabel, factor) in zip(axes.ravel(), PANELS):
        for (color, style), group in groups.items():
            pts = sorted((x_of(r), _scaled(r.get(metric), factor)) for r in group)
            ci, si = colors.index(color), styles.index(style)
            # Earlier colours drawn wider, so a line that coincides with a later one shows.
            width = 1.4 + 1.8 * (len(colors) - 1 - ci) / max(1, len(colors) - 1)
            ax.plot(
                [p[0] for p in pts],
                [p[1] for p in pts],
                color=COLORS[ci % len(COLORS)],
                linestyle=LINESTYLES[si % len(LINESTYLES)],
                marker=MARKERS[si % len(MARKERS)],
                markersize=4 + width,
                lw=width,
            )
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.set_xlabel(axis_label(x_key))
        if not numeric:
            ax.set_xticks(range(len(x_values)), x_values)
            ax.margins(x=0.2)  # room for the outer tick labels
        ax.grid(True, alpha=0.3)
    failed = len(rows) - len(ok)
    fig.suptitle(
        f"sweep of {scenario_name or 'a scenario'}: {len(rows)} runs"
        + (f", {failed} failed (not shown)" if failed else ""),
        fontsize="large",
    )
    handles = _legend_handles(color_key, colors, style_keys, styles)
    fixed = ", ".join(f"{k} = {value_text(rows[0].get(k))}" for k in constant) if rows else ""
    bottom = 0.13 if handles else 0.06
    if handles:
        fig.legend(
            handles=handles,
            loc="lower center",
            ncol=min(6, len(handles)),
            fontsize="small",
            frameon=False,
            bbox_to_anchor=(0.5, 0.0),
        )
    if fixed:
        fig.text(0.5, 0.935, f"held constant: {fixed}", ha="center", fontsize="small", color="0.3")
    fig.subplots_adjust(left=0.08, right=0.98, top=0.88, bottom=bottom, hspace=0.42, wspace=0.25)
    return fig


def _scaled(value: Any, factor: float) -> float:
    try:
        return float(value) * factor
    except (TypeError, ValueError):
        return math.nan


def _legend_handles(
    color_key: str | None, colors: list[str], style_keys: list[str], styles: list[tuple[str, ...]]
) -> list[Line2D]:
    """Proxy artists: one coloured line per colour value, one grey line per style value."""
    handles = []
    if color_key:
        for i, value in enumerate(colors):
            label = value if color_key == CONTROLLER else f"{color_key} = {value}"
            handles.append(Line2D([], [], color=COLORS[i % len(COLORS)], lw=2.5, label=label))
    if style_keys:
        for i, values in enumerate(styles):
            label = ", ".join(f"{k} = {v}" for k, v in zip(style_keys, values))
            handles.append(
                Line2D(
                    [],
                    [],
                    color="0.3",
                    lw=1.5,
                    linestyle=LINESTYLES[i % len(LINESTYLES)],
                    marker=MARKERS[i % len(MARKERS)],
                    label=label,
                )
            )
    return handles


__all__ = ["PANELS", "axis_label", "key_unit", "sweep_figure", "value_text"]
