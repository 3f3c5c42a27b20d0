"""The suite leaderboard as a figure: per controller, the share of runs meeting each criterion
and all of them (`passive_haptic.suite.leaderboard.CRITERIA`) and the mean drag; below, the
task × controller grid of the share of seeds meeting all criteria."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from passive_haptic.suite.leaderboard import CRITERIA, BoardRow


def board_figure(board: list[BoardRow], title: str = "suite leaderboard") -> Figure:
    """Top left, the shares (%) of runs meeting each criterion per controller; top right, the
    mean drag (N); bottom, per task (rows) and controller (columns), the share of its seeds that
    meet all criteria. No pyplot state is touched."""
    tasks = sorted({t for r in board for t in r.per_task})
    fig = Figure(figsize=(12, 5.0 + 0.32 * len(tasks)))
    grid = fig.add_gridspec(2, 2, width_ratios=[3, 1], height_ratios=[4.5, 0.5 + 0.32 * len(tasks)])
    ax_share, ax_force = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    ax_tasks = fig.add_subplot(grid[1, :])
    names = [r.controller for r in board]
    x = np.arange(len(names))
    width = 0.8 / len(CRITERIA)
    for i, criterion in enumerate(CRITERIA):
        offsets = x + (i - (len(CRITERIA) - 1) / 2) * width
        shares = [100 * r.shares[criterion] for r in board]
        bars = ax_share.bar(offsets, shares, width, label=criterion)
        for xo, share in zip(offsets, shares):
            if share == 0:  # a 0 % bar has no height: say so instead of leaving a gap
                ax_share.text(
                    xo, 1.0, "0", ha="center", va="bottom", fontsize=6, color=bars.patches[0].get_facecolor()
                )
    ax_share.set_xticks(x, names, rotation=30, ha="right")
    ax_share.set_ylabel("runs meeting the criterion (%)")
    ax_share.set_ylim(0, 118)  # room for the legend above 100 %
    ax_share.legend(fontsize="small", ncols=len(CRITERIA), loc="upper center")
    ax_share.grid(True, axis="y", alpha=0.3)
    # Horizontal bars: the controller names sit on the y axis of the narrow panel, one per row.
    ax_force.barh(x, [r.mean_tangential_hand_force_N for r in board], color="#777777")
    ax_force.set_yticks(x, names, fontsize="small")
    ax_force.invert_yaxis()  # the same top-to-bottom order as the left panel's left-to-right
    ax_force.set_xlabel("mean drag: tangential hand force (N)")
    ax_force.grid(True, axis="x", alpha=0.3)
    cells = np.array([[r.per_task.get(t, np.nan) for r in board] for t in tasks]) * 100
    image = ax_tasks.imshow(cells, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
    for (i, j), value in np.ndenumerate(cells):
        if np.isfinite(value):
            ax_tasks.text(j, i, f"{value:.0f}", ha="center", va="center", fontsize=7)
    ax_tasks.set_xticks(x, names, rotation=30, ha="right", fontsize="small")
    ax_tasks.set_yticks(np.arange(len(tasks)), tasks, fontsize="small")
    ax_tasks.set_title("seeds meeting all criteria (%), per task", fontsize="medium")
    fig.colorbar(image, ax=ax_tasks, fraction=0.02, pad=0.01)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
