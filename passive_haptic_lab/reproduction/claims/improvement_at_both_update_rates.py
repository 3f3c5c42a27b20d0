"""Claim 10 (§6): the improvement holds at both VE update rates (50 Hz and 20 Hz)."""

from __future__ import annotations


from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import (
    IMPROVEMENT_CONTACT_RATIO,
    MIN_TRAVEL_RATIO,
    PASSIVITY_VARIANTS,
)
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult, count_holding, verdict_from


def improvement(s_ctrl: dict, s_none: dict) -> bool:
    """Claim 10's criterion: at most half the contacts of no control, the handle not jammed, and a
    higher passivity minimum."""
    return (
        s_ctrl["contact_count"] <= IMPROVEMENT_CONTACT_RATIO * s_none["contact_count"]
        and s_ctrl["travel_ratio"] >= MIN_TRAVEL_RATIO
        and s_ctrl["passivity_min_J"] > s_none["passivity_min_J"]
    )


def improvement_displayed(s_ctrl: dict, s_none: dict) -> bool:
    """`improvement` with the displayed observer (SPEC §9) in place of the paper's."""
    return (
        s_ctrl["contact_count"] <= IMPROVEMENT_CONTACT_RATIO * s_none["contact_count"]
        and s_ctrl["travel_ratio"] >= MIN_TRAVEL_RATIO
        and s_ctrl["passivity_displayed_min_J"] > s_none["passivity_displayed_min_J"]
    )


def _rates_text(flags) -> str:
    return " and ".join(r for r, ok in zip(("50 Hz", "20 Hz"), flags) if ok) or "neither rate"


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows: list[list] = []
    better, better_displayed, fewer = {}, {}, {}
    for rate_name in ("plain_wall_50hz", "plain_wall_20hz"):
        for label, over, controllers in PASSIVITY_VARIANTS:
            sn = ctx.summary(rate_name, "none", over)
            for c in (c for c in controllers if c != "none"):
                s = ctx.summary(rate_name, c, over)
                ok = ctx.over_seeds(improvement, [(rate_name, c, over), (rate_name, "none", over)])
                better[(rate_name, label, c)] = ok
                better_displayed[(rate_name, label, c)] = ctx.over_seeds(
                    improvement_displayed, [(rate_name, c, over), (rate_name, "none", over)]
                )
                fewer[(rate_name, label, c)] = (
                    s["contact_count"] <= IMPROVEMENT_CONTACT_RATIO * sn["contact_count"]
                )
                rows.append(
                    [
                        rate_name,
                        label,
                        c,
                        f"{s['contact_count']} vs {sn['contact_count']}",
                        f"{s['passivity_min_J']:.3g} vs {sn['passivity_min_J']:.3g}",
                        improvement(s, sn),
                        str(ok),
                    ]
                )
    defaults = [v for k, v in better.items() if k[1] == "defaults"]
    verdict = verdict_from(all(defaults), any(better.values()))
    return render(
        {
            "rows": rows,
            "better": better,
            "better_displayed": better_displayed,
            "fewer_contacts": fewer,
            "verdict": verdict,
            "seeds": ctx.seeds,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    rows, better, seeds = d["rows"], d["better"], d["seeds"]
    defaults = [v for k, v in better.items() if k[1] == "defaults"]
    rates = ("plain_wall_50hz", "plain_wall_20hz")
    direct_quiet = [better[(r, "F/T noise 0", "direct")] for r in rates]
    indirect_quiet = [better[(r, "F/T noise 0", "indirect")] for r in rates]
    direct_wide = [better[(r, "inward threshold 5 mm/s", "direct")] for r in rates]
    indirect_any = [any(v for k, v in better.items() if k[0] == r and k[2] == "indirect") for r in rates]
    failing = [k for k, v in better.items() if k[1] == "defaults" and not v]
    by_contacts = sum(not d["fewer_contacts"][k] for k in failing)
    displayed = [v for k, v in d["better_displayed"].items() if k[1] == "defaults"]
    expl = (
        f"Criterion: at most half the contacts of no control, the handle not jammed, and a "
        f"higher passivity minimum (the paper's observer), for every seed. At the defaults it "
        f"holds in {count_holding(defaults)} of {len(defaults)} controller × rate cases"
        + (
            f" (of the {len(failing)} that fail, {by_contacts} fail on contacts at seed 0: the "
            "smaller passivity deficit comes with more than half of no control's contacts)"
            if failing and by_contacts
            else ""
        )
        + f"; with the displayed observer in its place {count_holding(displayed)} of "
        f"{len(displayed)}. Direct with a noiseless F/T sensor improves at "
        f"{_rates_text(direct_quiet)} ({direct_quiet[0].phrase()} at 50 Hz); with the inward threshold at 5 mm/s it "
        f"improves for {direct_wide[0].phrase()} at 50 Hz and {direct_wide[1].phrase()} at "
        f"20 Hz, so it counts at {_rates_text(direct_wide)}"
        + ("" if all(direct_wide) or not any(direct_wide) else " only")
        + "; indirect improves at "
        f"{_rates_text(indirect_any)} in any variant (noiseless F/T: "
        f"{_rates_text(indirect_quiet)}); see the update-rate study for 20–1000 Hz."
    )
    details = "Figures of seed 0; the last column: for how many noise seeds the criterion holds.\n\n"
    details += md_table(
        [
            "scenario",
            "variant",
            "controller",
            "contacts (vs none)",
            "passivity min [J] (vs none)",
            "improves (seed 0)",
            "improves for seeds",
        ],
        rows,
    )
    return ClaimResult(
        10,
        "§6",
        "The improvement holds for both virtual-environment update rates (50 Hz and 20 Hz).",
        "`plain_wall_50hz`, `plain_wall_20hz`; update-rate study 20, 50, 100, 1000 Hz; seeds "
        f"{seeds[0]}–{seeds[-1]}",
        {"improves at defaults for all seeds": f"{count_holding(defaults)}/{len(defaults)}"},
        d["verdict"],
        expl,
        details,
        ["update_rate.png"],
        {k: v.holds for k, v in better.items()},
    )
