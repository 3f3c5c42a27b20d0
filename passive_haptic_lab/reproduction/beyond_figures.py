"""Figures of the "Beyond the paper" section, drawn from `beyond.figure_data` only (no runs).

One figure per scenario of `beyond.FIGURE_SCENARIOS`: the handle's path in the wall frame
(distance along the slide s, penetration δ; the wall surface at δ = 0) and α against time, for
the paper's laws, the extensions and the peers (seed 0).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from passive_haptic_lab.reproduction import beyond

STYLE = {
    "direct": ("tab:blue", "-"),
    "indirect": ("tab:orange", "-"),
    "direct_impedance": ("tab:green", "-"),
    "indirect_robust": ("tab:red", "-"),
    "sdof": ("tab:purple", "--"),
    "band": ("tab:brown", "--"),
}


def paths_and_alpha(name: str, runs: dict) -> Figure:
    """Left: δ along the path; right: α (log scale) against time."""
    fig = Figure(figsize=(12, 4.2))
    ax_path, ax_alpha = fig.subplots(1, 2)
    for c, run in runs.items():
        color, ls = STYLE.get(c, ("k", ":"))
        label = f"{c} ({beyond.LABEL.get(c, '')}, {run['contacts']} contacts)"
        ax_path.plot(run["s_m"] * 1e3, run["penetration_m"] * 1e3, color=color, ls=ls, lw=0.9, label=label)
        ax_alpha.plot(run["t_s"], np.clip(run["alpha"], 1e-7, 1.0), color=color, ls=ls, lw=0.8, label=c)
    ax_path.axhline(0.0, color="k", lw=1.5)
    ax_path.set_xlabel("handle travel along the slide s [mm]")
    ax_path.set_ylabel("penetration δ [mm] (0: wall surface; out of the wall: 0)")
    ax_path.set_title(f"{name}, seed 0: penetration along the path", fontsize=9)
    ax_path.legend(fontsize=7)
    ax_alpha.set_yscale("log")
    ax_alpha.set_xlabel("t [s]")
    ax_alpha.set_ylabel("α (clipped at 1e-7 for the log scale)")
    ax_alpha.set_title(f"{name}, seed 0: α", fontsize=9)
    for ax in (ax_path, ax_alpha):
        ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


def drawers() -> dict:
    """{file name: drawing function of its data} for `figures.DRAWERS`."""
    return {
        f"beyond_{name}.png": (lambda runs, name=name: paths_and_alpha(name, runs))
        for name in beyond.FIGURE_SCENARIOS
    }
