"""The sensitivity studies and open-question tables, as data (each cached on the Context)."""

from __future__ import annotations

from typing import Callable

import numpy as np

from passive_haptic_lab import redundancy
from passive_haptic_lab.reproduction.context import Context, load_shipped
from passive_haptic_lab.reproduction.criteria import (
    DEFAULT_BRAKE_MAX_N_M,
    FIRST_CONTACT_RUN_S,
    FT_NOISES,
    HAND_DAMPINGS,
    K_VALUES,
    PHASE_OFFSETS_M,
    PROPOSED,
    QUIET_FT,
    TIME_CONSTANTS_S,
    UPDATE_RATES_HZ,
    VELOCITY_NOISES,
    WEAK_BRAKE_MAX_N_M,
)
from passive_haptic_lab.reproduction.measures import (
    is_smooth,
    normal_velocity_estimate_error,
    unstick_events,
)


def _cached(ctx: Context, name: str, build: Callable[[], dict]) -> dict:
    store = ctx.__dict__.setdefault("_studies", {})
    if name not in store:
        store[name] = build()
    return store[name]


def update_rate_study(ctx: Context) -> dict:
    def build():
        return {
            "summary": {
                r: {
                    c: ctx.summary("plain_wall_50hz", c, {"wall.update_rate_hz": r})
                    for c in ("none",) + PROPOSED
                }
                for r in UPDATE_RATES_HZ
            }
        }

    return _cached(ctx, "update_rate", build)


def first_contact_penetrations(
    ctx: Context, overrides: dict | None = None, controller: str = "none"
) -> tuple[list[float], list[float]]:
    """(penetrations, contact speeds) of the first contact, one per start of PHASE_OFFSETS_M.

    Each run starts the handle a little further from the wall, so the crossing falls at a
    different phase of the VE's sampling period; short runs (FIRST_CONTACT_RUN_S).
    """
    base = load_shipped("plain_wall_50hz")
    sx, sy = base.operator.start_m
    nx, ny = base.wall.normal
    pens, speeds = [], []
    for offset in PHASE_OFFSETS_M:
        over = {
            **(overrides or {}),
            "duration_s": FIRST_CONTACT_RUN_S,
            "operator.start_m": [sx + offset * nx, sy + offset * ny],
        }
        s = ctx.summary("plain_wall_50hz", controller, over)
        pens.append(s["first_contact_penetration_m"])
        speeds.append(s["contact_speed_m_per_s"])
    return pens, speeds


def first_contact_penetration(
    ctx: Context, overrides: dict | None = None, controller: str = "none"
) -> tuple[float, float]:
    """(penetration, contact speed) of the first contact, averaged over PHASE_OFFSETS_M
    (`first_contact_penetrations`)."""
    pens, speeds = first_contact_penetrations(ctx, overrides, controller)
    return float(np.mean(pens)), float(np.mean(speeds))


def brake_time_constant_study(ctx: Context) -> dict:
    def build():
        curves = {}
        for rate, tmax in (
            (50, DEFAULT_BRAKE_MAX_N_M),
            (1000, DEFAULT_BRAKE_MAX_N_M),
            (50, WEAK_BRAKE_MAX_N_M),
        ):
            curves[(rate, tmax)] = [
                first_contact_penetration(
                    ctx,
                    {
                        "device.brake_response_time_s": tau,
                        "device.brake_response_reading": "time_constant",
                        "device.brake_max_torque_N_m": tmax,
                        "wall.update_rate_hz": rate,
                    },
                )[0]
                for tau in TIME_CONSTANTS_S
            ]
        from passive_haptic.device import brakes as brake

        readings = []
        for reading in ("settling_2pct", "rise_10_90", "time_constant"):
            pen = first_contact_penetration(ctx, {"device.brake_response_reading": reading})[0]
            readings.append((reading, brake.time_constant_s(0.020, reading), pen))
        rates = {r: first_contact_penetration(ctx, {"wall.update_rate_hz": r})[0] for r in UPDATE_RATES_HZ}
        return {"curves": curves, "readings": readings, "rates": rates}

    return _cached(ctx, "brake_tau", build)


def contact_speed_study(ctx: Context) -> dict:
    def build():
        speeds, pens = [], []
        for damping in HAND_DAMPINGS:
            pen, speed = first_contact_penetration(ctx, {"operator.damping_N_s_per_m": damping})
            speeds.append(speed)
            pens.append(pen)
        return {"damping": list(HAND_DAMPINGS), "speed_m_per_s": speeds, "penetration_m": pens}

    return _cached(ctx, "contact_speed", build)


def indirect_gain_study(ctx: Context) -> dict:
    def build():
        out = {}
        for reset in ("rate_limited", "immediate"):
            out[reset] = [
                ctx.summary(
                    "plain_wall_50hz", "indirect", {"controller.K": K, "controller.alpha_reset": reset}
                )
                for K in K_VALUES
            ]
        return out

    return _cached(ctx, "K", build)


def velocity_noise_study(ctx: Context) -> dict:
    def build():
        return {
            "summary": {
                v: {
                    c: ctx.summary("plain_wall_50hz", c, {"device.velocity_noise_rad_per_s": v})
                    for c in ("none",) + PROPOSED
                }
                for v in VELOCITY_NOISES
            }
        }

    return _cached(ctx, "velocity_noise", build)


def ft_noise_study(ctx: Context) -> dict:
    def build():
        return {
            "summary": {
                v: {c: ctx.summary("plain_wall_50hz", c, {"device.ft_noise_N": v}) for c in PROPOSED}
                for v in FT_NOISES
            }
        }

    return _cached(ctx, "ft_noise", build)


ALPHA_READINGS = tuple(
    (period, mode, reset)
    for period in ("control_tick", "brake_response")
    for mode in ("symmetric", "increase_only")
    for reset in ("rate_limited", "immediate")
)


def alpha_readings_study(ctx: Context) -> list:
    """The 8 readings of the α rate limit (SPEC §5), for direct and indirect, 50 Hz and 20 Hz."""

    def build():
        rows = []
        for period, mode, reset in ALPHA_READINGS:
            over = {
                "controller.alpha_rate_limit_period": period,
                "controller.alpha_rate_limit_mode": mode,
                "controller.alpha_reset": reset,
            }
            for name in ("plain_wall_50hz", "plain_wall_20hz"):
                for c in PROPOSED:
                    s = ctx.summary(name, c, over)
                    rows.append(
                        [
                            period,
                            mode,
                            reset,
                            name.removeprefix("plain_wall_"),
                            c,
                            s["contact_count"],
                            s["stick2"],
                            s["passivity_min_J"],
                            s["passivity_final_J"],
                            is_smooth(s),
                        ]
                    )
        return {"rows": rows}

    return _cached(ctx, "alpha_readings", build)["rows"]


def unstick_study(ctx: Context) -> dict:
    """SPEC §5's open question "indirect at v = 0": how brake 2 unsticks, per controller."""

    def build():
        return {c: unstick_events(ctx.result("plain_wall_50hz", c)) for c in ("none",) + PROPOSED}

    return _cached(ctx, "unstick", build)


def direct_reading_study(ctx: Context) -> list:
    """SPEC §5's `direct_reading`: ours vs literal, at the default and a noiseless F/T sensor."""

    def build():
        rows = []
        for reading in ("ours", "literal"):
            for label, over in (("defaults", {}), ("F/T noise 0", QUIET_FT)):
                s = ctx.summary("plain_wall_50hz", "direct", {**over, "controller.direct_reading": reading})
                rows.append(
                    [
                        reading,
                        label,
                        s["contact_count"],
                        s["stick2"],
                        s["passivity_min_J"],
                        s["alpha_median_contact"],
                        is_smooth(s),
                    ]
                )
        return {"rows": rows}

    return _cached(ctx, "direct_reading", build)["rows"]


# (scenario, controller, label, overrides) whose seed dependence the report states.
SEED_DEPENDENCE_RUNS: tuple[tuple[str, str, str, dict], ...] = (
    ("plain_wall_50hz", "none", "defaults", {}),
    ("plain_wall_50hz", "direct", "defaults", {}),
    ("plain_wall_50hz", "direct", "F/T noise 0", QUIET_FT),
    ("plain_wall_50hz", "indirect", "defaults", {}),
    ("plain_wall_20hz", "none", "defaults", {}),
    ("plain_wall_20hz", "indirect", "defaults", {}),
    ("pullout_50hz", "none", "defaults", {}),
    ("pullout_50hz", "indirect", "defaults", {}),
)


def seed_dependence(ctx: Context) -> list:
    """[scenario, controller, variant, distinct runs over ctx.seeds] for SEED_DEPENDENCE_RUNS
    (runs compared by `fingerprint`: 1 means the noise never reaches the run)."""

    def build():
        rows = []
        for name, c, label, over in SEED_DEPENDENCE_RUNS:
            prints = {s["fingerprint"] for s in ctx.seed_summaries(name, c, over)}
            rows.append([name, c, label, len(prints)])
        return {"rows": rows}

    return _cached(ctx, "seed_dependence", build)["rows"]


def default_findings(ctx: Context) -> list:
    """Defaults the lead may want to revisit: each measured both ways (no default is changed)."""
    rows = []
    cases = (
        ("device.stick_threshold_rad_per_s", (0.05, 0.01)),
        ("device.ft_noise_N", (0.05, 0.0)),
        ("controller.inward_threshold_m_per_s", (0.002, 0.005)),
        ("device.encoder_counts_per_rev", (40000, 4096)),
        ("operator.stiffness_N_per_m", (300.0, 1000.0)),
        ("operator.damping_N_s_per_m", (20.0, 5.0)),
    )
    for key, values in cases:
        for v in values:
            for c in ("none",) + PROPOSED:
                s = ctx.summary("plain_wall_50hz", c, {key: v})
                rows.append(
                    [
                        key,
                        f"{v:g}",
                        c,
                        s["contact_count"],
                        s["stick2"],
                        s["passivity_min_J"],
                        s["first_contact_penetration_m"] * 1e3,
                    ]
                )
    return rows


def compute_all(ctx: Context) -> dict:
    """Every sensitivity study and open-question table of a full report, by name."""
    return {
        "update_rate": update_rate_study(ctx),
        "brake_tau": brake_time_constant_study(ctx),
        "contact_speed": contact_speed_study(ctx),
        "K": indirect_gain_study(ctx),
        "velocity_noise": velocity_noise_study(ctx),
        "ft_noise": ft_noise_study(ctx),
        "alpha_readings": alpha_readings_study(ctx),
        "defaults": default_findings(ctx),
        "unstick": unstick_study(ctx),
        "direct_reading": direct_reading_study(ctx),
        "seed_dependence": seed_dependence(ctx),
        "redundancy": redundancy.compute(lambda n, c, seed: ctx.result(n, c, {"seed": seed})),
        "velocity_error": normal_velocity_estimate_error(ctx.result("plain_wall_50hz", "direct", QUIET_FT)),
    }
