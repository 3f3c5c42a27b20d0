"""Claim 5 (§5.2): the first contact is deep because of the brake's response time; a faster
brake or a slower approach reduces it.
"""

from __future__ import annotations

import numpy as np

from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import (
    DEFAULT_BRAKE_MAX_N_M,
    FIRST_CONTACT_WINDOW_S,
    PHASE_OFFSETS_M,
    TIME_CONSTANTS_S,
    WEAK_BRAKE_MAX_N_M,
)
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult, verdict_from
from passive_haptic_lab.reproduction.studies import (
    brake_time_constant_study,
    contact_speed_study,
    first_contact_penetrations,
)


def measure(ctx: Context) -> ClaimResult:
    """Runs the studies and judges the claim (data only); `render` writes its text."""
    tc = brake_time_constant_study(ctx)
    sp = contact_speed_study(ctx)
    phase = first_contact_penetrations(ctx, {"wall.update_rate_hz": 50})[0]
    curves = tc["curves"]
    default_curves = [k for k in curves if k[1] == DEFAULT_BRAKE_MAX_N_M]
    faster_brake = all(all(b > a for a, b in zip(curves[k], curves[k][1:])) for k in default_curves)
    order = np.argsort(sp["speed_m_per_s"])
    pen_sorted = np.asarray(sp["penetration_m"])[order]
    slower_approach = bool(np.all(np.diff(pen_sorted) > 0))
    pen50 = curves[(50, DEFAULT_BRAKE_MAX_N_M)]
    brake_span = pen50[-1] - pen50[0]
    rates = tc["rates"]
    rate_span = max(rates.values()) - min(rates.values())
    brake_dominates = brake_span > rate_span
    verdict = verdict_from(
        faster_brake and slower_approach and brake_dominates, faster_brake or slower_approach
    )
    return render(
        {
            "tc": tc,
            "sp": sp,
            "order": order,
            "pen_sorted": pen_sorted,
            "brake_span": brake_span,
            "rate_span": rate_span,
            "faster_brake": faster_brake,
            "slower_approach": slower_approach,
            "brake_dominates": brake_dominates,
            "verdict": verdict,
            "phase_m": (min(phase), max(phase)),
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    tc, sp, order, pen_sorted = d["tc"], d["sp"], d["order"], d["pen_sorted"]
    brake_span, rate_span = d["brake_span"], d["rate_span"]
    curves, rates = tc["curves"], tc["rates"]
    pen50 = curves[(50, DEFAULT_BRAKE_MAX_N_M)]
    weak = curves[(50, WEAK_BRAKE_MAX_N_M)]
    both = d["faster_brake"] and d["slower_approach"]
    which = (
        "A faster brake and a slower approach both reduce"
        if both
        else (
            "A faster brake reduces, but a slower approach does not always reduce,"
            if d["faster_brake"]
            else (
                "A slower approach reduces, but a faster brake does not always reduce,"
                if d["slower_approach"]
                else "Neither a faster brake nor a slower approach reduces"
            )
        )
    )
    weak_span = weak[-1] - weak[0]
    expl = (
        f"{which} the first-contact penetration "
        f"(no control, averaged over the VE sampling phase: {1e3 * pen50[-1]:.2f} mm at "
        f"τ = {TIME_CONSTANTS_S[-1] * 1e3:.0f} ms → {1e3 * pen50[0]:.2f} mm at "
        f"{TIME_CONSTANTS_S[0] * 1e3:.0f} ms; {1e3 * pen_sorted[-1]:.2f} mm at "
        f"{sp['speed_m_per_s'][order[-1]]:.3f} m/s → {1e3 * pen_sorted[0]:.2f} mm at "
        f"{sp['speed_m_per_s'][order[0]]:.3f} m/s), "
        + (
            "and the brake's response is what makes it deep: "
            if d["brake_dominates"]
            else "but the brake's response is not what makes it deep here: "
        )
        + f"τ changes it by {1e3 * brake_span:.2f} mm while the VE rate "
        f"changes it by {1e3 * rate_span:.2f} mm (20→1000 Hz)"
        + (
            ""
            if d["brake_dominates"]
            else ", because the modelled brake (1 N·m, ×4 reduction) is far stronger than the 3 N hand"
        )
        + f"; with a {WEAK_BRAKE_MAX_N_M:g} N·m brake τ changes it by {1e3 * weak_span:.2f} mm "
        f"({1e3 * weak[0]:.2f} → {1e3 * weak[-1]:.2f} mm over 5–40 ms)"
        + (", more than with the default brake." if weak_span > brake_span else ".")
    )
    header = ["τ [ms]"] + [f"{r} Hz VE, {m:g} N·m [mm]" for r, m in curves]
    rows = [[f"{t * 1e3:g}"] + [curves[k][i] * 1e3 for k in curves] for i, t in enumerate(TIME_CONSTANTS_S)]
    details = (
        f"First-contact penetration: max δ within {FIRST_CONTACT_WINDOW_S * 1e3:.0f} ms "
        f"of the first contact, no control (direct and indirect use α = 1 until then), "
        f"averaged over {len(PHASE_OFFSETS_M)} start positions "
        f"{1e3 * PHASE_OFFSETS_M[0]:g}–{1e3 * PHASE_OFFSETS_M[-1]:g} mm apart so the "
        "phase of the VE sampling at the crossing averages out (at 50 Hz the start "
        f"position alone moves it from {1e3 * d['phase_m'][0]:.2f} to {1e3 * d['phase_m'][1]:.2f} "
        "mm). The brake lag's time constant τ is set "
        "directly (`brake_response_reading = time_constant`).\n\n"
    )
    details += md_table(header, rows)
    details += '\n\nThe three readings of the paper\'s "response time about 20 ms" (50 Hz VE, 1 N·m):\n\n'
    details += md_table(
        ["reading", "τ [ms]", "first-contact penetration [mm]"],
        [[r, t * 1e3, p * 1e3] for r, t, p in tc["readings"]],
    )
    details += "\n\nvs the VE update rate (default brake):\n\n"
    details += md_table(
        ["VE rate [Hz]", "first-contact penetration [mm]"], [[r, p * 1e3] for r, p in rates.items()]
    )
    details += (
        "\n\nvs the contact speed (50 Hz VE, default brake; a slower approach by a "
        "more damped hand, `operator.damping_N_s_per_m`):\n\n"
    )
    details += md_table(
        ["hand damping [N·s/m]", "contact speed [m/s]", "first-contact penetration [mm]"],
        [[b, v, p * 1e3] for b, v, p in zip(sp["damping"], sp["speed_m_per_s"], sp["penetration_m"])],
    )
    return ClaimResult(
        5,
        "§5.2",
        "The first contact penetrates deeply because of the brake's response time; a faster "
        "brake or a slower approach reduces it.",
        "`plain_wall_50hz` (no control), brake time constant 5–40 ms at 50 and 1000 Hz VE, "
        "hand damping 10–80 N·s/m (contact speed), VE rate 20–1000 Hz",
        {
            "penetration τ = 5 → 40 ms [mm]": f"{1e3 * pen50[0]:.2f} → {1e3 * pen50[-1]:.2f}",
            "penetration 1000 → 20 Hz VE [mm]": f"{1e3 * rates[1000]:.2f} → {1e3 * rates[20]:.2f}",
        },
        d["verdict"],
        expl,
        details,
        ["brake_time_constant.png", "contact_speed.png"],
        {
            "faster_brake": d["faster_brake"],
            "slower_approach": d["slower_approach"],
            "brake_dominates": d["brake_dominates"],
        },
    )
