"""The compare figure: one column per controller, rows like the paper's Fig. 8, plus the brakes.

Rows: handle path against the wall (mm, like the penetration row), penetration δ, passivity W,
α, hand force x and y, every brake's torque (commanded dashed, actual solid, the torque limit
dotted and the ticks where the command saturates at `device.brake_max_torque_N_m` shaded), and
every brake's shaft speed with its stuck intervals shaded (stuck as in
`passive_haptic.analysis.metrics`: |θ̇B| ≤ the stick threshold while the brake torque exceeds
STUCK_TORQUE_N_M). Each signal row is drawn in one colour and its y-label carries that colour;
the brake rows draw brake i in BRAKE_COLORS[i], as the legend says. Every row shares its scales
across the columns, so controllers compare at a glance. The path row is drawn to scale (equal
x and y scales) with limits holding every controller's whole path, so no path is clipped (the
penetration row shows the millimetres). Every text is at least MIN_FONT_PT at the saved size,
with a column of COLUMN_WIDTH_IN per controller however many there are (8 give a 32 in figure).
Drawn on a `matplotlib.figure.Figure` (no pyplot, no backend switch); `save_figure` writes it
with Agg.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from passive_haptic.analysis import masks, metrics
from passive_haptic.output.files import atomic_path

if TYPE_CHECKING:
    from passive_haptic.config import Scenario
    from passive_haptic.sim.simulation import RunResult
    from passive_haptic.sim.recording import Recording

ROWS = ("path", "penetration", "passivity", "alpha", "hand_x", "hand_y", "brake_torque", "brake_speed")
ROW_LABELS = {
    "path": "handle y\n[mm]",
    "penetration": "penetration\nδ [mm]",
    "passivity": "passivity\nW [J]",
    "alpha": "α\n[-]",
    "hand_x": "hand force\nFhx [N]",
    "hand_y": "hand force\nFhy [N]",
    "brake_torque": "brake torque\nτB [N·m]",
    "brake_speed": "shaft speed\nωB [rad/s]",
}
COLORS = {
    "path": "tab:blue",
    "wall": "0.25",
    "contact": "tab:red",
    "penetration": "tab:red",
    "passivity": "tab:purple",
    "alpha": "tab:green",
    "hand_x": "tab:brown",
    "hand_y": "navy",
    "stuck": "gold",
    "saturated": "tab:red",
}
BRAKE_COLORS = ("tab:orange", "tab:cyan", "tab:olive", "tab:pink", "tab:gray", "tab:purple")
SATURATION_TOL = 1e-9  # a command within this share of the limit counts as saturated


STUCK_LANE = 0.07  # height of one brake's stuck bar, a share of the shaft-speed panel
MIN_FONT_PT = 9.0  # the smallest text of the figure (tick labels, legend), at the saved size
COLUMN_WIDTH_IN = 3.8  # one controller's column
ROW_HEIGHT_IN = 1.7
PATH_MARGIN = 0.05  # share of the path's extent added on each side of the path row


def stuck_intervals(t_s: np.ndarray, stuck: np.ndarray, dt_s: float) -> list[tuple[float, float]]:
    """Contiguous stuck runs as (start, end) times; a run of ticks k..m spans [t_k, t_m + dt)."""
    stuck = np.asarray(stuck, bool)
    if not stuck.any():
        return []
    edges = np.diff(np.concatenate([[0], stuck.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t_s[a]), float(t_s[b] + dt_s)) for a, b in zip(starts, ends)]


def brake_stuck(rec: Recording, scenario: Scenario, brake: int) -> np.ndarray:
    """(n,) bool: brake `brake` stuck (`passive_haptic.analysis.masks.stuck`)."""
    return masks.stuck_of(rec, scenario.device.stick_threshold_rad_per_s)[:, brake]


def brake_count(rec) -> int:
    """The number of brakes in a recording (columns of `brake_torque_N_m`)."""
    return int(np.asarray(rec["brake_torque_N_m"]).reshape(rec.n, -1).shape[1])


def saturated(rec: Recording, scenario: Scenario, brake: int) -> np.ndarray:
    """(n,) bool: brake `brake`'s command at the torque limit `device.brake_max_torque_N_m`."""
    limit = scenario.device.brake_max_torque_N_m
    return rec["brake_command_N_m"][:, brake] >= limit * (1.0 - SATURATION_TOL)


def compare_figure(results: dict[str, RunResult], title: str | None = None) -> Figure:
    """The Fig. 8-like figure for {controller: RunResult} (same scenario). Returns the Figure."""
    names = list(results)
    if not names:
        raise ValueError("compare_figure needs at least one run")
    ncol, nrow = len(names), len(ROWS)
    # At least 8 in wide, so one or two columns still hold the title and the legend.
    fig = Figure(figsize=(max(8.0, COLUMN_WIDTH_IN * ncol + 1.6), ROW_HEIGHT_IN * nrow + 1.8))
    axes = fig.subplots(nrow, ncol, sharey="row", squeeze=False)
    for row in range(1, nrow):  # time rows share the time axis; the path row shares x [mm]
        for col in range(ncol):
            axes[row, col].sharex(axes[1, 0])
    for col in range(1, ncol):
        axes[0, col].sharex(axes[0, 0])
    for col, name in enumerate(names):
        _column(axes[:, col], results[name], name)
    _fit_path_row(axes[0], results)
    for row, key in enumerate(ROWS):
        axes[row, 0].set_ylabel(ROW_LABELS[key], fontsize=MIN_FONT_PT + 1, color=COLORS.get(key, "black"))
    for col in range(ncol):
        axes[0, col].set_xlabel("handle x [mm]", fontsize=MIN_FONT_PT + 1)
        axes[-1, col].set_xlabel("sim time t [s]", fontsize=MIN_FONT_PT + 1)
        for row in range(1, nrow - 1):
            axes[row, col].tick_params(labelbottom=False)
    for ax in axes.ravel():
        ax.tick_params(labelsize=MIN_FONT_PT)
    first = next(iter(results.values()))
    brakes = brake_count(first.recording)
    limit = first.scenario.device.brake_max_torque_N_m
    handles = [
        Line2D([], [], color=COLORS["path"], label="handle path"),
        Line2D([], [], color=COLORS["wall"], lw=2, label="wall surface"),
        Line2D([], [], color=COLORS["contact"], marker="x", ls="", label="wall entries"),
        Patch(color="0.85", label="inside the wall"),
    ]
    handles += [
        Line2D([], [], color=BRAKE_COLORS[b % len(BRAKE_COLORS)], label=f"brake {b + 1}")
        for b in range(brakes)
    ]
    handles += [
        Line2D([], [], color="black", ls="--", lw=0.8, label="commanded torque"),
        Line2D([], [], color="black", lw=0.8, label="actual torque"),
        Line2D([], [], color=COLORS["saturated"], ls=":", lw=0.8, label=f"torque limit {limit:g} N·m"),
        Patch(color=COLORS["saturated"], alpha=0.15, label="command saturated"),
        Patch(color="0.45", alpha=0.55, label="stuck (bar in the brake's colour)"),
    ]
    width_in = fig.get_figwidth()
    legend_cols = max(1, min(len(handles), int(width_in / 2.1)))
    legend_rows = -(-len(handles) // legend_cols)
    fig.legend(handles=handles, loc="lower center", ncol=legend_cols, frameon=False, fontsize=MIN_FONT_PT)
    if title:
        fig.suptitle(_title_lines(title, int(width_in * 10)), fontsize=MIN_FONT_PT + 3)
    bottom = (0.24 * legend_rows + 0.1) / fig.get_figheight()
    fig.tight_layout(rect=(0, bottom, 1, 0.97 if title else 1))
    fig.align_ylabels(axes[:, 0])
    return fig


def _column(axes, result: RunResult, name: str) -> None:
    rec, scenario = result.recording, result.scenario
    n = rec.n
    t = rec["t_s"]
    pos_mm = rec["handle_pos_m"] * 1e3
    m = result.metrics
    axes[0].set_title(
        f"{name}\nmax δ {m['max_penetration_m'] * 1e3:.3g} mm, {m['contact_count']} entries",
        fontsize=MIN_FONT_PT + 1,
    )
    # Path against the wall (the wall line through p0 along its tangent), in mm.
    (px, py), (nx, ny) = (np.asarray(scenario.wall.point_m) * 1e3), scenario.wall.normal
    ax = axes[0]
    ax.plot(pos_mm[:, 0], pos_mm[:, 1], color=COLORS["path"], lw=1)
    if n:
        entries = metrics.contact_entries(
            rec["penetration_m"], ((pos_mm[:, 0] - px) * nx + (pos_mm[:, 1] - py) * ny) * 1e-3
        )
        ax.plot(pos_mm[entries, 0], pos_mm[entries, 1], "x", color=COLORS["contact"], ms=5)
    # Time series.
    series = {
        "penetration": rec["penetration_m"] * 1e3,
        "passivity": rec["passivity_J"],
        "alpha": rec["alpha"],
        "hand_x": rec["hand_force_N"][:, 0],
        "hand_y": rec["hand_force_N"][:, 1],
    }
    for ax, key in zip(axes[1:], ROWS[1:]):
        if key in series:
            ax.plot(t, series[key], color=COLORS[key], lw=0.8)
        ax.axhline(0.0, color="0.5", ls=":", lw=0.6)
        ax.grid(True, lw=0.3, alpha=0.5)
    _brake_rows(axes[ROWS.index("brake_torque")], axes[ROWS.index("brake_speed")], result)
    axes[0].grid(True, lw=0.3, alpha=0.5)
    if not result.completed:
        axes[0].text(
            0.02, 0.05, "interrupted", transform=axes[0].transAxes, color="red", fontsize=MIN_FONT_PT + 1
        )


def _title_lines(title: str, width: int, max_lines: int = 2) -> str:
    """The title wrapped to `width` characters, at most `max_lines` lines (then cut with …)."""
    lines = textwrap.wrap(title, width) or [""]
    if len(lines) > max_lines:
        lines = lines[:max_lines]
        lines[-1] = lines[-1][: width - 1].rstrip() + "…"
    return "\n".join(lines)


def _brake_rows(ax_torque, ax_speed, result: RunResult) -> None:
    """Every brake's torque (commanded dashed, actual solid, saturation shaded) and shaft speed
    (each brake's stuck intervals as a bar in its colour along the bottom of the panel, one
    lane per brake, so several brakes stuck at once stay apart)."""
    rec, scenario = result.recording, result.scenario
    t, dt = rec["t_s"], scenario.control_period_s
    limit = scenario.device.brake_max_torque_N_m
    ax_torque.axhline(limit, color=COLORS["saturated"], ls=":", lw=0.8)
    for b in range(brake_count(rec)):
        color = BRAKE_COLORS[b % len(BRAKE_COLORS)]
        ax_torque.plot(t, rec["brake_command_N_m"][:, b], color=color, ls="--", lw=0.7)
        ax_torque.plot(t, rec["brake_torque_N_m"][:, b], color=color, lw=0.9)
        for a, e in stuck_intervals(t, saturated(rec, scenario, b), dt):
            ax_torque.axvspan(a, e, color=COLORS["saturated"], alpha=0.15, lw=0)
        ax_speed.plot(t, rec["shaft_rate_rad_per_s"][:, b], color=color, lw=0.8)
        spans = [(a, e - a) for a, e in stuck_intervals(t, brake_stuck(rec, scenario, b), dt)]
        if spans:
            ax_speed.broken_barh(
                spans,
                (STUCK_LANE * b + 0.02, 0.8 * STUCK_LANE),
                lw=0,
                facecolors=color,
                alpha=0.55,
                transform=ax_speed.get_xaxis_transform(),
            )


def path_limits_mm(results: dict[str, RunResult]) -> tuple[tuple[float, float], tuple[float, float]]:
    """(x, y) limits in mm holding every run's whole handle path (finite samples), with a margin
    of PATH_MARGIN of the larger extent plus 1 mm on each side."""
    paths = [1e3 * np.asarray(r.recording["handle_pos_m"], float).reshape(-1, 2) for r in results.values()]
    points = np.concatenate(paths) if paths else np.zeros((0, 2))
    points = points[np.all(np.isfinite(points), axis=1)]
    if len(points) == 0:
        scenario = next(iter(results.values())).scenario
        points = 1e3 * np.atleast_2d(np.asarray(scenario.operator.start_m, float))
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = PATH_MARGIN * float(max(hi - lo)) + 1.0
    return (float(lo[0] - pad), float(hi[0] + pad)), (float(lo[1] - pad), float(hi[1] + pad))


def _fit_path_row(path_axes, results: dict[str, RunResult]) -> None:
    """The path row to scale: limits from every run's whole path (shared by the columns), equal
    x and y scales, the wall's surface across the limits and its inside shaded."""
    (x0, x1), (y0, y1) = path_limits_mm(results)
    scenario = next(iter(results.values())).scenario
    (px, py), (nx, ny) = np.asarray(scenario.wall.point_m) * 1e3, scenario.wall.normal
    for ax in path_axes:
        if abs(ny) >= abs(nx):  # the surface as y(x): n·(p − p0) = 0
            xs = np.array([x0, x1])
            ys = py - nx * (xs - px) / ny
            ax.plot(xs, ys, color=COLORS["wall"], lw=2)
            ax.fill_between(xs, ys, y1 if ny < 0 else y0, color="0.85", zorder=0, lw=0)  # inside: −n
        else:  # as x(y)
            ys = np.array([y0, y1])
            xs = px - ny * (ys - py) / nx
            ax.plot(xs, ys, color=COLORS["wall"], lw=2)
            ax.fill_betweenx(ys, xs, x1 if nx < 0 else x0, color="0.85", zorder=0, lw=0)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")


def save_figure(fig, path, dpi: int = 100) -> None:
    """Writes a figure as PNG atomically (temporary name, then rename)."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
