"""Claim 8 (§5.2, §6): the retarding tangential force grows with γ and is smaller under the
proposed controllers.
"""

from __future__ import annotations

import math

from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import PROPOSED, QUIET_FT
from passive_haptic_lab.reproduction.formatting import fmt_number, md_table
from passive_haptic_lab.reproduction.results import ClaimResult, count_holding, verdict_from


def tangential_grows(s: dict) -> bool:
    """Claim 8, first part: the mean tangential hand force rises from γ bin to γ bin."""
    finite = [x for x in s["tangential_force_by_gamma_N"] if not math.isnan(x)]
    return len(finite) >= 2 and all(b > a for a, b in zip(finite, finite[1:]))


def tangential_less(s: dict, s_none: dict) -> bool:
    """Claim 8, second part: smaller than without control in every γ bin both runs fill."""
    pairs = [
        (a, b)
        for a, b in zip(s["tangential_force_by_gamma_N"], s_none["tangential_force_by_gamma_N"])
        if not (math.isnan(a) or math.isnan(b))
    ]
    return bool(pairs) and all(a < b for a, b in pairs)


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows, grows, less = [], {}, {}
    variants: tuple[tuple[str, dict], ...] = (("defaults", {}), ("F/T noise 0", QUIET_FT))
    for label, over in variants:
        for c in ("none",) + PROPOSED:
            s = ctx.summary("plain_wall_50hz", c, over)
            f = s["tangential_force_by_gamma_N"]
            grows[(c, label)] = ctx.seeds_for(tangential_grows, "plain_wall_50hz", c, over)
            if c != "none":
                less[(c, label)] = ctx.over_seeds(
                    tangential_less, [("plain_wall_50hz", c, over), ("plain_wall_50hz", "none", over)]
                )
            rows.append(
                [label, c]
                + [f"{a:.3g} ({b:.3g})" for a, b in zip(f, s["push_tan_gamma_by_gamma_N"])]
                + [str(grows[(c, label)]), str(less.get((c, label), "—"))]
            )
    grow_ok = grows[("none", "defaults")].holds
    less_ok = list(less.values())
    verdict = verdict_from(grow_ok and all(less_ok), grow_ok or any(less_ok))
    return render(
        {
            "rows": rows,
            "grows": grows,
            "less": less,
            "none": ctx.summary("plain_wall_50hz", "none"),
            "direct_quiet": ctx.summary("plain_wall_50hz", "direct", QUIET_FT),
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    grows, less, rows = d["grows"], d["less"], d["rows"]
    less_ok = list(less.values())
    f_none = d["none"]["tangential_force_by_gamma_N"]
    p_none = d["none"]["push_tan_gamma_by_gamma_N"]
    f_dq = d["direct_quiet"]["tangential_force_by_gamma_N"]
    by_bin = " / ".join(fmt_number(x) for x in f_none)
    expl = (
        f"The tangential hand force grows with γ (no control {by_bin}"
        f" N over the γ bins 0–10°, 10–20°, 20–40°; "
        f"{grows[('none', 'defaults')].phrase()}), "
        + ("but it is not smaller" if not any(less_ok) else "but it is smaller only in some cases")
        + " under the "
        f"proposed controllers (direct, noiseless F/T: {' / '.join(fmt_number(x) for x in f_dq)} N; "
        f"smaller for all seeds in {count_holding(less_ok)} of {len(less_ok)} cases): it follows the "
        f"hand's normal push × tan γ ({' / '.join(fmt_number(x) for x in p_none)} N) for every controller, because "
        "a brake force is a reaction — a stuck brake 2 pushes back only as hard as the hand "
        "pushes, not with the commanded |Fc| — so the paper's |Fc| sin γ > |α Fc| sin γ "
        "comparison does not apply to the force actually felt."
    )
    details = (
        "Mean tangential hand force along +x in steady contact, binned by the "
        "approximation angle γ of the tick; in brackets the mean of the hand's normal "
        "push × tan γ over the same ticks [N] (seed 0); the last two columns: for how "
        "many noise seeds each part holds:\n\n"
    )
    details += md_table(
        ["variant", "controller", "γ 0–10°", "γ 10–20°", "γ 20–40°", "grows with γ", "less than none"], rows
    )
    return ClaimResult(
        8,
        "§5.2, §6",
        "The retarding tangential hand force grows with the approximation angle, and is smaller "
        "under the proposed controllers than without control.",
        "`plain_wall_50hz`, hand force along +x binned by γ, all controllers",
        {"Fh,t by γ bin, none [N]": " / ".join(fmt_number(x, 2) for x in f_none)},
        d["verdict"],
        expl,
        details,
        ["tangential_force.png"],
        {"grows": {k: v.holds for k, v in grows.items()}, "less": {k: v.holds for k, v in less.items()}},
    )
