"""Claim 6 (§5.2): α stays near zero during contact."""

from __future__ import annotations


from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import ALPHA_NEAR_ZERO, PROPOSED
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult, verdict_from


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows: list[list] = []
    ok = {}
    for c in PROPOSED:
        for label, over in (("defaults", {}), ("F/T noise 0", {"device.ft_noise_N": 0.0})):
            s = ctx.summary("plain_wall_50hz", c, over)
            near = ctx.seeds_for(
                lambda x: x["alpha_median_contact"] < ALPHA_NEAR_ZERO, "plain_wall_50hz", c, over
            )
            ok[(c, label)] = near
            rows.append(
                [
                    c,
                    label,
                    s["alpha_median_contact"],
                    s["alpha_share_above_near_zero"],
                    s["alpha_mean"],
                    s["fd_median_contact_N"],
                    str(near),
                ]
            )
    fd_default = ctx.summary("plain_wall_50hz", "direct")["fd_median_contact_N"]
    direct_ok = ok[("direct", "defaults")].holds and ok[("direct", "F/T noise 0")].holds
    indirect_ok = ok[("indirect", "defaults")].holds
    verdict = verdict_from(direct_ok and indirect_ok, direct_ok or indirect_ok)
    sd = ctx.summary("plain_wall_50hz", "direct")
    sq = ctx.summary("plain_wall_50hz", "direct", {"device.ft_noise_N": 0.0})
    si = ctx.summary("plain_wall_50hz", "indirect")
    return render(
        {
            "rows": rows,
            "ok": ok,
            "fd_default_N": fd_default,
            "direct": sd,
            "direct_quiet": sq,
            "indirect": si,
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    rows, ok, fd_default, sd, si = d["rows"], d["ok"], d["fd_default_N"], d["direct"], d["indirect"]
    sq = d["direct_quiet"]
    near_d, near_q = ok[("direct", "defaults")], ok[("direct", "F/T noise 0")]
    expl = (
        f"Direct's α in steady contact has median {sd['alpha_median_contact']:.2g} against "
        f"|Fd| ≈ {fd_default:.2g} N and hand forces ≤ 3 N"
        + (
            f", near zero as the paper says (below {ALPHA_NEAR_ZERO:g} for {near_d.phrase()})"
            if near_d.holds
            else f": not near zero (below {ALPHA_NEAR_ZERO:g} for {near_d.phrase()}; α ≥ "
            f"{ALPHA_NEAR_ZERO:g} on {100 * sd['alpha_share_above_near_zero']:.0f}% of the steady "
            "in-contact ticks, the α = 1 branch's rate-limited excursions after each re-entry)"
        )
        + f"; with a noiseless F/T sensor its median is {sq['alpha_median_contact']:.2g} (below "
        f"{ALPHA_NEAR_ZERO:g} for {near_q.phrase()}), the law's own value ≈ |Fh|/|Fd|"
        + (
            ""
            if near_d.holds == near_q.holds
            else ", so the sensor noise, through the re-entries it causes, decides"
        )
        + f"; indirect's median is {si['alpha_median_contact']:.2g} with K = 1 W·J: Eq. 24 gives "
        "α = 1 whenever v·fc1 ≥ 0 or Wc ≥ 0 (the handle is almost never still in the wall; see "
        '"Mechanisms, measured"), and its formula value K/(v fc1 Wc) scales with K, '
        "which the paper does not give (see the K study)."
    )
    details = md_table(
        [
            "controller",
            "variant",
            "median α in steady contact",
            f"share of steady contact with α ≥ {ALPHA_NEAR_ZERO:g}",
            "α mean (Fd ≠ 0)",
            "median |Fd| [N]",
            f"median α < {ALPHA_NEAR_ZERO:g} for seeds",
        ],
        rows,
    )
    return ClaimResult(
        6,
        "§5.2",
        "α stays near zero during contact (desired forces of order 1e4 N against hand forces under 3 N).",
        "`plain_wall_50hz` with `--controller direct` / `indirect`",
        {
            "median α direct/indirect": f"{sd['alpha_median_contact']:.2g}/{si['alpha_median_contact']:.2g}",
            "median |Fd| [N]": f"{fd_default:.3g}",
        },
        d["verdict"],
        expl,
        details,
        ["plain_wall_signals.png", "indirect_gain.png"],
        {k: v.holds for k, v in ok.items()},
    )
