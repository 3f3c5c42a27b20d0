"""The compare figure: one column per controller, rows like the paper's Fig. 8.

Rows: handle path against the wall, penetration δ, passivity W, α, hand force x and y, brake 2
shaft speed with its stuck intervals shaded (stuck as in `passive_haptic.analysis.metrics`: |θ̇B| ≤ the
stick threshold while the brake torque exceeds STUCK_TORQUE_N_M). Every row shares its scales
across the columns, so controllers compare at a glance. Matplotlib runs headless (Agg).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from passive_haptic.analysis import metrics  # noqa: E402
from passive_haptic.output.files import atomic_path  # noqa: E402

ROWS = ("path", "penetration", "passivity", "alpha", "hand_x", "hand_y", "brake2")
ROW_LABELS = {
    "path": "handle y [m]",
    "penetration": "penetration δ [mm]",
    "passivity": "passivity W [J]",
    "alpha": "α [-]",
    "hand_x": "hand force Fhx [N]",
    "hand_y": "hand force Fhy [N]",
    "brake2": "brake 2 speed ωB2 [rad/s]",
}
COLORS = {"path": "tab:blue", "wall": "0.25", "contact": "tab:red", "penetration": "tab:red",
          "passivity": "tab:purple", "alpha": "tab:green", "hand_x": "tab:blue",
          "hand_y": "navy", "brake2": "tab:red", "stuck": "gold"}


def stuck_intervals(t_s: np.ndarray, stuck: np.ndarray, dt_s: float) -> list[tuple[float, float]]:
    """Contiguous stuck runs as (start, end) times; a run of ticks k..m spans [t_k, t_m + dt)."""
    stuck = np.asarray(stuck, bool)
    if not stuck.any():
        return []
    edges = np.diff(np.concatenate([[0], stuck.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t_s[a]), float(t_s[b] + dt_s)) for a, b in zip(starts, ends)]


def brake_stuck(rec, scenario, brake: int) -> np.ndarray:
    """(n,) bool: brake `brake` (0 or 1) stuck, metrics' definition."""
    rate = np.abs(rec["shaft_rate_rad_per_s"][:, brake])
    torque = rec["brake_torque_N_m"][:, brake]
    return (rate <= scenario.device.stick_threshold_rad_per_s) & (torque > metrics.STUCK_TORQUE_N_M)


def compare_figure(results: dict, title: str | None = None):
    """The Fig. 8-like figure for {controller: RunResult} (same scenario). Returns the Figure."""
    names = list(results)
    if not names:
        raise ValueError("compare_figure needs at least one run")
    ncol, nrow = len(names), len(ROWS)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol + 1.2, 1.75 * nrow + 1.0),
                             sharey="row", squeeze=False)
    for row in range(1, nrow):  # time rows share the time axis; the path row shares x [m]
        for col in range(ncol):
            axes[row, col].sharex(axes[1, 0])
    for col in range(1, ncol):
        axes[0, col].sharex(axes[0, 0])
    for col, name in enumerate(names):
        _column(axes[:, col], results[name], name)
    _zoom_on_wall(axes[0, 0], results)
    for row, key in enumerate(ROWS):
        axes[row, 0].set_ylabel(ROW_LABELS[key])
    for col in range(ncol):
        axes[0, col].set_xlabel("handle x [m]")
        axes[-1, col].set_xlabel("sim time t [s]")
        for row in range(1, nrow - 1):
            axes[row, col].tick_params(labelbottom=False)
    handles = [Line2D([], [], color=COLORS["path"], label="handle path / signal"),
               Line2D([], [], color=COLORS["wall"], lw=2, label="wall surface"),
               Line2D([], [], color=COLORS["contact"], marker="x", ls="", label="wall entries"),
               Patch(color="0.85", label="inside the wall"),
               Patch(color=COLORS["stuck"], alpha=0.5, label="brake 2 stuck"),
               Line2D([], [], color="0.5", ls=":", label="zero")]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97 if title else 1))
    return fig


def _column(axes, result, name):
    rec, scenario = result.recording, result.scenario
    n = rec.n
    t = rec["t_s"]
    pos = rec["handle_pos_m"]
    dt = scenario.control_period_s
    m = result.metrics
    axes[0].set_title(f"{name}\nmax δ {m['max_penetration_m'] * 1e3:.3g} mm, "
                      f"{m['contact_count']} entries", fontsize=9)
    # Path against the wall (the wall line through p0 along its tangent).
    (px, py), (nx, ny) = scenario.wall.point_m, scenario.wall.normal
    ax = axes[0]
    ax.plot(pos[:, 0], pos[:, 1], color=COLORS["path"], lw=1)
    if n:
        xs = np.array([pos[:, 0].min(), pos[:, 0].max()])
        if abs(ny) > 1e-9:  # y of the surface at x: n·(x − p0) = 0
            ax.plot(xs, py - nx * (xs - px) / ny, color=COLORS["wall"], lw=2)
        else:
            ax.axvline(px, color=COLORS["wall"], lw=2)
        entries = metrics.contact_entries(rec["penetration_m"],
                                          (pos[:, 0] - px) * nx + (pos[:, 1] - py) * ny)
        ax.plot(pos[entries, 0], pos[entries, 1], "x", color=COLORS["contact"], ms=5)
    # Time series.
    series = {"penetration": rec["penetration_m"] * 1e3, "passivity": rec["passivity_J"],
              "alpha": rec["alpha"], "hand_x": rec["hand_force_N"][:, 0],
              "hand_y": rec["hand_force_N"][:, 1], "brake2": rec["shaft_rate_rad_per_s"][:, 1]}
    for ax, key in zip(axes[1:], ROWS[1:]):
        ax.plot(t, series[key], color=COLORS[key], lw=0.8)
        ax.axhline(0.0, color="0.5", ls=":", lw=0.6)
        ax.grid(True, lw=0.3, alpha=0.5)
    for a, b in stuck_intervals(t, brake_stuck(rec, scenario, 1), dt):
        axes[-1].axvspan(a, b, color=COLORS["stuck"], alpha=0.5, lw=0)
    axes[0].grid(True, lw=0.3, alpha=0.5)
    if not result.completed:
        axes[0].text(0.02, 0.05, "interrupted", transform=axes[0].transAxes, color="red")


def _zoom_on_wall(ax, results) -> None:
    """Limits the path row's normal axis to the wall's neighbourhood (shared by every column),
    so millimetre penetrations show; the wall's inside is shaded."""
    scenario = next(iter(results.values())).scenario
    (px, py), (nx, ny) = scenario.wall.point_m, scenario.wall.normal
    deepest = max((r.metrics["max_penetration_m"] for r in results.values()
                   if r.recording.n), default=0.0)
    margin = max(2e-3, 2.0 * (deepest if np.isfinite(deepest) else 0.0))
    if abs(ny) >= abs(nx):  # a wall seen edge-on in y: zoom y around the surface
        xs = np.concatenate([r.recording["handle_pos_m"][:, 0] for r in results.values()])
        if len(xs) == 0:
            return
        ys = py - nx * (np.array([xs.min(), xs.max()]) - px) / ny
        lo, hi = ys.min() - margin, ys.max() + margin
        ax.set_ylim(lo, hi)
        for axis in ax.get_shared_y_axes().get_siblings(ax):
            inside_hi = hi if ny < 0 else lo  # inside the wall is the side −n points to
            axis.fill_between(np.array([xs.min(), xs.max()]), ys, inside_hi, color="0.85",
                              zorder=0, lw=0)
    else:
        ys = np.concatenate([r.recording["handle_pos_m"][:, 1] for r in results.values()])
        if len(ys) == 0:
            return
        xs = px - ny * (np.array([ys.min(), ys.max()]) - py) / nx
        ax.set_xlim(xs.min() - margin, xs.max() + margin)


def save_figure(fig, path, dpi: int = 100) -> None:
    """Writes a figure as PNG atomically (temporary name, then rename) and closes it."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format="png")
    finally:
        plt.close(fig)
