"""Claim 3 (§5.2): without control, contact and non-contact alternate and brake 2 sticks."""

from __future__ import annotations

from typing import Any, Callable

from passive_haptic_lab.reproduction.context import Context, robustness_variants
from passive_haptic_lab.reproduction.criteria import CHATTER_MIN_CONTACTS, STICK2_MIN_CHATTER
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.measures import is_chatter
from passive_haptic_lab.reproduction.results import ClaimResult, count_holding, verdict_from


def _robust_rows(
    ctx: Context,
    controller: str,
    check: Callable[[dict], bool],
    columns: list[tuple[str, Callable[[dict], Any]]],
):
    """Rows over the robustness range: seed-0 figures, then for how many seeds `check` holds
    (`holds` lists those SeedCounts, the beyond-range rows left out)."""
    rows, holds = [], []
    for label, over in robustness_variants(beyond=True):
        s = ctx.summary("plain_wall_50hz", controller, over)
        ok = ctx.seeds_for(check, "plain_wall_50hz", controller, over)
        if "beyond" not in label:
            holds.append(ok)
        rows.append([label] + [f(s) for _, f in columns] + [str(ok)])
    header = ["variant"] + [name for name, _ in columns] + ["holds for seeds"]
    return header, rows, holds


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    cols = [("contacts", lambda s: s["contact_count"]), ("brake 2 stuck", lambda s: s["stick2"])]
    header, rows, holds = _robust_rows(ctx, "none", is_chatter, cols)
    s20 = ctx.summary("plain_wall_20hz", "none")
    ok20 = ctx.seeds_for(is_chatter, "plain_wall_20hz", "none")
    rows.append(["20 Hz VE (plain_wall_20hz)", s20["contact_count"], s20["stick2"], str(ok20)])
    holds.append(ok20)
    verdict = verdict_from(all(holds), bool(holds[0]))
    return render(
        {
            "header": header,
            "rows": rows,
            "holds": holds,
            "nominal": ctx.summary("plain_wall_50hz", "none"),
            "n_seeds": len(ctx.seeds),
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    nominal, holds = d["nominal"], d["holds"]
    expl = (
        f"Without control the handle re-enters the wall {nominal['contact_count']} times "
        f"and brake 2 is stuck {100 * nominal['stick2']:.0f}% of the contact time: after "
        "each contact brake 2 saturates and sticks, with brake 2 stuck the handle can only "
        "move perpendicular to link 1, i.e. it leaves the wall at the approximation angle γ "
        f"(criterion: ≥ {CHATTER_MIN_CONTACTS} contacts and brake 2 stuck ≥ "
        f"{100 * STICK2_MIN_CHATTER:.0f}%; holds for all {d['n_seeds']} seeds in "
        f"{count_holding(holds)} of {len(holds)} variants; figures of seed 0)."
    )
    return ClaimResult(
        3,
        "§5.2",
        "Plain wall, no control: contact and non-contact alternate (points A–D), and brake 2 "
        "sticks during the pull-back.",
        "`passive-haptic run scenarios/plain_wall_50hz.toml --controller none`, and the robustness range",
        {"contacts": str(nominal["contact_count"]), "brake 2 stuck": f"{100 * nominal['stick2']:.0f}%"},
        d["verdict"],
        expl,
        "Figures of seed 0; the last column: for how many noise seeds the "
        "criterion holds.\n\n" + md_table(d["header"], d["rows"]),
        ["plain_wall_paths.png", "plain_wall_signals.png"],
        {"holds": holds},
    )
