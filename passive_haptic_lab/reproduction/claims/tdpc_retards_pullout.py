"""Claim 2 (§3): TDPC on a brake device retards pulling out of the wall; direct and indirect do not."""

from __future__ import annotations

import math

from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import CONTROLLERS, PROPOSED
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult, SeedCount, count_holding, verdict_from


def _tdpc_retards(s_tdpc: dict, s_none: dict) -> bool:
    return s_tdpc["pullout_pull_impulse_N_s"] > 1.05 * s_none["pullout_pull_impulse_N_s"]


def _less_than_tdpc(s_ctrl: dict, s_tdpc: dict) -> bool:
    return s_ctrl["pullout_pull_impulse_N_s"] < 0.95 * s_tdpc["pullout_pull_impulse_N_s"]


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    rows, values, seed_rows = [], {}, []
    holds_tdpc: list[SeedCount] = []
    holds_proposed: dict[str, list[SeedCount]] = {c: [] for c in PROPOSED}
    for name in ("pullout_50hz", "pullout_20hz"):
        for speed in (0.02, 0.05, 0.1):
            over = {"operator.withdraw_speed_m_per_s": speed}
            s = {c: ctx.summary(name, c, over) for c in CONTROLLERS}
            values[(name, speed)] = s
            tdpc = ctx.over_seeds(_tdpc_retards, [(name, "tdpc", over), (name, "none", over)])
            holds_tdpc.append(tdpc)
            counts = [tdpc]
            for c in PROPOSED:
                counts.append(ctx.over_seeds(_less_than_tdpc, [(name, c, over), (name, "tdpc", over)]))
                holds_proposed[c].append(counts[-1])
            seed_rows.append([name, f"{speed:g}"] + [str(x) for x in counts])
            for c in CONTROLLERS:
                rows.append(
                    [
                        name,
                        f"{speed:g}",
                        c,
                        s[c]["pullout_peak_pull_N"],
                        s[c]["pullout_pull_impulse_N_s"],
                        -s[c]["pullout_brake_work_J"] * 1e3,
                        s[c]["pullout_flipped_ticks"],
                        s[c]["pullout_engaged_ticks"],
                    ]
                )
    tdpc_ok = all(holds_tdpc)
    direct_ok = all(holds_proposed["direct"])
    indirect_ok = all(holds_proposed["indirect"])
    verdict = verdict_from(
        tdpc_ok and direct_ok and indirect_ok, any(holds_tdpc) and (direct_ok or indirect_ok)
    )
    return render(
        {
            "rows": rows,
            "seed_rows": seed_rows,
            "cases": values,
            "holds_tdpc": holds_tdpc,
            "holds_proposed": holds_proposed,
            "n_seeds": len(ctx.seeds),
            "verdict": verdict,
        }
    )


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    holds_tdpc, holds_proposed, n_seeds = d["holds_tdpc"], d["holds_proposed"], d["n_seeds"]
    nominal = d["cases"][("pullout_50hz", 0.05)]
    cases = d["cases"].values()
    same = sum(
        math.isclose(
            v["indirect"]["pullout_pull_impulse_N_s"], v["none"]["pullout_pull_impulse_N_s"], rel_tol=1e-3
        )
        for v in cases
    )
    alpha_min = min(v["indirect"]["pullout_alpha_min"] for v in cases)
    n_cases = len(holds_tdpc)
    expl = (
        f"TDPC needs more pulling effort than no control in {count_holding(holds_tdpc)} of "
        f"{n_cases} cases for all {n_seeds} seeds (its damper flips the desired "
        f"force into the wall, {nominal['tdpc']['pullout_flipped_ticks']} ticks at 50 Hz, "
        f"0.05 m/s, seed 0); direct needs less than TDPC in "
        f"{count_holding(holds_proposed['direct'])} of {n_cases}, indirect in "
        f"{count_holding(holds_proposed['indirect'])}"
        + (
            f". Indirect's pull impulse equals no control's in {same} of {n_cases} cases (seed 0): "
            f"through the withdrawal its α stays at or near 1 (≥ {alpha_min:.2f}; Eq. 24's else "
            "branch while the handle is nearly still after pressing), so it releases exactly "
            "like no control, through the brake's lag; it needs less effort than TDPC only where "
            "TDPC needs more than no control."
            if same == n_cases
            else f"; indirect's pull impulse equals no control's in {same} of {n_cases} cases (seed 0)."
        )
    )
    details = (
        "Withdrawal window: from the end of the press until the handle is out and the "
        "held VE sample is zero. Pull impulse = ∫ max(0, Fh·n) dt (the effort of "
        "pulling out), brake work = energy the brakes took. Seed 0:\n\n"
    )
    details += md_table(
        [
            "scenario",
            "withdraw speed [m/s]",
            "controller",
            "peak pull [N]",
            "pull impulse [N·s]",
            "brake work [mJ]",
            "flipped-Fd ticks",
            "brake-engaged outward ticks",
        ],
        d["rows"],
    )
    details += (
        f"\n\nFor how many of the {n_seeds} noise seeds each comparison of pull "
        "impulses holds (a case counts only if it holds for all):\n\n"
    )
    details += md_table(
        [
            "scenario",
            "withdraw speed [m/s]",
            "tdpc > 1.05 × none",
            "direct < 0.95 × tdpc",
            "indirect < 0.95 × tdpc",
        ],
        d["seed_rows"],
    )
    return ClaimResult(
        2,
        "§3",
        "The earlier TDPC on a brake device produces a retarding force when the operator pulls "
        "out of the wall; the paper's controllers do not.",
        "`scenarios/pullout_50hz.toml`, `scenarios/pullout_20hz.toml`, withdraw speed 0.02, "
        "0.05, 0.1 m/s, all four controllers",
        {
            "pull impulse none/tdpc/direct/indirect [mN·s] (50 Hz, 0.05 m/s)": "/".join(
                f"{1e3 * nominal[c]['pullout_pull_impulse_N_s']:.1f}" for c in CONTROLLERS
            )
        },
        d["verdict"],
        expl,
        details,
        ["pullout.png"],
        {
            "cases": d["cases"],
            "tdpc_ok": all(holds_tdpc),
            "tdpc_cases_holding": count_holding(holds_tdpc),
            "indirect_cases_holding": count_holding(holds_proposed["indirect"]),
            "n_cases": len(holds_tdpc),
            "direct_ok": all(holds_proposed["direct"]),
            "indirect_ok": all(holds_proposed["indirect"]),
        },
    )
