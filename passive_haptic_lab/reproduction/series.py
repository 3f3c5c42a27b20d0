"""The compute phase's figure data: every series a report figure draws, taken from the runs.

`figure_data(ctx, names)` runs (through the `Context` cache) whatever the named figures need
and returns plain arrays, numbers and the studies' dictionaries, keyed by figure file name;
`figures.py` draws from that dictionary alone and never starts a run. The figure of the
plain-wall signals keeps its four `RunResult`s (their recordings are its data).
"""

from __future__ import annotations

import numpy as np

from passive_haptic.analysis import masks
from passive_haptic.control import force_approximation
from passive_haptic_lab.reproduction import studies as st
from passive_haptic_lab.reproduction.claims.fme_regions_display_nearest_reference import (
    fig3_classification,
)
from passive_haptic_lab.reproduction.claims.proposed_controllers_are_smooth import DRIFT_RUNS
from passive_haptic_lab.reproduction.context import Context, robustness_variants, seeded
from passive_haptic_lab.reproduction.criteria import QUIET_FT
from passive_haptic_lab.reproduction.measures import gamma_deg, is_smooth

PULLOUT_SPEED_M_PER_S = 0.05  # the withdraw speed the pull-out figure shows
PULLOUT_WINDOW_S = (-0.05, 0.3)  # around the end of the press
# (controller, overrides, label) of the plain-wall runs the path, signal, tangential-force and
# passivity figures compare.
PLAIN_WALL_RUNS: tuple[tuple[str, dict, str], ...] = (
    ("none", {}, "none"),
    ("direct", {}, "direct"),
    ("indirect", {}, "indirect"),
    ("direct", QUIET_FT, "direct, F/T noise 0"),
)
FIG3_DIRECTIONS = 360


def _fig3(ctx: Context) -> dict:
    d = fig3_classification(FIG3_DIRECTIONS)
    G = d["G"]
    scale = float(np.linalg.norm(np.linalg.inv(G).T, axis=0).max())
    rays = []
    for a in np.linspace(0, 2 * np.pi, FIG3_DIRECTIONS, endpoint=False):
        Fd = np.array([np.cos(a), np.sin(a)]) * scale
        region, _, _ = force_approximation.approximate_two(Fd, G, d["shaft_rate"], np.zeros(2), 1e-9)
        rays.append((Fd, region))
    return {
        "G": G,
        "v": d["v"],
        "scale": scale,
        "rays": rays,
        "references": force_approximation.reference_forces_two(G),
    }


def _pullout(ctx: Context) -> dict:
    out = {}
    for name in ("pullout_50hz", "pullout_20hz"):
        curves = {}
        for c in ("none", "tdpc", "direct", "indirect"):
            r = ctx.result(name, c, {"operator.withdraw_speed_m_per_s": PULLOUT_SPEED_M_PER_S})
            rec, sc = r.recording, r.scenario
            t = rec["t_s"]
            t0 = sc.operator.press_duration_s
            sel = (t > t0 + PULLOUT_WINDOW_S[0]) & (t < t0 + PULLOUT_WINDOW_S[1])
            curves[c] = (t[sel], (rec["hand_force_N"] @ np.asarray(sc.wall.normal))[sel])
        out[name] = {"press_end_s": t0, "curves": curves}
    return {"speed_m_per_s": PULLOUT_SPEED_M_PER_S, "runs": out}


def _paths(ctx: Context) -> dict:
    base = ctx.scenario("plain_wall_50hz")
    runs = []
    for c, over, label in PLAIN_WALL_RUNS:
        r = ctx.result("plain_wall_50hz", c, over)
        runs.append((label, r.recording["handle_pos_m"].copy(), r.metrics["contact_count"]))
    return {"runs": runs, "wall_y_m": float(base.wall.point_m[1])}


def _signals(ctx: Context) -> dict:
    return {"results": {label: ctx.result("plain_wall_50hz", c, over) for c, over, label in PLAIN_WALL_RUNS}}


def _gamma(ctx: Context) -> dict:
    runs = []
    for label, over in robustness_variants():
        if label != "nominal" and "rotation" not in label:
            continue
        runs.append((label, *gamma_deg(ctx.result("plain_wall_50hz", "none", over))))
    return {"runs": runs}


def _tangential(ctx: Context) -> dict:
    return {
        "runs": [
            (
                label,
                ctx.summary("plain_wall_50hz", c, over)["tangential_force_by_gamma_N"],
                ctx.summary("plain_wall_50hz", c, over)["push_tan_gamma_by_gamma_N"],
            )
            for c, over, label in PLAIN_WALL_RUNS
        ]
    }


def _passivity(ctx: Context) -> dict:
    out: dict[str, list] = {}
    for name in ("plain_wall_50hz", "plain_wall_20hz"):
        out[name] = []
        for c, over, label in PLAIN_WALL_RUNS:
            rec = ctx.result(name, c, over).recording
            out[name].append((label, rec["t_s"].copy(), rec["passivity_J"].copy()))
    return out


def _seed_drift(ctx: Context) -> dict:
    label, name, over = DRIFT_RUNS[0]
    seeds = []
    for seed in ctx.seeds:
        r = ctx.result(name, "direct", seeded(over, seed))
        rec = r.recording
        t = rec["t_s"]
        noise = (rec["hand_force_meas_N"] - rec["hand_force_N"]) @ np.asarray(r.scenario.wall.normal)
        start = int(np.argmax(masks.settled(t, rec["penetration_m"])))  # 0 without contact
        impulse = np.full(len(t), np.nan)
        impulse[start:] = np.cumsum(noise[start:]) * r.scenario.control_period_s
        smooth = is_smooth(ctx.summary(name, "direct", seeded(over, seed)))
        seeds.append(
            {
                "seed": seed,
                "t_s": t.copy(),
                "penetration_m": rec["penetration_m"].copy(),
                "impulse_N_s": impulse,
                "smooth": smooth,
                "contacts": r.metrics["contact_count"],
            }
        )
    return {"label": label, "scenario": name, "seeds": seeds}


COMPUTE = {
    "fig3_fme.png": _fig3,
    "pullout.png": _pullout,
    "plain_wall_paths.png": _paths,
    "plain_wall_signals.png": _signals,
    "approximation_angle.png": _gamma,
    "tangential_force.png": _tangential,
    "passivity.png": _passivity,
    "seed_drift.png": _seed_drift,
    "ft_noise.png": st.ft_noise_study,
    "brake_time_constant.png": st.brake_time_constant_study,
    "contact_speed.png": st.contact_speed_study,
    "indirect_gain.png": st.indirect_gain_study,
    "velocity_noise.png": st.velocity_noise_study,
    "update_rate.png": lambda ctx: {
        "study": st.update_rate_study(ctx),
        "phase_averaged": st.brake_time_constant_study(ctx)["rates"],
    },
}
STUDY_FIGURES = (
    "update_rate.png",
    "brake_time_constant.png",
    "indirect_gain.png",
    "velocity_noise.png",
    "ft_noise.png",
)


def figure_data(ctx: Context, names) -> dict:
    """{figure file name: its data} for `names`, computed in sorted order (the run cache keeps
    the last `ctx.keep` recordings, so the order fixes which runs are repeated)."""
    return {name: COMPUTE[name](ctx) for name in sorted(names)}
