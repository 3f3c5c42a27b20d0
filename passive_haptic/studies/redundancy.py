r"""Redundancy study: the five-bar's plain wall with two brakes (C = 4 I) and with four (P-TER's
C = 4 [[1, 0], [0, 1], [1, −1], [1, 1]]), every controller that runs on both, seeds 0–5.

P-TER's authors credit the redundant brakes with better haptic display: smaller approximation
angles (more reference forces, so one lies nearer any desired force) and smoother following.
This module computes, per (device, controller), over the seeds (data only; `render_section`
writes the Markdown the reproduction report embeds):

- γ along the path: the angle between the force asked for (`controller_desired_force_N`) and
  the displayable Fc (`fme_m`, 0 in region I), over the ticks with both non-zero; mean and 95th
  percentile over all seeds' ticks pooled;
- released share: of the ticks inside the wall (Fd ≠ 0), the share where nothing could be
  displayed (Fc = 0: every brake's sign against the force's need);
- contacts (wall entries), the brakes' stick fractions (mean and largest over brakes), the mean
  tangential hand force the operator overcomes, the passivity observer's minimum (the paper's, on
  the command, and the displayed one, on the force the brakes actually apply), the travel
  along the wall (a jam shows as travel well short of the 0.12 m asked), and the RMS of the
  handle's normal velocity in contact (chatter: lower is smoother).

Run: `PYTHONPATH=$PWD python -m passive_haptic.studies.redundancy` (prints the section).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from passive_haptic.control.controllers import registry

SCENES = (("five_bar_plain_wall", 2), ("five_bar_pter_plain_wall", 4))
SEEDS = (0, 1, 2, 3, 4, 5)
JAM_TRAVEL_M = 0.06  # half the 0.12 m the operator asks for


def controllers() -> list[str]:
    """The built-in controllers that run on both devices (2 and 4 brakes)."""
    out = []
    for name in registry.names():
        if name in registry.PRIVILEGED:  # the oracle bounds the laws; it is not one of them
            continue
        sup = registry.get(name).supported_brakes
        if sup is None or all(m in sup for _, m in SCENES):
            out.append(name)
    return out


def run_measures(result) -> dict:
    """The study's figures of one run."""
    rec, M = result.recording, result.metrics
    fd, fc = rec["controller_desired_force_N"], rec["control_force_N"]
    in_wall = np.any(rec["desired_force_N"] != 0.0, axis=1)
    both = in_wall & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    cos = np.sum(fd[both] * fc[both], axis=1) / (
        np.linalg.norm(fd[both], axis=1) * np.linalg.norm(fc[both], axis=1)
    )
    gamma = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    released = in_wall & ~np.any(fc != 0.0, axis=1)
    n = result.scenario.wall.normal
    vn = rec["handle_vel_m_per_s"] @ np.asarray(n, float)
    contact = rec["penetration_m"] > 0.0
    stick = np.asarray(M["stick_fraction"], float)
    return {
        "gamma_deg": gamma,
        "released_share": float(released.sum() / max(1, in_wall.sum())),
        "contacts": int(M["contact_count"]),
        "stick_mean": float(np.nanmean(stick)) if stick.size else math.nan,
        "stick_max": float(np.nanmax(stick)) if stick.size else math.nan,
        "tangential_force_N": float(M["mean_tangential_hand_force_N"]),
        "passivity_min_J": float(M["passivity_min_J"]),
        "passivity_displayed_min_J": float(M["passivity_displayed_min_J"]),
        "travel_m": float(M["tangential_distance_m"]),
        "vn_rms_mm_per_s": float(1e3 * np.sqrt(np.mean(vn[contact] ** 2))) if contact.any() else math.nan,
    }


def compute(run: Callable | None = None, seeds=SEEDS) -> dict:
    """{(scene, controller): summary over seeds} and the verdict figures.

    Args:
      run: (scenario name, controller, seed) → RunResult; default runs the shipped scenario.
      seeds: the noise seeds.
    """
    if run is None:
        import passive_haptic as ph

        def run(name, controller, seed):
            return ph.run_scenario(
                ph.load_scenario(name).with_overrides({"seed": seed}), controller=controller
            )

    rows = {}
    for name, m in SCENES:
        for c in controllers():
            per = [run_measures(run(name, c, seed)) for seed in seeds]
            gamma = np.concatenate([p["gamma_deg"] for p in per])
            mean = lambda key: float(np.mean([p[key] for p in per]))  # noqa: E731
            rows[(name, c)] = {
                "brakes": m,
                "seeds": len(per),
                "gamma_mean_deg": float(gamma.mean()) if gamma.size else math.nan,
                "gamma_p95_deg": float(np.percentile(gamma, 95)) if gamma.size else math.nan,
                "released_share": mean("released_share"),
                "contacts_mean": mean("contacts"),
                "contacts_range": (min(p["contacts"] for p in per), max(p["contacts"] for p in per)),
                "stick_mean": mean("stick_mean"),
                "stick_max": mean("stick_max"),
                "tangential_force_N": mean("tangential_force_N"),
                "passivity_min_J": mean("passivity_min_J"),
                "passivity_worst_J": float(min(p["passivity_min_J"] for p in per)),
                "passivity_displayed_min_J": mean("passivity_displayed_min_J"),
                "travel_min_m": float(min(p["travel_m"] for p in per)),
                "jams": int(sum(p["travel_m"] < JAM_TRAVEL_M for p in per)),
                "vn_rms_mm_per_s": mean("vn_rms_mm_per_s"),
            }
    return {"rows": rows, "controllers": controllers(), "seeds": tuple(seeds)}


def _fmt(v, spec=".1f"):
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def verdict(data: dict) -> dict:
    """Counts, over the controllers, of where four brakes beat two on each figure."""
    rows, names = data["rows"], data["controllers"]
    two, four = SCENES[0][0], SCENES[1][0]
    better = {
        "gamma_mean_deg": 0,
        "gamma_p95_deg": 0,
        "released_share": 0,
        "contacts_mean": 0,
        "vn_rms_mm_per_s": 0,
        "passivity_min_J": 0,
        "passivity_displayed_min_J": 0,
        "tangential_force_N": 0,
    }
    for c in names:
        a, b = rows[(two, c)], rows[(four, c)]
        for key in better:
            if key in ("passivity_min_J", "passivity_displayed_min_J"):
                better[key] += b[key] > a[key]
            elif key == "tangential_force_N":
                better[key] += abs(b[key]) < abs(a[key])
            else:
                better[key] += b[key] < a[key]
    jams = {m: sum(rows[(name, c)]["jams"] for c in names) for name, m in SCENES}
    return {"better": better, "n": len(names), "jams": jams}


def render_section(data: dict | None) -> list[str]:
    """The report's redundancy section (Markdown lines); nothing when not computed."""
    if not data:
        return []
    rows, names, seeds = data["rows"], data["controllers"], data["seeds"]
    v = verdict(data)
    b, n = v["better"], v["n"]
    lines = [
        "## Redundancy: the five-bar with two and with four brakes",
        "",
        "The plain-wall task (slide +x along y = 0.225 m, x 0.055 → 0.175 m, pressing, VE at "
        "50 Hz) on the five-bar (`models/five_bar`): `five_bar_plain_wall` (two brakes on the "
        "base joints) and `five_bar_pter_plain_wall` (P-TER's four: base joints, their "
        f"difference, their sum). Seeds {', '.join(str(s) for s in seeds)}; every controller "
        "that runs on both (all built-in ones; `sdof` on four brakes locks one of four "
        "SDOF lines). γ: angle between the "
        "force asked for and the displayable Fc over the ticks with both non-zero (all seeds "
        "pooled); released: share of in-wall ticks with nothing displayable; stick: the brakes' "
        "stick fractions (mean / largest brake); Ft: mean tangential hand force; W min: the "
        "passivity observer's minimum (mean over seeds; worst); W_disp min: the same observer on "
        "the force the brakes actually display (mean over seeds); travel: the shortest of the "
        "seeds (0.12 m asked); jams: seeds with travel < "
        f"{JAM_TRAVEL_M * 1e3:.0f} mm; v_n RMS: handle normal speed in contact (chatter).",
        "",
        "| controller | brakes | γ mean [°] | γ p95 [°] | released | contacts (range) | stick "
        "mean / max | Ft [N] | W min [J] (worst) | W_disp min [mJ] | travel min [mm] | jams | "
        "v_n RMS [mm/s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in names:
        for name, m in SCENES:
            r = rows[(name, c)]
            lo, hi = r["contacts_range"]
            lines.append(
                f"| {c} | {m} | {_fmt(r['gamma_mean_deg'])} | {_fmt(r['gamma_p95_deg'])} | "
                f"{r['released_share']:.0%} | {r['contacts_mean']:.1f} ({lo}–{hi}) | "
                f"{r['stick_mean']:.0%} / {r['stick_max']:.0%} | {r['tangential_force_N']:.2f} | "
                f"{r['passivity_min_J']:.1f} ({r['passivity_worst_J']:.1f}) | "
                f"{1e3 * r['passivity_displayed_min_J']:.1f} | "
                f"{r['travel_min_m'] * 1e3:.0f} | {r['jams']}/{r['seeds']} | "
                f"{_fmt(r['vn_rms_mm_per_s'], '.2f')} |"
            )
    lines += [
        "",
        f"**What the numbers say.** Four brakes against two, over the {n} controllers: smaller "
        f"mean γ for {b['gamma_mean_deg']}, smaller p95 γ for {b['gamma_p95_deg']}, a smaller "
        f"released share for {b['released_share']}, fewer contacts for {b['contacts_mean']}, "
        f"less normal chatter (v_n RMS) for {b['vn_rms_mm_per_s']}, a higher passivity minimum "
        f"for {b['passivity_min_J']} (displayed observer: {b['passivity_displayed_min_J']}), a "
        "smaller tangential hand force for "
        f"{b['tangential_force_N']}; jammed seeds: {v['jams'][2]} with two brakes, "
        f"{v['jams'][4]} with four. " + _claim_sentence(v),
        "",
    ]
    return lines


def _claim_sentence(v: dict) -> str:
    b, n = v["better"], v["n"]
    angles = b["gamma_mean_deg"] + b["gamma_p95_deg"]
    smooth = b["contacts_mean"] + b["vn_rms_mm_per_s"]
    parts = []
    if angles >= 1.5 * n:
        parts.append(
            "The approximation-angle claim holds: with four brakes a reference force "
            "lies nearer the wall normal (brake 3, resisting q1 − q2, pushes almost "
            "along it on this path), so γ drops"
        )
    elif angles <= 0.5 * n:
        parts.append("The approximation-angle claim does not hold here: γ is not smaller with four brakes")
    else:
        parts.append("The approximation-angle claim holds only for some controllers")
    if smooth >= 1.5 * n:
        parts.append("and the following is smoother (fewer contacts, less chatter)")
    elif smooth <= 0.5 * n:
        parts.append("but the following is not smoother (more contacts or chatter)")
    else:
        parts.append("while smoothness improves for some controllers and not others")
    text = "; ".join(parts) + "."
    if b["tangential_force_N"] <= n / 2:
        text += (
            f" The operator pays for it along the wall: the tangential hand force is "
            f"larger with four brakes for {n - b['tangential_force_N']} of {n} controllers "
            "(more brakes engage against the slide)."
        )
    if v["jams"][4] > v["jams"][2]:
        text += (
            " The cost of redundancy is visible too: more brakes that can stick means more "
            "seeds where the stuck brakes hold the handle (jams), since a stuck brake set is "
            "rigid in every direction it spans."
        )
    return text


if __name__ == "__main__":
    print("\n".join(render_section(compute())))
