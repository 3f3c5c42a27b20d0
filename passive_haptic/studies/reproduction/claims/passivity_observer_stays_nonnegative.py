"""Claim 9 (§5.2, §6): the passivity observer goes negative without control, never with direct
or indirect.
"""

from __future__ import annotations

from passive_haptic.analysis import metrics
from passive_haptic.studies.reproduction.context import Context
from passive_haptic.studies.reproduction.criteria import PASSIVITY_VARIANTS
from passive_haptic.studies.reproduction.formatting import md_table
from passive_haptic.studies.reproduction.results import ClaimResult, verdict_from


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows = []
    checks, nonneg = {}, {}
    for name in ("plain_wall_50hz", "plain_wall_20hz"):
        for label, over, controllers in PASSIVITY_VARIANTS:
            for c in controllers:
                s = ctx.summary(name, c, over)
                ok = ctx.seeds_for(lambda x: x["passivity_min_J"] >= 0, name, c, over)
                rows.append(
                    [
                        name,
                        label,
                        c,
                        s["passivity_min_J"],
                        s["passivity_final_J"],
                        s["passivity_growth_J"],
                        s["passivity_spread_J"],
                        str(ok),
                    ]
                )
                checks[(name, label, c)] = s
                nonneg[(name, label, c)] = ok
    none_neg = all(v.k == 0 for k, v in nonneg.items() if k[2] == "none")
    direct_nonneg = {k: v for k, v in nonneg.items() if k[2] == "direct"}
    indirect_nonneg = {k: v for k, v in nonneg.items() if k[2] == "indirect"}
    direct_grows = {k: v["passivity_growth_J"] > 0 for k, v in checks.items() if k[2] == "direct"}
    parts = [none_neg, all(direct_nonneg.values()), all(indirect_nonneg.values())]
    verdict = verdict_from(all(parts), any(parts))
    return render(
        {
            "rows": rows,
            "checks": checks,
            "nonneg": nonneg,
            "none_negative": none_neg,
            "direct_grows": direct_grows,
            "seeds": ctx.seeds,
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    checks, nonneg, none_neg, rows = d["checks"], d["nonneg"], d["none_negative"], d["rows"]
    direct_nonneg = {k: v for k, v in nonneg.items() if k[2] == "direct"}
    indirect_nonneg = {k: v for k, v in nonneg.items() if k[2] == "indirect"}
    sd = checks[("plain_wall_50hz", "defaults", "direct")]
    sq = checks[("plain_wall_50hz", "F/T noise 0", "direct")]
    si = checks[("plain_wall_50hz", "defaults", "indirect")]
    sn = checks[("plain_wall_50hz", "defaults", "none")]
    nonneg_labels = {k[1] for k, v in direct_nonneg.items() if v and k[0] == "plain_wall_50hz"}
    wide = [
        direct_nonneg[(r, "inward threshold 5 mm/s", "direct")]
        for r in ("plain_wall_50hz", "plain_wall_20hz")
    ]
    grows_text = (
        "and grows after the first contact"
        if sq["passivity_growth_J"] > 0.01
        else "but does not grow after the first contact (growth "
        f"{sq['passivity_growth_J']:.2g} J: with the normal resultant zero the handle "
        "hardly moves along n, so nothing enters the observer)"
    )
    n_seeds = len(d["seeds"])
    expl = (
        f"Without control the observer goes negative (min {sn['passivity_min_J']:.3g} J at "
        f"50 Hz; negative for {'all' if none_neg else 'not all'} {n_seeds} seeds at both "
        f"rates), as the paper says; direct stays ≥ 0 for all seeds only with "
        f"{' or with '.join(sorted(nonneg_labels)) or 'no variant tried'} "
        f"(min {sq['passivity_min_J']:.3g} J) {grows_text}; with the inward threshold at "
        f"5 mm/s it stays ≥ 0 for {wide[0].phrase()} at 50 Hz and {wide[1].phrase()} at "
        f"20 Hz, and with the default 0.05 N noise it goes to {sd['passivity_min_J']:.3g} J "
        f"(≥ 0 for {direct_nonneg[('plain_wall_50hz', 'defaults', 'direct')].phrase()}); "
        f"indirect goes negative (min {si['passivity_min_J']:.3g} J): the chatter its "
        "α = 1 branch leaves in place is what drives the observer negative."
    )
    details = (
        "The common observer W (SPEC §5: ≥ 0 passive), computed alike for every "
        "controller. Growth = W(end) − W(first contact + "
        f"{metrics.SETTLE_S:g} s); spread = max − min of W after that. Figures of "
        "seed 0; the last column: for how many noise seeds W never goes negative.\n\n"
    )
    details += md_table(
        [
            "scenario",
            "variant",
            "controller",
            "min [J]",
            "final [J]",
            "growth [J]",
            "spread [J]",
            "min ≥ 0 for seeds",
        ],
        rows,
    )
    return ClaimResult(
        9,
        "§5.2, §6",
        "Passivity: negative at times without control; never negative with direct or indirect; "
        "growing over time with direct; held near a constant with indirect.",
        "`plain_wall_50hz`, `plain_wall_20hz`, all controllers, F/T noise 0.05 N and 0, "
        f"seeds {d['seeds'][0]}–{d['seeds'][-1]}",
        {
            "min W none/direct/indirect [J]": f"{sn['passivity_min_J']:.3g}/"
            f"{sd['passivity_min_J']:.3g}/"
            f"{si['passivity_min_J']:.3g}"
        },
        d["verdict"],
        expl,
        details,
        ["passivity.png"],
        {
            "none_negative": none_neg,
            "direct_nonnegative": {k: v.holds for k, v in direct_nonneg.items()},
            "indirect_nonnegative": {k: v.holds for k, v in indirect_nonneg.items()},
            "direct_grows": d["direct_grows"],
        },
    )
