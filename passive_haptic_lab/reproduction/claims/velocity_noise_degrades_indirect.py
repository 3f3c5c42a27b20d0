"""Claim 12 (§6): velocity noise degrades the indirect method."""

from __future__ import annotations

from passive_haptic_lab.reproduction.context import Context, seeded
from passive_haptic_lab.reproduction.criteria import (
    MIN_TRAVEL_RATIO,
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
    VELOCITY_NOISES,
)
from passive_haptic_lab.reproduction.formatting import fmt_number, md_table
from passive_haptic_lab.reproduction.results import ClaimResult
from passive_haptic_lab.reproduction.studies import velocity_noise_study


def _velocity_degrades(base: dict, worst: dict) -> bool:
    """Claim 12: the indirect run at the largest velocity noise is worse than without noise."""
    return (
        worst["travel_ratio"] < MIN_TRAVEL_RATIO <= base["travel_ratio"]
        or worst["passivity_min_J"] < base["passivity_min_J"]
        or worst["contact_count"] > base["contact_count"]
    )


def _jam_noise(series: list[dict]) -> float | None:
    """The smallest velocity noise of VELOCITY_NOISES at which the handle jams (None: never)."""
    return min(
        (v for v, s in zip(VELOCITY_NOISES, series) if s["travel_ratio"] < MIN_TRAVEL_RATIO), default=None
    )


def measure(ctx: Context) -> ClaimResult:
    """Runs the velocity-noise study and judges the claim (data only); `render` writes its text."""
    study = velocity_noise_study(ctx)
    s = study["summary"]
    key = "device.velocity_noise_rad_per_s"
    runs = [("plain_wall_50hz", "indirect", {key: v}) for v in VELOCITY_NOISES] + [
        ("plain_wall_50hz", "none", {key: v}) for v in VELOCITY_NOISES
    ]
    m = len(VELOCITY_NOISES)
    high = [i for i, v in enumerate(VELOCITY_NOISES) if v >= 0.2]

    def degrades_of(*ss):
        return _velocity_degrades(ss[0], ss[m - 1])

    def same_of(*ss):
        return all(ss[i]["travel_ratio"] == ss[m + i]["travel_ratio"] for i in high)

    degrades = ctx.over_seeds(degrades_of, runs)
    same_as_none = ctx.over_seeds(same_of, runs)
    specific = ctx.over_seeds(lambda *ss: degrades_of(*ss) and not same_of(*ss), runs)
    verdict = REPRODUCED if specific else (PARTLY if degrades else NOT_REPRODUCED)
    jam = _jam_noise([s[v]["indirect"] for v in VELOCITY_NOISES])
    seed_rows = []
    jams = []
    for seed in ctx.seeds:
        ind = [ctx.summary(n, c, seeded(o, seed)) for n, c, o in runs[:m]]
        non = [ctx.summary(n, c, seeded(o, seed)) for n, c, o in runs[m:]]
        jams.append(_jam_noise(ind))
        seed_rows.append(
            [
                seed,
                fmt_number(jams[-1]) if jams[-1] is not None else "none",
                fmt_number(_jam_noise(non)) if _jam_noise(non) is not None else "none",
                100 * ind[-1]["travel_ratio"],
                degrades_of(*ind, *non),
                same_of(*ind, *non),
            ]
        )
    return render(
        {
            "summary": s,
            "degrades": degrades,
            "same_as_none": same_as_none,
            "jam_noise": jam,
            "jam_noise_by_seed": jams,
            "seed_rows": seed_rows,
            "seeds": ctx.seeds,
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    s, degrades, same_as_none = d["summary"], d["degrades"], d["same_as_none"]
    jams = d["jam_noise_by_seed"]
    vmax = VELOCITY_NOISES[-1]
    base, worst = s[VELOCITY_NOISES[0]]["indirect"], s[vmax]["indirect"]
    found = [j for j in jams if j is not None]
    jam_text = (
        f"{min(found):g}–{max(found):g}"
        if found and min(found) != max(found)
        else (f"{found[0]:g}" if found else "")
    )
    stick1 = {v: s[v]["indirect"]["stick_fraction"][0] for v in VELOCITY_NOISES}
    first_jam = min(found) if found else None
    below = [v for v in VELOCITY_NOISES if first_jam is None or v < first_jam]
    pairs = ", ".join(
        f"{v:g}: {s[v]['indirect']['contact_count']}/{s[v]['none']['contact_count']}" for v in below
    )
    same_below = all(
        abs(s[v]["indirect"]["contact_count"] - s[v]["none"]["contact_count"]) <= 2 for v in below
    )
    expl = (
        f"Velocity noise does degrade the indirect run ({degrades.phrase()}), but not "
        f"through its α law: from {jam_text} rad/s on (over the seeds) the handle jams (it "
        f"covers {100 * worst['travel_ratio']:.0f}% of the hand's travel at {vmax:g} rad/s, "
        f"against {100 * base['travel_ratio']:.0f}% without noise, seed 0): the noisy shaft "
        "rates flip the passive constraint's signs, so brake 1 engages too (brake 1 stuck "
        f"{100 * stick1[vmax]:.0f}% of contact at {vmax:g} rad/s, {100 * stick1[VELOCITY_NOISES[0]]:.0f}% "
        f"without noise), and no control jams identically (same travel as no control from 0.2 "
        f"rad/s for {same_as_none.phrase()}); below that indirect's contacts "
        + ("follow no control's" if same_below else "differ from no control's")
        + f" (indirect/none at seed 0, by noise in rad/s: {pairs}); its few contacts and W ≥ 0 "
        "at high noise are the jam, not smoothness."
        if found
        else "Velocity noise up to the largest level tried does not stop the handle, and the "
        "indirect run changes no more than no control's."
    )
    rows = [
        [f"{v:g}"]
        + [
            s[v][c][m_]
            for c in ("none", "direct", "indirect")
            for m_ in ("contact_count", "travel_ratio", "passivity_min_J")
        ]
        for v in VELOCITY_NOISES
    ]
    details = (
        "Travel = handle displacement along the wall / the hand reference's travel "
        "(< 0.8: jammed). Seed 0:\n\n"
    )
    details += md_table(
        [
            "velocity noise [rad/s]",
            "none contacts",
            "none travel",
            "none W min [J]",
            "direct contacts",
            "direct travel",
            "direct W min [J]",
            "indirect contacts",
            "indirect travel",
            "indirect W min [J]",
        ],
        rows,
    )
    details += "\n\nSeed by seed (the velocity noise is drawn from the seed):\n\n"
    details += md_table(
        [
            "seed",
            "indirect jams from [rad/s]",
            "none jams from [rad/s]",
            f"indirect travel at {vmax:g} rad/s [%]",
            "indirect degraded",
            "indirect travel = none's from 0.2 rad/s",
        ],
        d["seed_rows"],
    )
    return ClaimResult(
        12,
        "§6",
        "Velocity noise degrades the indirect method.",
        "`plain_wall_50hz`, `device.velocity_noise_rad_per_s` 0–1 rad/s, seeds "
        f"{d['seeds'][0]}–{d['seeds'][-1]}",
        {
            "indirect travel, noise 0 → max": f"{100 * base['travel_ratio']:.0f}% → "
            f"{100 * worst['travel_ratio']:.0f}%",
            "degraded for": degrades.phrase(),
        },
        d["verdict"],
        expl,
        details,
        ["velocity_noise.png"],
        {
            "degrades": degrades.holds,
            "same_as_none": same_as_none.holds,
            "jam_noise": d["jam_noise"],
            "jam_noise_by_seed": jams,
        },
    )
