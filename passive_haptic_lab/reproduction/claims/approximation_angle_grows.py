"""Claim 7 (§5.2): the approximation angle grows along +x, from about 3° to about 33°."""

from __future__ import annotations


from passive_haptic_lab.reproduction.claims.no_control_chatters import _robust_rows
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import GAMMA_TOLERANCE_DEG, X_BAND_M
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.measures import gamma_grows, gamma_matches
from passive_haptic_lab.reproduction.results import ClaimResult, count_holding, verdict_from


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    cols = [
        ("γ near x = 0.06 m [°]", lambda s: s["gamma_start_deg"]),
        ("γ near x = 0.17 m [°]", lambda s: s["gamma_end_deg"]),
        ("γ min..max [°]", lambda s: f"{s['approx_angle_deg_min']:.1f}..{s['approx_angle_deg_max']:.1f}"),
        ("within ±3° of 3° / 33°", gamma_matches),
    ]
    header, rows, holds = _robust_rows(ctx, "none", gamma_grows, cols)
    header[-1] = "grows ≥ 20° from < 8°, for seeds"
    s = ctx.summary("plain_wall_50hz", "none")
    match = ctx.seeds_for(gamma_matches, "plain_wall_50hz", "none")
    verdict = verdict_from(match.holds and all(holds), match.holds or any(holds))
    return render(
        {"summary": s, "match": match, "holds": holds, "header": header, "rows": rows, "verdict": verdict}
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    s, match, holds = d["summary"], d["match"], d["holds"]
    expl = (
        f"γ grows along +x from {s['gamma_start_deg']:.1f}° near x = 0.06 m to "
        f"{s['gamma_end_deg']:.1f}° near x = 0.17 m (paper: 3° and 33°; criterion ±"
        f"{GAMMA_TOLERANCE_DEG:g}°, met for {match.phrase()}) and grows over the whole "
        f"robustness range ({count_holding(holds)} of {len(holds)} variants for all seeds), but by "
        "construction: the geometry (link lengths, base offset, coupled C) was calibrated to these numbers (SPEC §2), so this "
        "confirms the calibration, not the paper independently."
    )
    return ClaimResult(
        7,
        "§5.2",
        "The approximation angle grows along +x, from about 3° to about 33°.",
        "`passive-haptic run scenarios/plain_wall_50hz.toml --controller none`, γ median over "
        f"contact ticks within ±{X_BAND_M * 1e3:g} mm of each x",
        {"γ at 0.06 / 0.17 m": f"{s['gamma_start_deg']:.1f}° / {s['gamma_end_deg']:.1f}°"},
        d["verdict"],
        expl,
        md_table(d["header"], d["rows"]),
        ["approximation_angle.png"],
        {"holds": holds, "matches": match.holds},
    )
