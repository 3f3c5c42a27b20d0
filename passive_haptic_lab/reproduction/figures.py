"""The report's figures, drawn from the compute phase's data (`series.figure_data`) only.

Every function takes one figure's data and returns a `matplotlib.figure.Figure`; none starts a
run or touches pyplot's global state (no backend switch). `draw_all` saves them with Agg.
"""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from passive_haptic.control import force_approximation
from passive_haptic.output.figures import labels as arrow_labels
from passive_haptic_lab.reproduction.criteria import (
    FT_NOISES,
    GAMMA_PAPER_DEG,
    GAMMA_POINTS_X_M,
    K_VALUES,
    PROPOSED,
    UPDATE_RATES_HZ,
    TIME_CONSTANTS_S,
    VELOCITY_NOISES,
)
from passive_haptic_lab.reproduction.measures import GAMMA_BIN_EDGES_DEG

DPI = 90


def draw_all(data: dict, folder: pathlib.Path, progress=None) -> list[str]:
    """Draws every figure in `data` ({file name: its data}) into `folder`; returns the names."""
    written = []
    for name in sorted(data):
        if progress is not None:
            progress(f"figure {name}")
        fig = DRAWERS[name](data[name])
        FigureCanvasAgg(fig)
        fig.savefig(folder / name, dpi=DPI)
        written.append(name)
    return written


def _fig3(d: dict) -> Figure:
    fig = Figure(figsize=(6, 6))
    ax = fig.subplots()
    colors = {
        force_approximation.REGION_I: "tab:green",
        force_approximation.REGION_II: "tab:orange",
        force_approximation.REGION_ACTIVE: "tab:red",
    }
    labels = {
        force_approximation.REGION_I: "region I: exact",
        force_approximation.REGION_II: "region II: approximated",
        force_approximation.REGION_ACTIVE: "active: Fc = 0",
    }
    seen = set()
    for Fd, region in d["rays"]:
        lab = labels[region] if region not in seen else None
        seen.add(region)
        ax.plot([0, Fd[0]], [0, Fd[1]], color=colors[region], lw=0.6, alpha=0.5, label=lab)
    t = np.linspace(0, 2 * np.pi, 200)
    ell = np.linalg.inv(d["G"].T) @ np.vstack([np.cos(t), np.sin(t)])
    ax.plot(ell[0], ell[1], "k-", lw=1, label="FME ‖Gᵀ F‖ = 1")
    origin = np.zeros(2)
    pending = []
    for name, r in d["references"].items():
        ax.annotate("", xy=r, xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=1.6))
        pending.append(
            arrow_labels.ArrowLabel(name, np.asarray(r, float), origin, dict(fontsize=10, fontweight="bold"))
        )
    vv = d["v"] / np.linalg.norm(d["v"]) * d["scale"] * 0.6
    ax.annotate("", xy=vv, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="blue", lw=2))
    pending.append(arrow_labels.ArrowLabel("v", vv, origin, dict(color="blue", fontsize=10)))
    ax.set_aspect("equal")
    ax.set_title(
        "Fig. 3 configuration (θ = 45°, 90°; l1 = l2; C = I), v along −y:\n"
        "class of each desired-force direction under the per-brake passive constraint",
        fontsize=9,
    )
    legend = ax.legend(loc="lower left", fontsize=8)
    ax.grid(True, lw=0.3)
    # The labels keep clear of each other, the arrows, the FME outline and the legend (placed
    # once the layout is final, as in output/figures/force_approximation.py).
    outline = list(zip(ell.T[:-1], ell.T[1:]))
    arrow_labels.place(ax, pending, segments=outline, obstacles=[legend])
    return fig


def _pullout(d: dict) -> Figure:
    fig = Figure(figsize=(11, 4))
    axes = fig.subplots(1, 2)
    for (name, run), ax in zip(d["runs"].items(), axes):
        for c, (t, fhn) in run["curves"].items():
            dashed = c == "indirect"
            ax.plot(
                t,
                fhn,
                label=c,
                lw=2.5 if dashed else 1.2,
                ls="--" if dashed else "-",
                zorder=2 if dashed else 3,
            )
        ax.axvline(run["press_end_s"], color="0.5", ls=":")
        ax.set_title(
            f"{name}, withdraw {d['speed_m_per_s']:g} m/s (indirect dashed: it coincides with none)",
            fontsize=9,
        )
        ax.set_xlabel("t [s]")
        ax.set_ylabel("hand force along the outward normal Fh·n [N]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _paths(d: dict) -> Figure:
    fig = Figure(figsize=(9, 4))
    ax = fig.subplots()
    for label, pos, contacts in d["runs"]:
        ax.plot(pos[:, 0], pos[:, 1] * 1e3, lw=0.9, label=f"{label} ({contacts} contacts)")
    wall_mm = d["wall_y_m"] * 1e3
    ax.axhline(wall_mm, color="k", lw=2, label="wall surface")
    ax.set_ylim(wall_mm - 7, wall_mm + 3)
    ax.invert_yaxis()
    ax.set_xlabel("handle x [m]")
    ax.set_ylabel(f"handle y [mm] (wall at {wall_mm:g}, inside below the line)")
    ax.set_title("plain_wall_50hz: handle paths (y axis inverted: the wall is at the bottom)", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


def _signals(d: dict) -> Figure:
    from passive_haptic.output.figures import compare

    return compare.compare_figure(d["results"], title="plain_wall_50hz (the paper's Fig. 8 layout)")


def _series(ax, x, ys: dict, xlabel, ylabel, logx=False):
    for label, y in ys.items():
        ax.plot(x, y, "o-", label=label, ms=4)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)


def _ft_noise(d: dict) -> Figure:
    s = d["summary"]
    x = [max(v, 1e-3) for v in FT_NOISES]
    fig = Figure(figsize=(10, 3.8))
    axes = fig.subplots(1, 2)
    xlabel = "F/T noise std [N] (0 drawn at 1e-3)"
    _series(
        axes[0],
        x,
        {c: [s[v][c]["contact_count"] for v in FT_NOISES] for c in PROPOSED},
        xlabel,
        "contacts",
        logx=True,
    )
    _series(
        axes[1],
        x,
        {c: [s[v][c]["stick2"] for v in FT_NOISES] for c in PROPOSED},
        xlabel,
        "brake 2 stuck (share of contact)",
        logx=True,
    )
    fig.suptitle("plain_wall_50hz: F/T sensor noise", fontsize=10)
    fig.tight_layout()
    return fig


def _brake_tau(tc: dict) -> Figure:
    fig = Figure(figsize=(7, 4.2))
    ax = fig.subplots()
    taus = [t * 1e3 for t in TIME_CONSTANTS_S]
    for (rate, tmax), pens in tc["curves"].items():
        ax.plot(taus, [p * 1e3 for p in pens], "o-", label=f"{rate} Hz VE, brake {tmax:g} N·m")
    for i, (reading, tau, pen) in enumerate(tc["readings"]):
        ax.plot(tau * 1e3, pen * 1e3, "k*", ms=10)
        ax.annotate(
            reading, (tau * 1e3, pen * 1e3), textcoords="offset points", xytext=(4, 8 + 12 * i), fontsize=7
        )
    ax.set_xlabel("brake lag time constant τ [ms]")
    ax.set_ylabel("first-contact penetration [mm]")
    ax.set_title(
        "First-contact penetration vs τ (no control, phase-averaged);\n"
        '★ = the three readings of "20 ms" (50 Hz, 1 N·m)',
        fontsize=9,
    )
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _contact_speed(sp: dict) -> Figure:
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    ax.plot(sp["speed_m_per_s"], [p * 1e3 for p in sp["penetration_m"]], "o-")
    for b, v, p in zip(sp["damping"], sp["speed_m_per_s"], sp["penetration_m"]):
        ax.annotate(f"B = {b:g}", (v, p * 1e3), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.set_xlabel("contact speed [m/s]")
    ax.set_ylabel("first-contact penetration [mm]")
    ax.set_title("First-contact penetration vs contact speed (no control, 50 Hz VE)", fontsize=9)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


def _gamma(d: dict) -> Figure:
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for label, x, g in d["runs"]:
        ax.plot(x, g, ".", ms=1.5, label=label)
    ax.plot(GAMMA_POINTS_X_M, GAMMA_PAPER_DEG, "k*", ms=12, label="paper: 3°, 33°")
    ax.set_xlabel("handle x [m]")
    ax.set_ylabel("approximation angle γ [°]")
    ax.set_title("γ along the wall (no control, in-contact ticks)", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, markerscale=6)
    fig.tight_layout()
    return fig


def _tangential(d: dict) -> Figure:
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    edges = GAMMA_BIN_EDGES_DEG
    mids = [(a + b) / 2 for a, b in zip(edges[:-1], edges[1:])]
    for label, felt, predicted in d["runs"]:
        (line,) = ax.plot(mids, felt, "o-", label=label)
        ax.plot(mids, predicted, "x--", color=line.get_color(), lw=0.8, label=f"{label}: normal push × tan γ")
    ax.set_xlabel("approximation angle γ (bin centre) [°]")
    ax.set_ylabel("mean tangential hand force [N]")
    ax.set_title("Retarding force felt along the wall vs γ (plain_wall_50hz, steady contact)", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _passivity(d: dict) -> Figure:
    fig = Figure(figsize=(11, 4))
    axes = fig.subplots(1, 2, sharey=True)
    for (name, runs), ax in zip(d.items(), axes):
        for label, t, W in runs:
            ax.plot(t, W, lw=1, label=label)
        ax.axhline(0, color="0.5", ls=":")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("passivity observer W [J] (≥ 0 passive)")
    fig.tight_layout()
    return fig


def _update_rate(d: dict) -> Figure:
    ur = d["study"]["summary"]
    rates = list(UPDATE_RATES_HZ)
    fig = Figure(figsize=(13, 3.8))
    axes = fig.subplots(1, 3)
    cs = ("none",) + PROPOSED
    _series(
        axes[0],
        rates,
        {c: [ur[r][c]["contact_count"] for r in rates] for c in cs},
        "VE update rate [Hz]",
        "contacts",
        logx=True,
    )
    _series(
        axes[1],
        rates,
        {c: [ur[r][c]["passivity_min_J"] for r in rates] for c in cs},
        "VE update rate [Hz]",
        "passivity min [J]",
        logx=True,
    )
    _series(
        axes[2],
        rates,
        {"none (phase-averaged)": [1e3 * d["phase_averaged"][r] for r in rates]},
        "VE update rate [Hz]",
        "first-contact penetration [mm]",
        logx=True,
    )
    fig.suptitle("plain_wall_50hz with the VE update rate varied", fontsize=10)
    fig.tight_layout()
    return fig


def _gain(K: dict) -> Figure:
    fig = Figure(figsize=(13, 3.8))
    axes = fig.subplots(1, 3)
    for key, ax, label in (
        ("contact_count", axes[0], "contacts"),
        ("passivity_min_J", axes[1], "passivity min [J]"),
        ("alpha_mean", axes[2], "α mean (Fd ≠ 0)"),
    ):
        _series(
            ax,
            list(K_VALUES),
            {f"alpha_reset = {reset}": [s[key] for s in series] for reset, series in K.items()},
            "indirect gain K [W·J]",
            label,
            logx=True,
        )
    fig.suptitle("plain_wall_50hz, indirect: the gain K", fontsize=10)
    fig.tight_layout()
    return fig


def _velocity_noise(d: dict) -> Figure:
    s = d["summary"]
    x = [max(v, 1e-3) for v in VELOCITY_NOISES]
    cs = ("none",) + PROPOSED
    fig = Figure(figsize=(13, 3.8))
    axes = fig.subplots(1, 3)
    xlabel = "velocity noise std [rad/s] (0 drawn at 1e-3)"
    for ax, key, ylabel in (
        (axes[0], "contact_count", "contacts"),
        (axes[1], "travel_ratio", "travel / hand travel"),
        (axes[2], "passivity_min_J", "passivity min [J]"),
    ):
        _series(ax, x, {c: [s[v][c][key] for v in VELOCITY_NOISES] for c in cs}, xlabel, ylabel, logx=True)
    fig.suptitle("plain_wall_50hz: brake-shaft velocity noise", fontsize=10)
    fig.tight_layout()
    return fig


def _seed_drift(d: dict) -> Figure:
    """Claim 4: direct at the first DRIFT_RUNS reading, every seed: δ and the F/T-noise impulse."""
    fig = Figure(figsize=(9, 6))
    axes = fig.subplots(2, 1, sharex=True)
    for s in d["seeds"]:
        style = dict(
            lw=0.8, ls="--" if s["smooth"] else "-", label=f"seed {s['seed']} ({s['contacts']} contacts)"
        )
        axes[0].plot(s["t_s"], s["penetration_m"] * 1e3, **style)
        axes[1].plot(s["t_s"], s["impulse_N_s"] * 1e3, **style)
    axes[0].set_ylabel("penetration δ [mm]")
    axes[0].set_title(f"direct, {d['scenario']}, {d['label']}: solid = chatters, dashed = smooth", fontsize=9)
    axes[1].set_ylabel("running ∫ F/T noise·n dt [mN·s]\n(< 0: reading overstates the push)")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        ax.axhline(0, color="0.5", ls=":")
    axes[0].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    return fig


DRAWERS = {
    "fig3_fme.png": _fig3,
    "pullout.png": _pullout,
    "plain_wall_paths.png": _paths,
    "plain_wall_signals.png": _signals,
    "ft_noise.png": _ft_noise,
    "brake_time_constant.png": _brake_tau,
    "contact_speed.png": _contact_speed,
    "approximation_angle.png": _gamma,
    "tangential_force.png": _tangential,
    "passivity.png": _passivity,
    "update_rate.png": _update_rate,
    "indirect_gain.png": _gain,
    "velocity_noise.png": _velocity_noise,
    "seed_drift.png": _seed_drift,
}


def _add_beyond() -> None:
    from passive_haptic_lab.reproduction import beyond_figures

    DRAWERS.update(beyond_figures.drawers())


_add_beyond()
