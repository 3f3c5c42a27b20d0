"""The report's "What changed with the third round's instrument" section: data phase and render.

The third round changed the instrument, not the laws: the brake tendons' MuJoCo friction row is
set for the timestep (`[device] brake_friction_row = "hard"`; `"soft"` is MuJoCo's default row,
which every earlier report used), the timestep halved (0.25 ms on the arm), and the force the
brakes actually display is recorded (`displayed_force_N`, `passivity_displayed_J`).

`compute(ctx, results)` measures, through the `Context` cache:

* the instrument itself: a handle at 90 mm/s with every brake clamped at its limit, on each row
  (`device.clamp.clamped_slide`: how far it slides, how fast it still moves 1 ms after the clamp);
* every claim again on the soft row at this timestep (a second `Context` whose runs all carry
  `device.brake_friction_row = "soft"`), so a verdict that differs between the rows is the row's
  doing, measured, not inferred;
* the key plain-wall figures of none, direct and indirect at 50 and 20 Hz on both rows, over
  the noise seeds: contacts, max penetration, the brakes' stick fractions, and both passivity
  observers (the paper's, which books the command before the torque limit, and the displayed
  one).

`render(data, results)` writes the section from that data and from `EARLIER_VERDICTS` (the verdicts
of the report generated on the soft row at 0.5 ms, before this round: a record, not a
measurement of this tree); it starts no run.
"""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.device.clamp import CLAMP_SPEED_M_PER_S, clamped_slide
from passive_haptic_lab.reproduction import claims as claims_pkg
from passive_haptic_lab.reproduction.context import Context, load_shipped, seeded
from passive_haptic_lab.reproduction.criteria import PARTLY, REPRODUCED
from passive_haptic_lab.reproduction.formatting import md_table

ROW_KEY = "device.brake_friction_row"
ROWS = ("hard", "soft")
# The report before this round (docs/reproduction.md at commit fe035a4): soft row, 0.5 ms step.
EARLIER_COMMIT = "fe035a4"
EARLIER_WHAT = "soft row, 0.5 ms timestep"
EARLIER_VERDICTS: dict[int, str] = {
    1: PARTLY,
    2: PARTLY,
    3: REPRODUCED,
    4: PARTLY,
    5: PARTLY,
    6: PARTLY,
    7: REPRODUCED,
    8: PARTLY,
    9: PARTLY,
    10: PARTLY,
    11: REPRODUCED,
    12: PARTLY,
}
TABLE_SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
# (label, controller, overrides) of the plain-wall table.
TABLE_RUNS: tuple[tuple[str, str, dict], ...] = (
    ("none", "none", {}),
    ("direct", "direct", {}),
    ("direct, F/T noise 0", "direct", {"device.ft_noise_N": 0.0}),
    ("indirect", "indirect", {}),
)


def _figures(s: dict) -> dict:
    return {
        "contacts": int(s["contact_count"]),
        "max_penetration_m": float(s["max_penetration_m"]),
        "stick1": float(s["stick_fraction"][0]),
        "stick2": float(s["stick_fraction"][1]),
        "passivity_min_J": float(s["passivity_min_J"]),
        "passivity_displayed_min_J": float(s["passivity_displayed_min_J"]),
        "chatter_m_per_s": float(s["chatter_rms_m_per_s"]),
        "alpha_above": float(s["alpha_share_above_near_zero"]),
    }


def compute(ctx: Context, results, progress=None) -> dict:
    """The section's data: the clamp test, the claims on the soft row, the plain-wall table.

    Args:
      ctx: the report's (hard-row) run cache; the soft-row runs are counted into it.
      results: the report's ClaimResults (their numbers pick the claims re-run).
      progress: called with a message before each soft-row claim.
    """
    soft = Context(duration_s=ctx.duration_s, seeds=ctx.seeds, base_overrides={ROW_KEY: "soft"})
    soft_results = {}
    for r in results:
        if progress is not None:
            progress(f"claim {r.number} on the soft friction row")
        soft_results[r.number] = claims_pkg.CLAIMS[r.number - 1](soft)
    table = {}
    for name in TABLE_SCENARIOS:
        for label, c, over in TABLE_RUNS:
            for row, cx in (("hard", ctx), ("soft", soft)):
                table[(name, label, row)] = [
                    _figures(cx.summary(name, c, seeded(over, seed))) for seed in ctx.seeds
                ]
    ctx.run_count += soft.run_count
    ctx.sim_time_s += soft.sim_time_s
    return {
        "seeds": list(ctx.seeds),
        "clamp": {row: clamped_slide(load_shipped("plain_wall_50hz"), row) for row in ROWS},
        "timestep_s": load_shipped("plain_wall_50hz").device.timestep_s,
        "soft": {
            n: {"verdict": r.verdict, "figures": dict(r.figures), "values": r.values}
            for n, r in soft_results.items()
        },
        "table": table,
    }


def _range(values, fmt: str, scale: float = 1.0) -> str:
    vals = [v * scale for v in values if not (isinstance(v, float) and math.isnan(v))]
    if not vals:
        return "–"
    lo, hi = fmt.format(min(vals)), fmt.format(max(vals))
    return lo if lo == hi else f"{lo} to {hi}"


def _why(number: int, hard, soft: dict, d: dict) -> str:
    """Why claim `number`'s verdict differs between the rows, from both runs' figures."""
    t = d["table"]
    if number == 2:
        hv, sv = hard.values, soft["values"]
        ratio = {
            row: [
                v["tdpc"]["pullout_pull_impulse_N_s"] / v["none"]["pullout_pull_impulse_N_s"]
                for v in vals["cases"].values()
            ]
            for row, vals in (("hard", hv), ("soft", sv))
        }
        counts = {
            row: (vals.get("tdpc_cases_holding"), vals.get("indirect_cases_holding"), vals.get("n_cases"))
            for row, vals in (("hard", hv), ("soft", sv))
        }
        return (
            "TDPC needs more pulling effort than no control for every seed in "
            f"{counts['hard'][0]} of {counts['hard'][2]} pull-out cases on the hard row, "
            f"{counts['soft'][0]} of {counts['soft'][2]} on the soft one, and indirect less than "
            f"TDPC in {counts['hard'][1]} and {counts['soft'][1]}; TDPC's pull impulse over no "
            f"control's at seed 0 is {_range(ratio['hard'], '{:.2f}')} on the hard row, "
            f"{_range(ratio['soft'], '{:.2f}')} on the soft one. TDPC's damper flips the desired "
            "force into the wall while the hand pulls out and a brake engages against the pull; "
            "that it retards more on the hard row is consistent with the clamp test above (a "
            "clamped brake holds there and slides on the soft row)."
            + (
                " Indirect passes because TDPC got worse, not because indirect changed: its pull "
                "impulse equals no control's in every case on both rows (seed 0)."
                if all(
                    math.isclose(
                        v["indirect"]["pullout_pull_impulse_N_s"],
                        v["none"]["pullout_pull_impulse_N_s"],
                        rel_tol=1e-3,
                    )
                    for vals in (hv, sv)
                    for v in vals["cases"].values()
                )
                else ""
            )
        )
    if number in (4, 6):
        rng = lambda label, row, key, fmt, scale=1.0: _range(  # noqa: E731
            [x[key] for x in t[("plain_wall_50hz", label, row)]], fmt, scale
        )
        common = (
            "Eq. 14 holds the handle with no normal stiffness or damping of its own, and the "
            'soft row\'s "stuck" brake was a damper (the clamp test above): it kept the handle '
            "still along n. On the hard row nothing does. Direct with a noiseless F/T sensor, "
            "50 Hz: normal speed in contact (RMS) "
            f"{rng('direct, F/T noise 0', 'soft', 'chatter_m_per_s', '{:.1f}', 1e3)} mm/s on "
            f"the soft row, {rng('direct, F/T noise 0', 'hard', 'chatter_m_per_s', '{:.1f}', 1e3)} "
            f"mm/s on the hard one; contacts {rng('direct, F/T noise 0', 'soft', 'contacts', '{:.0f}')} "
            f"→ {rng('direct, F/T noise 0', 'hard', 'contacts', '{:.0f}')}; at the default F/T "
            f"noise {rng('direct', 'soft', 'contacts', '{:.0f}')} → "
            f"{rng('direct', 'hard', 'contacts', '{:.0f}')} (ranges over the seeds)."
        )
        if number == 4:
            return (
                common + " So the readings under which direct was smooth for every seed on the soft "
                f"row (noiseless F/T: {soft['figures'].get('direct, noiseless F/T', '–')}) are not "
                f"on the hard one ({hard.figures.get('direct, noiseless F/T', '–')})."
            )
        return (
            "The same cause as claim 4's: direct chatters on the hard row (contacts at the default "
            f"F/T noise {rng('direct', 'soft', 'contacts', '{:.0f}')} → "
            f"{rng('direct', 'hard', 'contacts', '{:.0f}')}), and its α in steady contact is set by "
            "the α = 1 branch's rate-limited excursions after each re-entry: the share of steady "
            f"in-contact ticks with α ≥ 0.01 is {rng('direct', 'soft', 'alpha_above', '{:.2f}')} on "
            f"the soft row and {rng('direct', 'hard', 'alpha_above', '{:.2f}')} on the hard one, so "
            "the median crosses 0.01 ("
            f"{soft['figures'].get('median α direct/indirect', '–')} → "
            f"{hard.figures.get('median α direct/indirect', '–')}, direct/indirect, seed 0); with "
            "a noiseless F/T sensor it stays near zero on both rows (claim 6's table)."
        )
    return (
        "Figures on the soft row: "
        + "; ".join(f"{k}: {v}" for k, v in soft["figures"].items())
        + "; on the hard row: "
        + "; ".join(f"{k}: {v}" for k, v in hard.figures.items())
        + "."
    )


def render(d: dict | None, results) -> list[str]:
    """The section's Markdown lines (nothing when not computed)."""
    if not d:
        return []
    clamp = d["clamp"]
    early = EARLIER_VERDICTS
    rows, changed = [], []
    for r in results:
        s = d["soft"].get(r.number)
        if s is None:
            continue
        before = early.get(r.number, "–")
        rows.append([f"[claim {r.number}](#claim-{r.number})", before, s["verdict"], r.verdict])
        if r.verdict != before or r.verdict != s["verdict"]:
            changed.append((r, s, before))
    lines = [
        "## What changed with the third round's instrument",
        "",
        "The third round changed the instrument, not the laws: the brake tendons' MuJoCo "
        'friction row is now set for the timestep (`[device] brake_friction_row = "hard"`; '
        "`\"soft\"` is MuJoCo's default row, which every earlier report used), the arm's "
        f"timestep is {1e3 * d['timestep_s']:g} ms, and the force the brakes actually display "
        "is recorded (`displayed_force_N`, `passivity_displayed_J`). The instrument, measured: a "
        f"handle at {1e3 * CLAMP_SPEED_M_PER_S:.0f} mm/s with both brakes clamped at their limit "
        f"slides {1e3 * clamp['soft']['slide_m']:.2f} mm on the soft row and still moves at "
        f"{1e3 * clamp['soft']['speed_after_1ms_m_per_s']:.0f} mm/s 1 ms after the clamp (a "
        '"stuck" brake that slides, like a damper); on the hard row it stops within '
        f"{1e6 * clamp['hard']['slide_m']:.0f} µm ({1e6 * clamp['hard']['speed_after_1ms_m_per_s']:.2g} "
        "µm/s after 1 ms). Every claim was run again on the soft row at this timestep "
        "(`--set device.brake_friction_row=soft`), so the middle column isolates the row:",
        "",
        md_table(
            [
                "claim",
                f"earlier report ({EARLIER_WHAT}, commit {EARLIER_COMMIT})",
                "soft row, this timestep (re-run)",
                "hard row (this report)",
            ],
            rows,
        ),
        "",
    ]
    if changed:
        lines += ["Verdicts that changed, and why (from both runs):", ""]
        for r, s, before in changed:
            cause = (
                "the friction row"
                if s["verdict"] == before and r.verdict != s["verdict"]
                else ("not the row alone (the soft row at this timestep differs from the earlier report too)")
            )
            lines += [
                f"- **Claim {r.number}: {before} → {r.verdict}** (soft row here: {s['verdict']}; "
                f"cause: {cause}). " + _why(r.number, r, s, d),
            ]
        lines.append("")
    else:
        lines += ["No verdict changed.", ""]
    lines += _table_lines(d)
    return lines


def _rate(name: str) -> str:
    """ "50 Hz" for plain_wall_50hz."""
    return name.removeprefix("plain_wall_").replace("hz", " Hz")


def _table_lines(d: dict) -> list[str]:
    rows = []
    for (name, label, row), per in d["table"].items():
        rows.append(
            [
                name,
                label,
                row,
                _range([x["contacts"] for x in per], "{:.0f}"),
                _range([x["max_penetration_m"] for x in per], "{:.2f}", 1e3),
                _range([x["stick1"] for x in per], "{:.2f}"),
                _range([x["stick2"] for x in per], "{:.2f}"),
                _range([x["passivity_min_J"] for x in per], "{:.1f}"),
                _range([x["passivity_displayed_min_J"] for x in per], "{:.1f}", 1e3),
                _range([x["chatter_m_per_s"] for x in per], "{:.1f}", 1e3),
            ]
        )
    t = d["table"]

    def mid(name, c, row, key):
        return float(np.median([x[key] for x in t[(name, c, row)]]))

    share = {
        (name, row): 1.0
        - mid(name, "direct", row, "passivity_min_J") / mid(name, "none", row, "passivity_min_J")
        for name in TABLE_SCENARIOS
        for row in ROWS
    }
    share_disp = {
        (name, row): 1.0
        - mid(name, "direct", row, "passivity_displayed_min_J")
        / mid(name, "none", row, "passivity_displayed_min_J")
        for name in TABLE_SCENARIOS
        for row in ROWS
    }
    seeds = d["seeds"]
    return [
        "The key plain-wall figures on both rows (`--set device.brake_friction_row=soft`), ranges "
        f"over seeds {seeds[0]}–{seeds[-1]}; W min: the paper's observer (SPEC §5, the command "
        "before the torque limit) and the displayed one (the force the brakes actually apply, "
        "from MuJoCo's friction-row forces):",
        "",
        md_table(
            [
                "scenario",
                "controller",
                "row",
                "contacts",
                "max penetration [mm]",
                "brake 1 stuck",
                "brake 2 stuck",
                "W min, paper's [J]",
                "W min, displayed [mJ]",
                "normal speed in contact, RMS [mm/s]",
            ],
            rows,
        ),
        "",
        "The two observers disagree on what direct's scaling does (medians over the seeds, "
        "hard row): by the paper's observer it removes "
        + ", ".join(
            f"{100 * share[(n, 'hard')]:.0f} % of no control's deficit at {_rate(n)}" for n in TABLE_SCENARIOS
        )
        + "; by the displayed one "
        + ", ".join(f"{100 * share_disp[(n, 'hard')]:.0f} %" for n in TABLE_SCENARIOS)
        + " (soft row: "
        + ", ".join(
            f"{100 * share[(n, 'soft')]:.0f} % / {100 * share_disp[(n, 'soft')]:.0f} %"
            for n in TABLE_SCENARIOS
        )
        + "). The paper's observer books the commanded force, thousands of newtons that the 1 N·m "
        "brakes never display, so its joules measure the command, not the port; the displayed "
        "observer's millijoules are what the hand exchanges. Claims 9 and 10 keep the paper's "
        "observer, as the paper does, and show the displayed one beside it.",
        "",
    ]
