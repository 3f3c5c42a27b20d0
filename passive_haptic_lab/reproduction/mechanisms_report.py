"""The report's "Mechanisms, measured" section (issue 10 §1): data phase and render.

`compute(ctx)` runs (through the `Context` cache) what each mechanism statement rests on and
returns plain numbers, every one over the noise seeds (a range beside each single-seed figure);
`render(data)` turns them into Markdown and starts no run. The measurements are those of
`passive_haptic_lab.analysis.mechanisms` and `passive_haptic_lab.analysis.indirect_mechanism`, so the
report, `passive_haptic_lab/experiments/mechanisms_issue10.py` and the tests share one definition of every number.

What is measured, per statement it corrects:

* Direct, literal reading, no F/T noise: while brake 2 is stuck in the wall, is Fd·v_est > 0
  (so Eq. 14 applies even under the literal reading), which way does the handle move, how small
  is α, does the brake unstick in contact (`mechanisms.stuck_in_wall`)?
* Direct at the defaults: the α ratchet (`mechanisms.alpha_ratchet`): the absolute rate limit
  against the α in use, the full up-steps and how many exits follow one.
* Direct against the F/T sensor: contacts per seed at 0.01 N noise, and with a constant bias of
  ±0.01 N and no noise (the noise alone does not explain the exits).
* Indirect: still share, Eq. 24 formula-branch share, brake 2 saturation, W after the first
  contact, when α leaves 1, the first exit, K against |v fc1 Wc| (`indirect_mechanism.measure`).
* The `relative` α rate-limit mode (|Δ ln α| ≤ ln(1 + limit)) against the default, both methods,
  both VE rates.
"""

from __future__ import annotations

import math

from passive_haptic_lab.analysis import indirect_mechanism as imech
from passive_haptic_lab.analysis import mechanisms as mech
from passive_haptic_lab.reproduction.context import Context, seeded
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.measures import is_smooth

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
LITERAL_QUIET = {"controller.direct_reading": "literal", "device.ft_noise_N": 0.0}
FT_BIAS_N = 0.01  # the constant F/T bias tried (x and y), no noise
FT_SMALL_NOISE_N = 0.01
INDIRECT_K = (1e-4, 1.0)
RELATIVE = {"controller.alpha_rate_limit_mode": "relative"}


def _range(values, fmt: str = "{:.3g}", scale: float = 1.0) -> str:
    """ "a–b" over the seeds (one value when all equal); nan values are skipped."""
    vals = [v * scale for v in values if not (isinstance(v, float) and math.isnan(v))]
    if not vals:
        return "–"
    lo, hi = min(vals), max(vals)
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)} to {fmt.format(hi)}"


def _seed_results(ctx: Context, name: str, controller: str, overrides: dict | None = None):
    return [ctx.result(name, controller, seeded(overrides, seed)) for seed in ctx.seeds]


def compute(ctx: Context) -> dict:
    """Every number of the section, per scenario and seed."""
    out: dict = {"seeds": list(ctx.seeds), "literal": {}, "ratchet": {}, "indirect": {}, "relative": {}}
    for name in SCENARIOS:
        rows = []
        for r in _seed_results(ctx, name, "direct", LITERAL_QUIET):
            st = mech.stuck_in_wall(r, brake=1)
            rows.append(
                {
                    "ticks": st.ticks,
                    "fd_v_pos": st.fd_dot_v_positive,
                    "v_out": st.median_outward_speed_m_per_s,
                    "alpha": st.median_alpha,
                    "unstick": st.unstick_events,
                    "episodes": st.episodes,
                    "ended_in_contact": st.episodes_ended_in_contact,
                    "contacts": r.metrics["contact_count"],
                }
            )
        out["literal"][name] = rows
        rows = []
        for r in _seed_results(ctx, name, "direct"):
            ra = mech.alpha_ratchet(r)
            rows.append(
                {
                    "step": ra.step,
                    "alpha": ra.median_alpha_in_wall,
                    "ratio": ra.step_over_alpha,
                    "up_steps": ra.up_steps,
                    "exits": ra.exits,
                    "after": ra.exits_after_up_steps,
                    "peak": ra.median_alpha_peak_before_exit,
                    "contacts": r.metrics["contact_count"],
                }
            )
        out["ratchet"][name] = rows
    base = "plain_wall_50hz"
    out["ft"] = {
        "default": [ctx.summary(base, "direct", seeded({}, s))["contact_count"] for s in ctx.seeds],
        "quiet": [
            ctx.summary(base, "direct", seeded({"device.ft_noise_N": 0.0}, s))["contact_count"]
            for s in ctx.seeds
        ],
        "small": [
            ctx.summary(base, "direct", seeded({"device.ft_noise_N": FT_SMALL_NOISE_N}, s))["contact_count"]
            for s in ctx.seeds
        ],
        "bias": {
            b: ctx.summary(base, "direct", {"device.ft_noise_N": 0.0, "device.ft_bias_N": [b, b]})[
                "contact_count"
            ]
            for b in (FT_BIAS_N, -FT_BIAS_N)
        },
    }
    for K in INDIRECT_K:
        over = {} if K == 1.0 else {"controller.K": K}
        out["indirect"][K] = [imech.measure(r) for r in _seed_results(ctx, base, "indirect", over)]
    for name in SCENARIOS:
        for c in ("direct", "indirect"):
            for label, mode in (("symmetric (default)", {}), ("relative", RELATIVE)):
                ss = ctx.seed_summaries(name, c, mode)
                out["relative"][(name, c, label)] = [
                    {
                        "contacts": s["contact_count"],
                        "stick2": s["stick2"],
                        "passivity_min_J": s["passivity_min_J"],
                        "alpha": s["alpha_median_contact"],
                        "smooth": is_smooth(s),
                        "travel": s["travel_ratio"],
                    }
                    for s in ss
                ]
    return out


def _span(d: dict) -> str:
    return f"seeds {d['seeds'][0]}–{d['seeds'][-1]}"


def render(d: dict) -> list[str]:
    """The section's Markdown lines."""
    lines = [
        "## Mechanisms, measured (corrections)",
        "",
        "Three mechanisms an earlier version of this report stated were contradicted by "
        "measurement; this section gives what the signals show instead "
        f"(`passive_haptic_lab/analysis/mechanisms.py`, `indirect_mechanism.py`), over {_span(d)}. "
        "The claims' verdicts rest on the measured outcomes, not on these explanations.",
        "",
    ]
    return lines + _literal_lines(d) + _ratchet_lines(d) + _indirect_lines(d) + _relative_lines(d)


def _literal_lines(d: dict) -> list[str]:
    """(1) Direct, literal reading: does a stuck brake 2 unstick in contact? Per VE rate."""
    rows, ends = [], {}
    for name, rs in d["literal"].items():
        ep = [r.get("episodes", 0) for r in rs]
        done = [r.get("ended_in_contact", 0) for r in rs]
        ends[name] = (sum(done) / len(rs), sum(ep) / len(rs))
        rows.append(
            [
                name,
                _range([r["ticks"] for r in rs], "{:.0f}"),
                _range([r["fd_v_pos"] for r in rs], "{:.3f}"),
                _range([r["v_out"] for r in rs], "{:+.2f}", 1e3),
                _range([r["alpha"] for r in rs], "{:.1e}"),
                _range(ep, "{:.0f}"),
                _range(done, "{:.0f}"),
                _range([r["contacts"] for r in rs], "{:.0f}"),
            ]
        )
    unsticks = {name: e[0] > 0 for name, e in ends.items()}
    per_rate = "; ".join(f"{name}: {e[0]:.0f} of {e[1]:.0f} episodes" for name, e in ends.items())
    if all(unsticks.values()):
        heading, verdict = "a stuck brake 2 does unstick", "the brake unsticks in contact"
    elif any(unsticks.values()):
        heading = "a stuck brake 2 unsticks in contact at some rates only"
        verdict = "whether the brake then unsticks in contact depends on the rate"
    else:
        heading, verdict = (
            "a stuck brake 2 does not unstick in contact",
            "the brake still does not unstick in contact",
        )
    return [
        f"### Direct, literal reading: {heading}",
        "",
        'Claim: "with the literal reading (Eq. 14 only when Fd·v > 0) a stuck brake never '
        'unsticks". Measured with no F/T noise, on the in-wall ticks with brake 2 stuck; an '
        "episode is a run of stuck ticks with at least one in the wall, and it ends in contact "
        "when the brake slips again while the handle is still in the wall:",
        "",
        md_table(
            [
                "scenario",
                "stuck in-wall ticks",
                "share with Fd·v_est > 0",
                "median outward speed [mm/s]",
                "median α",
                "stuck episodes",
                "episodes ending in contact",
                "contacts",
            ],
            rows,
        ),
        "",
        "Power balance says why Eq. 14 applies: with brake 2 stuck and brake 1 released, "
        "Fd·v = τd1·θ̇1 > 0, so a stuck brake 2 moves the handle out of the wall and "
        "Eq. 14 applies under the literal reading too: α falls to "
        + " and ".join(_range([r["alpha"] for r in rs], "{:.1e}") for rs in d["literal"].values())
        + f" (median, by scenario), but {verdict} ({per_rate}). "
        + (
            "The literal reading fails (contacts above) by drifting out under zero normal force "
            "(next paragraph), not by a brake that stays stuck."
            if all(unsticks.values())
            else "Where the episodes do not end in contact the handle leaves the wall with brake 2 "
            "still stuck, as without control; where they do, it drifts out under zero normal "
            "force (next paragraph)."
        )
        + " (No noise: every seed gives the same run.)",
        "",
    ]


def _ratchet_lines(d: dict) -> list[str]:
    """(2) Direct at the defaults: the ratchet, and no normal stiffness."""
    span = _span(d)
    rows = []
    for name, rs in d["ratchet"].items():
        rows.append(
            [
                name,
                f"{rs[0]['step']:g}",
                _range([r["alpha"] for r in rs], "{:.1e}"),
                _range([r["ratio"] for r in rs], "{:.0f}"),
                _range([r["up_steps"] for r in rs], "{:.0f}"),
                _range([r["exits"] for r in rs], "{:.0f}"),
                _range([r["after"] for r in rs], "{:.0f}"),
                _range([r["peak"] for r in rs], "{:.3f}"),
                _range([r["contacts"] for r in rs], "{:.0f}"),
            ]
        )
    ft = d["ft"]
    bias = ", ".join(f"{b:+g} N: {n}" for b, n in ft["bias"].items())
    return [
        "### Direct at the defaults: a ratchet, and no normal stiffness",
        "",
        "Eq. 14 sets α Fc·Fd = −Fh·Fd, and Fc·Fd = |Fd|² by the region-II scaling, so "
        "along n the command exactly cancels the *measured* hand force: the handle is "
        "held with no normal stiffness or damping (neutrally). Whatever the sensor "
        "misreads, and any α excursion, moves it freely along n. The excursion that "
        "matters is the ratchet: an inward speed above the threshold takes the α = 1 "
        "branch, and the *absolute* rate limit lets α rise by a full step per tick, many "
        "times the α in use (the paper's own numbers give α ≈ 3 N / 5e4 N ≈ 6e-5): the "
        "brake locks, the handle is thrown out, brake 2 sticks. Per tick, over the seeds "
        "(the median α in the wall includes the ratchet's own excursions):",
        "",
        md_table(
            [
                "scenario",
                "rate limit / tick",
                "median α in wall",
                "limit / α",
                "full up-steps",
                "exits",
                "exits with an up-step in the 50 ms before",
                "median peak α before an exit",
                "contacts",
            ],
            rows,
        ),
        "",
        _ratchet_sentence(d["ratchet"]) + " "
        "The F/T sensor's error is what the neutral holding lets through: contacts per "
        "seed "
        f"({span}) at the default 0.05 N noise {ft['default']}, with no noise "
        f"{ft['quiet']}, at {FT_SMALL_NOISE_N:g} N {ft['small']}; a constant bias of "
        f"±{FT_BIAS_N:g} N (x and y) with no noise gives {bias}: noise is not needed, "
        "any small error of the reading moves the handle"
        + (
            "."
            if max(ft["quiet"]) <= 2
            else "; and with no sensor error at all the handle still leaves the wall, so the "
            "reading's error is not the only cause: nothing damps the handle along n, and α's "
            "own excursions move it (the soft friction row of earlier reports did damp it: "
            '"What changed").'
        )
        + " The correlation of the normal resultant with the F/T "
        "error in claim 4 holds by construction (resultant = true − measured hand force) "
        "and is not evidence of cause.",
        "",
    ]


def _indirect_lines(d: dict) -> list[str]:
    """(3) Indirect: not "α = 1 whenever v = 0"."""
    rows = []
    for K, rs in d["indirect"].items():
        rows.append(
            [
                f"{K:g}",
                _range([r["still_share"] for r in rs], "{:.4f}"),
                _range([r["formula_branch_share"] for r in rs], "{:.2f}"),
                _range([r["brake2_saturation_share"] for r in rs], "{:.2f}"),
                _range([r["energy_after_first_contact_J"] for r in rs], "{:+.2f}"),
                _range([r["alpha_leaves_one_s"] for r in rs], "{:.2f}"),
                _range([r["first_exit_s"] for r in rs], "{:.2f}"),
                _range([r["k_over_power_scale"] for r in rs], "{:.1e}"),
                _range([r["contact_count"] for r in rs], "{:.0f}"),
            ]
        )
    return [
        '### Indirect: not "α = 1 whenever v = 0"',
        "",
        "The handle is almost never still in the wall; Eq. 24's formula branch is active "
        "on most in-wall ticks and brake 2's command is still saturated. `plain_wall_50hz`"
        f", {_span(d)}:",
        "",
        md_table(
            [
                "K [W·J]",
                "still share (|v·n| < 0.1 mm/s)",
                "formula-branch share",
                "brake 2 command saturated",
                "W after first contact [J]",
                "α first < 1 at [s]",
                "first exit [s]",
                "K / median |v fc1 Wc|",
                "contacts",
            ],
            rows,
        ),
        "",
        _indirect_sentence(d["indirect"]),
        "",
    ]


def _relative_lines(d: dict) -> list[str]:
    """(4) The `relative` α rate-limit mode."""
    rows = []
    for (name, c, label), rs in d["relative"].items():
        rows.append(
            [
                name,
                c,
                label,
                _range([r["contacts"] for r in rs], "{:.0f}"),
                _range([r["stick2"] for r in rs], "{:.2f}"),
                _range([r["passivity_min_J"] for r in rs], "{:.1f}"),
                _range([r["alpha"] for r in rs], "{:.1e}"),
                f"{sum(r['smooth'] for r in rs)} of {len(rs)}",
            ]
        )
    lines = [
        "### The `relative` α rate-limit mode",
        "",
        '`alpha_rate_limit_mode = "relative"` bounds |Δ ln α| ≤ ln(1 + limit) per tick, '
        "so the limit means the same at α = 1e-4 as at α = 1 (no ratchet step of 100× "
        f"α). Ranges over {_span(d)}:",
        "",
        md_table(
            [
                "scenario",
                "controller",
                "rate-limit mode",
                "contacts",
                "brake 2 stuck",
                "passivity min [J]",
                "median α in contact",
                "smooth for seeds",
            ],
            rows,
        ),
        "",
    ]
    rel = {k: v for k, v in d["relative"].items()}
    lines += [_relative_sentence(rel), ""]
    return lines


def _relative_sentence(rel: dict) -> str:
    parts = []
    for name in SCENARIOS:
        for c in ("direct", "indirect"):
            a = rel[(name, c, "symmetric (default)")]
            b = rel[(name, c, "relative")]
            ca = sum(r["contacts"] for r in a) / len(a)
            cb = sum(r["contacts"] for r in b) / len(b)
            sa, sb = sum(r["smooth"] for r in a), sum(r["smooth"] for r in b)
            parts.append(
                f"{c} at {name}: mean contacts {ca:.1f} → {cb:.1f}, smooth for {sa} → {sb} of {len(a)} seeds"
            )
    return (
        "Measured effect of the relative mode: " + "; ".join(parts) + ". It removes the "
        "ratchet's size, not the α = 1 branch itself, nor the missing normal stiffness of "
        "Eq. 14 or the missing hand-force information of Eq. 24."
    )


def _ratchet_sentence(ratchet: dict) -> str:
    parts = []
    for name, rs in ratchet.items():
        exits = sum(r["exits"] for r in rs)
        after = sum(r["after"] for r in rs)
        parts.append(
            f"{name}: {after} of {exits} exits ({100 * after / max(exits, 1):.0f} %) "
            "follow a full up-step within 50 ms"
        )
    return (
        "So the ratchet is one path out, not the only one: " + "; ".join(parts) + "; the "
        "others are the neutral drift itself (the relative mode, below, measures what "
        "removing the step's size does)."
    )


def _indirect_sentence(ind: dict) -> str:
    K1 = ind[max(ind)]
    Ks = sorted(ind)
    sat = _range([r["brake2_saturation_share"] for K in Ks for r in ind[K]], "{:.2f}")
    w_first = _range([r["energy_after_first_contact_J"] for r in K1], "{:+.2f}")
    leaves = _range([r["alpha_leaves_one_s"] for r in K1], "{:.2f}")
    first_exit = _range([r["first_exit_s"] for r in K1], "{:.2f}")
    ratios = ", ".join(
        _range([r["k_over_power_scale"] for r in ind[K]], "{:.1e}") + f" at K = {K:g}" for K in Ks
    )
    other = _range([1.0 - r["formula_branch_share"] for K in Ks for r in ind[K]], "{:.2f}")
    return (
        "What the signals show instead: the first contact leaves the law's W at "
        f"{w_first} J, so Wc > 0 "
        f"and α = 1 until {leaves} s "
        f"(K = {max(ind):g}), while the handle is already moving; the first exit follows at "
        f"{first_exit} s. Afterwards Eq. 24 gives "
        "α = K/(v fc1 Wc), with K unscaled against fc1 (median |fc1| in the wall "
        f"{_range([r['fc1_median_N'] for r in K1], '{:.2g}')} N, the wall's force through "
        f"the FME): K / |v fc1 Wc| is {ratios}, "
        "so the formula's α spans orders of magnitude with K and none of them is set by "
        "the hand: Eq. 24 carries no hand-force information. On the other "
        f"{other} of in-wall ticks the else-branch (v fc1 ≥ 0 or Wc ≥ 0) raises α by the "
        "absolute step of the rate limit, orders of magnitude above the formula's values; "
        f"brake 2's command is saturated on {sat} of in-wall ticks for every K, and the "
        "handle chatters as without control."
    )
