"""Claim 9 (§5.2, §6): the passivity observer goes negative without control, never with direct
or indirect.
"""

from __future__ import annotations

from passive_haptic.analysis import metrics
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import PASSIVITY_VARIANTS
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult, verdict_from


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
                        1e3 * s["passivity_displayed_min_J"],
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
    quiet = direct_nonneg[("plain_wall_50hz", "F/T noise 0", "direct")]
    growth = sq["passivity_growth_J"]
    if growth > 0.01:
        grows_text = f"and grows after the first contact (growth {growth:.2g} J)"
    elif growth > -0.01:
        grows_text = (
            f"but does not grow after the first contact (growth {growth:.2g} J: with the normal "
            "resultant zero the handle hardly moves along n, so nothing enters the observer)"
        )
    else:
        grows_text = f"and falls after the first contact (growth {growth:.2g} J)"
    n_seeds = len(d["seeds"])
    if nonneg_labels:
        direct_text = f"direct stays ≥ 0 for all seeds only with {' or with '.join(sorted(nonneg_labels))}"
    else:
        direct_text = "direct goes negative for some seed under every variant tried"
    direct_text += (
        f"; with a noiseless F/T sensor its minimum is {sq['passivity_min_J']:.3g} J (≥ 0 for "
        f"{quiet.phrase()}) {grows_text}"
    )

    def share(c_min: float, none_min: float) -> float:
        return 100.0 * (1.0 - c_min / none_min) if none_min < 0 else float("nan")

    disp = (
        "On the displayed observer (SPEC §9: the force the brakes actually apply, from MuJoCo's "
        f"friction-row forces; 50 Hz, seed 0) the same runs give none {1e3 * sn['passivity_displayed_min_J']:.1f} mJ, "
        f"direct {1e3 * sd['passivity_displayed_min_J']:.1f} mJ, indirect "
        f"{1e3 * si['passivity_displayed_min_J']:.1f} mJ: direct removes "
        f"{share(sd['passivity_displayed_min_J'], sn['passivity_displayed_min_J']):.0f}% of no "
        f"control's deficit there, against "
        f"{share(sd['passivity_min_J'], sn['passivity_min_J']):.0f}% by the paper's observer, "
        "which books the command before the torque limit (thousands of newtons the brakes never "
        "display); the verdict keeps the paper's observer, as the claim is the paper's."
    )
    expl = (
        f"Without control the observer goes negative (min {sn['passivity_min_J']:.3g} J at "
        f"50 Hz; negative for {'all' if none_neg else 'not all'} {n_seeds} seeds at both "
        f"rates), as the paper says; {direct_text}; with the inward threshold at "
        f"5 mm/s it stays ≥ 0 for {wide[0].phrase()} at 50 Hz and {wide[1].phrase()} at "
        f"20 Hz, and with the default 0.05 N noise it goes to {sd['passivity_min_J']:.3g} J "
        f"(≥ 0 for {direct_nonneg[('plain_wall_50hz', 'defaults', 'direct')].phrase()}); "
        f"indirect goes negative (min {si['passivity_min_J']:.3g} J"
        + (
            f", ≥ 0 for {indirect_nonneg[('plain_wall_50hz', 'defaults', 'indirect')].phrase()}"
            if indirect_nonneg[("plain_wall_50hz", "defaults", "indirect")].k
            else ""
        )
        + "): the chatter its α = 1 branch leaves in place is what drives the observer "
        "negative. " + disp
    )
    details = (
        "The common observer W (SPEC §5: ≥ 0 passive), computed alike for every "
        "controller. Growth = W(end) − W(first contact + "
        f"{metrics.SETTLE_S:g} s); spread = max − min of W after that. Figures of "
        'seed 0; "min ≥ 0 for seeds": for how many noise seeds W never goes negative; the last '
        "column: the displayed observer's minimum (the same observer on the force the brakes "
        "actually display, SPEC §9).\n\n"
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
            "displayed min [mJ]",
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
