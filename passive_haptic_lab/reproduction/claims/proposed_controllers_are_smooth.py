"""Claim 4 (§5.2): direct and indirect give a smooth path after the first contact, brake 2 not
stuck; with the investigation of what makes direct's seeds differ (`exit_drift`).
"""

from __future__ import annotations

import math

from passive_haptic.analysis import metrics
from passive_haptic_lab.reproduction.context import Context, robustness_variants, seeded
from passive_haptic_lab.reproduction.criteria import (
    MIN_TRAVEL_RATIO,
    PROPOSED,
    QUIET_FT,
    SMOOTH_MAX_REENTRIES,
    STICK2_MAX_SMOOTH,
    WIDE_INWARD,
)
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.measures import EXIT_LOOKBACK_S, is_smooth
from passive_haptic_lab.reproduction.results import ClaimResult, SeedCount, count_holding, verdict_from


CLAIM4_VARIANTS: tuple[tuple[str, dict], ...] = (
    ("defaults (F/T noise 0.05 N)", {}),
    ("F/T noise 0", {"device.ft_noise_N": 0.0}),
    ("F/T noise 0.01 N", {"device.ft_noise_N": 0.01}),
    ("F/T noise 0.02 N", {"device.ft_noise_N": 0.02}),
    ("F/T noise 0.2 N", {"device.ft_noise_N": 0.2}),
    ("alpha_reset = immediate", {"controller.alpha_reset": "immediate"}),
    ("alpha_rate_limit_mode = increase_only", {"controller.alpha_rate_limit_mode": "increase_only"}),
    ("alpha_rate_limit_period = brake_response", {"controller.alpha_rate_limit_period": "brake_response"}),
    (
        "increase_only + brake_response",
        {
            "controller.alpha_rate_limit_mode": "increase_only",
            "controller.alpha_rate_limit_period": "brake_response",
        },
    ),
    ("direct inward threshold 5 mm/s", {"controller.inward_threshold_m_per_s": 0.005}),
    ("direct inward threshold 10 mm/s", {"controller.inward_threshold_m_per_s": 0.01}),
    (
        "direct inward threshold 5 mm/s, F/T noise 0.2 N",
        {"controller.inward_threshold_m_per_s": 0.005, "device.ft_noise_N": 0.2},
    ),
    ("direct_reading = literal", {"controller.direct_reading": "literal"}),
    (
        "direct_reading = literal, F/T noise 0",
        {"controller.direct_reading": "literal", "device.ft_noise_N": 0.0},
    ),
    ("stick threshold 0.01 rad/s", {"device.stick_threshold_rad_per_s": 0.01}),
    ("stick threshold 0.2 rad/s", {"device.stick_threshold_rad_per_s": 0.2}),
    (
        "stick threshold 0.01 rad/s, F/T noise 0",
        {"device.stick_threshold_rad_per_s": 0.01, "device.ft_noise_N": 0.0},
    ),
    ("indirect K = 1e-4", {"controller.K": 1e-4}),
    (
        "indirect K = 1e-4, alpha_reset = immediate",
        {"controller.K": 1e-4, "controller.alpha_reset": "immediate"},
    ),
)


# Direct's inward-threshold readings measured seed by seed (claim 4): (label, scenario, overrides).
SEED_TABLE_RUNS: tuple[tuple[str, str, dict], ...] = (
    ("50 Hz, inward threshold 2 mm/s (default)", "plain_wall_50hz", {}),
    ("50 Hz, inward threshold 5 mm/s", "plain_wall_50hz", WIDE_INWARD),
    ("50 Hz, inward threshold 10 mm/s", "plain_wall_50hz", {"controller.inward_threshold_m_per_s": 0.01}),
    ("20 Hz, inward threshold 5 mm/s", "plain_wall_20hz", WIDE_INWARD),
)
# The rows of SEED_TABLE_RUNS whose chattering seeds `exit_drift` examines.
DRIFT_RUNS = SEED_TABLE_RUNS[1:3]


def _drift_data(ctx: Context) -> dict:
    """What precedes the first exit, per seed, under DRIFT_RUNS: table rows, the `exit_drift`
    dictionaries of the chattering and the smooth seeds, and the chattering seeds."""
    rows: list[list] = []
    chat: list[dict] = []
    stay: list[dict] = []
    chat_seeds = set()
    for label, name, over in DRIFT_RUNS:
        for seed in ctx.seeds:
            s = ctx.summary(name, "direct", seeded(over, seed))
            d = s["exit_drift"]
            smooth = is_smooth(s)
            (stay if smooth else chat).append(d)
            if not smooth:
                chat_seeds.add(seed)
            rows.append(
                [
                    label,
                    seed,
                    s["contact_count"],
                    smooth,
                    d["exit_t_s"],
                    d["start_penetration_m"] * 1e3,
                    d["exit_speed_m_per_s"] * 1e3,
                    d["noise_impulse_min_N_s"] * 1e3,
                    d["noise_max_N"],
                    d["alpha_steps"],
                    d["alpha_median"],
                    d["resultant_noise_corr"],
                ]
            )
    return {"rows": rows, "chat": chat, "stay": stay, "chat_seeds": chat_seeds}


def _drift_text(dd: dict) -> tuple[str, str]:
    """(table, sentence) from `_drift_data`'s data."""
    chat, stay, chat_seeds = dd["chat"], dd["stay"], dd["chat_seeds"]
    table = md_table(
        [
            "reading",
            "seed",
            "contacts",
            "smooth",
            "first exit [s]",
            "δ at settling [mm]",
            "outward speed before exit [mm/s]",
            "min running F/T-noise impulse [mN·s]",
            "largest F/T-noise sample [N]",
            f"full α steps in the {EXIT_LOOKBACK_S:g} s before exit",
            "median α",
            "corr((Fh + αFc)·n, noise·n)",
        ],
        dd["rows"],
    )
    exits = [d for d in chat if not math.isnan(d["exit_t_s"])]
    if not exits or not stay:
        return table, (
            "Every seed behaves alike under these readings, so there is no "
            "difference between seeds to explain."
            if not exits
            else "No seed stays smooth under these readings."
        )
    corr = [d["resultant_noise_corr"] for d in chat + stay]
    corr_chat = [d["resultant_noise_corr"] for d in chat if not math.isnan(d["resultant_noise_corr"])]
    imp_c = [1e3 * d["noise_impulse_min_N_s"] for d in exits]
    imp_s = [1e3 * d["noise_impulse_min_N_s"] for d in stay]
    max_c = max(d["noise_max_N"] for d in exits)
    max_s = [d["noise_max_N"] for d in stay]
    steps = [d["alpha_steps"] for d in exits]
    step_pen = max((d["step_penetration_max_m"] for d in exits if d["alpha_steps"]), default=math.nan)
    pen0 = [1e3 * d["start_penetration_m"] for d in exits]
    speed = [1e3 * d["exit_speed_m_per_s"] for d in exits]
    separated = max(imp_c) < min(imp_s)
    follows_noise = max(corr) < -0.8
    cancelled = (
        f"the commanded normal resultant (Fh + αFc)·n is minus the F/T noise along n (correlation "
        f"{min(corr):.2f} to {max(corr):.2f} in every seed; by construction, since the resultant "
        "is the true minus the measured hand force, so it shows what the handle feels, not a "
        "cause): Eq. 14 cancels the measured hand force, so the command leaves the handle "
        "nothing along n but the sensor's error, and the handle drifts with it. "
        if follows_noise
        else "the commanded normal resultant (Fh + αFc)·n follows minus the F/T noise along n in "
        f"some seeds only (correlation {min(corr):.2f} to {max(corr):.2f}; "
        f"{min(corr_chat):.2f} to {max(corr_chat):.2f} in those that chatter): where it does, "
        "Eq. 14 leaves the handle nothing along n but the sensor's error; where it does not, α "
        "itself moves (the α = 1 branch), so the sensor's error is not the only thing acting. "
    )
    slow = max(speed) < 5.0
    at_surface = not steps or max(steps) == 0 or step_pen <= 2e-5
    sentence = (
        f"What differs in the seeds where direct still chatters at 5–10 mm/s (seed"
        f"{'s' if len(chat_seeds) > 1 else ''} "
        f"{', '.join(str(x) for x in sorted(chat_seeds))}; figure seed_drift.png), measured on the "
        "signals: "
        + cancelled
        + (
            "The first exit is then a slow outward drift, not one event: δ "
            if slow
            else "Before the first exit δ "
        )
        + f"falls from {min(pen0):.2f}–{max(pen0):.2f} mm to 0 at {min(speed):.1f}–"
        f"{max(speed):.1f} mm/s outward, while the running F/T-noise impulse (the reading "
        f"overstating the hand's push) reaches {min(imp_c):.1f} to {max(imp_c):.1f} mN·s, "
        + (
            f"against no lower than {min(imp_s):.1f} mN·s in the seeds that stay in; "
            if separated
            else f"overlapping the {min(imp_s):.1f} to {max(imp_s):.1f} mN·s of the seeds that stay in; "
        )
        + (
            f"no single F/T excursion triggers it (largest sample {max_c:.2f} N, no larger than "
            f"the {min(max_s):.2f}–{max(max_s):.2f} N of the seeds that stay in)"
            if max_c <= max(max_s)
            else f"the largest F/T-noise sample before an exit is {max_c:.2f} N, against "
            f"{min(max_s):.2f}–{max(max_s):.2f} N in the seeds that stay in"
        )
        + ", and α "
        + (
            f"takes no full rate-limit step in the {EXIT_LOOKBACK_S:g} s before the exit"
            if max(steps) == 0
            else f"takes {min(steps)}–{max(steps)} full rate-limit steps in the {EXIT_LOOKBACK_S:g} s "
            f"before the exit, at δ up to {1e3 * step_pen:.3f} mm"
            + (
                ", i.e. when the handle is already at the surface"
                if at_surface
                else ": the ratchet takes part in some of these exits"
            )
        )
        + "."
    )
    return table, sentence


def _controllers_of(label: str) -> tuple[str, ...]:
    """The controllers a CLAIM4_VARIANTS row applies to (its label names direct- or
    indirect-only readings)."""
    if label.startswith("direct"):
        return ("direct",)
    if "K =" in label:
        return ("indirect",)
    return PROPOSED


def _variant_rows(ctx: Context) -> tuple[list[list], dict[str, dict[str, SeedCount]]]:
    """(table rows, smooth-for-seeds per controller and variant label) over CLAIM4_VARIANTS."""
    rows: list[list] = []
    smooth: dict[str, dict[str, SeedCount]] = {c: {} for c in PROPOSED}
    for label, over in CLAIM4_VARIANTS:
        for c in _controllers_of(label):
            s = ctx.summary("plain_wall_50hz", c, over)
            ok = ctx.seeds_for(is_smooth, "plain_wall_50hz", c, over)
            smooth[c][label] = ok
            rows.append(
                [
                    label,
                    c,
                    s["contact_count"],
                    s["stick2"],
                    s["passivity_min_J"],
                    s["alpha_median_contact"],
                    s["steady_penetration_m"] * 1e3,
                    is_smooth(s),
                    str(ok),
                ]
            )
    return rows, smooth


# The two readings under which direct is smooth at the nominal point: (name, overrides).
ROBUST_READINGS: tuple[tuple[str, dict], ...] = (
    ("a noiseless F/T sensor (`device.ft_noise_N = 0`)", QUIET_FT),
    (
        "the inward threshold at 5 mm/s (`controller.inward_threshold_m_per_s = 0.005`), default F/T noise",
        WIDE_INWARD,
    ),
)


def _robustness(ctx: Context) -> dict[str, dict]:
    """Direct under each of ROBUST_READINGS over the robustness range: name → {"rows",
    "counts"} (seed-0 figures and smooth-for-seeds per variant)."""
    rob: dict[str, dict] = {}
    for name, extra in ROBUST_READINGS:
        rows: list[list] = []
        counts: list[SeedCount] = []
        for label, over in robustness_variants():
            s = ctx.summary("plain_wall_50hz", "direct", {**over, **extra})
            count = ctx.seeds_for(is_smooth, "plain_wall_50hz", "direct", {**over, **extra})
            counts.append(count)
            rows.append(
                [
                    label,
                    s["contact_count"],
                    s["stick2"],
                    s["passivity_min_J"],
                    s["steady_penetration_m"] * 1e3,
                    is_smooth(s),
                    str(count),
                ]
            )
        rob[name] = {"rows": rows, "counts": counts}
    return rob


def _seed_rows(ctx: Context) -> list[list]:
    """Direct seed by seed under SEED_TABLE_RUNS: contacts / brake 2 stuck / passivity min."""
    seed_rows = []
    for label, name, over in SEED_TABLE_RUNS:
        cells = [
            f"{s['contact_count']}/{s['stick2']:.2f}/{s['passivity_min_J']:.1f}"
            for s in ctx.seed_summaries(name, "direct", over)
        ]
        seed_rows.append([label] + cells + [str(ctx.seeds_for(is_smooth, name, "direct", over))])
    return seed_rows


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows, smooth = _variant_rows(ctx)
    d, i = smooth["direct"], smooth["indirect"]
    default = CLAIM4_VARIANTS[0][0]
    verdict = verdict_from(
        d[default].holds and i[default].holds,
        any(v.holds for v in d.values()) or any(v.holds for v in i.values()),
    )
    return render(
        {
            "rows": rows,
            "smooth": smooth,
            "robust": _robustness(ctx),
            "seed_rows": _seed_rows(ctx),
            "drift": _drift_data(ctx),
            "seeds": ctx.seeds,
            "verdict": verdict,
            "direct": ctx.summary("plain_wall_50hz", "direct"),
            "direct_quiet": ctx.summary("plain_wall_50hz", "direct", QUIET_FT),
            "direct_wide": ctx.summary("plain_wall_50hz", "direct", WIDE_INWARD),
            "indirect": ctx.summary("plain_wall_50hz", "indirect"),
        }
    )


def _explanation(data: dict, drift_sentence: str) -> str:
    """The verdict's sentence from `measure`'s data (every finding conditional on it)."""
    d, i = data["smooth"]["direct"], data["smooth"]["indirect"]
    default = CLAIM4_VARIANTS[0][0]
    nd, nq, nw, ni = (data[k] for k in ("direct", "direct_quiet", "direct_wide", "indirect"))
    rq, rw = (count_holding(v["counts"]) for v in data["robust"].values())
    n_rob = len(next(iter(data["robust"].values()))["counts"])
    quiet = d["F/T noise 0"]
    wide = d["direct inward threshold 5 mm/s"]
    wider = d["direct inward threshold 10 mm/s"]
    holding = [label for label, v in d.items() if v.holds]
    holding_i = [label for label, v in i.items() if v.holds]
    text = (
        f"At the defaults {'neither proposed controller is' if not (d[default] or i[default]) else 'not both are'} "
        f"smooth (direct {nd['contact_count']} contacts, brake 2 stuck "
        f"{100 * nd['stick2']:.0f}%, smooth for {d[default].phrase()}; indirect "
        f"{ni['contact_count']}, {100 * ni['stick2']:.0f}%, {i[default].phrase()}). "
    )
    quiet_figs = (
        f"{nq['contact_count']} contact{'s' if nq['contact_count'] != 1 else ''}, brake 2 stuck "
        f"{100 * nq['stick2']:.0f}% at seed 0"
    )
    if quiet.holds:
        text += (
            f"Direct is smooth with a noiseless F/T sensor ({quiet_figs}; {quiet.phrase()}; "
            f"{rq} of {n_rob} robustness variants for all seeds)"
            + (", the only reading varied here that holds across seeds" if holding == ["F/T noise 0"] else "")
            + ". "
        )
    else:
        text += (
            f"With a noiseless F/T sensor it is not smooth either ({quiet_figs}; smooth for "
            f"{quiet.phrase()}; {rq} of {n_rob} robustness variants smooth for all seeds). "
        )
    wide_figs = (
        f"seed 0: {nw['contact_count']} contact{'s' if nw['contact_count'] != 1 else ''}, steady "
        f"penetration {1e3 * nw['steady_penetration_m']:.1f} mm"
    )
    text += (
        f"With our reading's inward threshold raised from 2 to 5 mm/s it is smooth for "
        f"{wide.phrase()} ({wide_figs}; 10 mm/s: {wider.k} of {wider.n}; over the robustness "
        f"range {rw} of {n_rob} variants are smooth for all seeds)"
        + (", so it counts. " if wide.holds else ", so it does not count. ")
    )
    if holding or holding_i:
        text += (
            "Readings under which a proposed controller is smooth for every seed: "
            + ", ".join([f"direct with {x}" for x in holding] + [f"indirect with {x}" for x in holding_i])
            + ". "
        )
    else:
        text += "No reading varied here makes either controller smooth for every seed. "
    ratio = 0.01 / nd["alpha_median_contact"] if nd["alpha_median_contact"] > 0 else math.inf
    law_alpha = nq["alpha_median_contact"]
    text += (
        "Eq. 14 cancels the measured hand force along n, so the law gives the handle no normal "
        "stiffness or damping and it drifts with any error of the F/T reading (noise or a "
        "constant bias) or of α (the soft friction row of earlier reports damped it; see "
        '"What changed"); at the default 2 mm/s an inward speed that the velocity estimate '
        "sees above the threshold takes the α = 1 branch, and the absolute rate limit adds 0.01 "
        "per tick, "
        + (
            f"{ratio:.0f} times the median α in contact (seed 0)"
            if ratio >= 2
            else f"{0.01 / law_alpha:.0f} times the law's own α (median "
            f"{law_alpha:.2g} in contact with a noiseless sensor; at the defaults the median, "
            f"{nd['alpha_median_contact']:.2g}, is set by these excursions themselves)"
        )
        + ": brake 2 saturates, kicks the handle out and sticks (a ratchet; see "
        '"Mechanisms, measured" for how many exits it precedes, seeds 0–5). '
        + drift_sentence
        + " Indirect takes Eq. 24's α = 1 branch whenever v·fc1 ≥ 0 or Wc ≥ 0 (not because the "
        "handle is still: it almost never is), its formula value carries no hand-force "
        "information, and it "
        + (
            "chatters like no control in every reading and K tried."
            if not holding_i
            else "is smooth only under the readings named above."
        )
    )
    return text


def _details(data: dict, drift_table: str) -> str:
    """The claim's tables from `measure`'s data."""
    rob_tables = [
        f"Direct with {name}, over the robustness range (figures of seed "
        "0):\n\n"
        + md_table(
            [
                "variant",
                "contacts",
                "brake 2 stuck",
                "passivity min [J]",
                "steady penetration [mm]",
                "smooth (seed 0)",
                "smooth for seeds",
            ],
            r["rows"],
        )
        for name, r in data["robust"].items()
    ]
    details = (
        f"Criterion (smooth): at most {SMOOTH_MAX_REENTRIES} re-entry after the first "
        f"contact, brake 2 stuck at most {100 * STICK2_MAX_SMOOTH:.0f}% of the contact "
        f"time, and the handle covering at least {100 * MIN_TRAVEL_RATIO:.0f}% of the "
        "hand's travel (not jammed). Scenario `plain_wall_50hz`, one parameter or "
        "reading changed per row; figures of seed 0, the last column for how many "
        "noise seeds the criterion holds.\n\n"
    )
    details += md_table(
        [
            "variant",
            "controller",
            "contacts",
            "brake 2 stuck",
            "passivity min [J]",
            "median α in contact",
            "steady penetration [mm]",
            "smooth (seed 0)",
            "smooth for seeds",
        ],
        data["rows"],
    )
    details += "\n\n" + "\n\n".join(rob_tables)
    details += (
        "\n\nDirect seed by seed: contacts / brake 2 stuck / passivity min [J] for each noise seed.\n\n"
    )
    details += md_table(
        ["reading"] + [f"seed {seed}" for seed in data["seeds"]] + ["smooth for seeds"], data["seed_rows"]
    )
    details += (
        "\n\nWhat precedes the first exit from the wall after the first contact has "
        f"settled ({metrics.SETTLE_S:g} s), direct, per seed (`exit_drift`: noise = F/T "
        "reading − true hand force along the outward normal n; the running impulse is "
        "∫ noise dt from settling to the exit, or to the end of the run if the handle "
        "stays in; negative = the reading overstates the hand's push):\n\n"
    )
    return details + drift_table


def render(data: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    d = data["smooth"]["direct"]
    nd, nq, nw, ni = (data[k] for k in ("direct", "direct_quiet", "direct_wide", "indirect"))
    wide = d["direct inward threshold 5 mm/s"]
    drift_table, drift_sentence = _drift_text(data["drift"])
    seeds = data["seeds"]
    return ClaimResult(
        4,
        "§5.2",
        "Direct and indirect control: a smooth path after the first contact, and brake 2 does not stick.",
        "`plain_wall_50hz` with `--controller direct` / `indirect`, readings of SPEC §5 and "
        f"sensor noise varied, seeds {seeds[0]}–{seeds[-1]}",
        {
            "contacts direct/indirect": f"{nd['contact_count']}/{ni['contact_count']}",
            "direct, noiseless F/T": f"{nq['contact_count']} contact{'s' if nq['contact_count'] != 1 else ''}, stuck "
            f"{100 * nq['stick2']:.0f}% at seed 0; smooth for "
            f"{d['F/T noise 0'].phrase()}",
            "direct, inward threshold 5 mm/s": f"{nw['contact_count']} contact{'s' if nw['contact_count'] != 1 else ''}, stuck "
            f"{100 * nw['stick2']:.0f}% at seed 0; smooth for "
            f"{wide.phrase()}",
        },
        data["verdict"],
        _explanation(data, drift_sentence),
        _details(data, drift_table),
        ["plain_wall_paths.png", "plain_wall_signals.png", "ft_noise.png", "seed_drift.png"],
        {"smooth": data["smooth"], "robust": {k: v["counts"] for k, v in data["robust"].items()}},
    )
