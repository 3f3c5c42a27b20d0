"""The suite leaderboard as a bar figure: per controller, the share of runs meeting each
criterion (`passive_haptic.studies.leaderboard.CRITERIA`), and the mean tangential hand force."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from passive_haptic.studies.leaderboard import CRITERIA, BoardRow


def board_figure(board: list[BoardRow], title: str = "suite leaderboard") -> Figure:
    """Grouped bars: left, the shares (%) of smooth/passive/bounded/free runs per controller;
    right, the mean tangential hand force (N) per controller. No pyplot state is touched."""
    fig = Figure(figsize=(11, 4.5))
    ax_share, ax_force = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 1]})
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
    ax_force.set_xlabel("mean tangential hand force (N)")
    ax_force.grid(True, axis="x", alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
