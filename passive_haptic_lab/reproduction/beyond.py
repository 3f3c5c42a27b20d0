"""The report's "Beyond the paper" section: extensions and peers against the paper's laws.

Data phase, `compute(ctx)`: every controller of `CONTROLLERS` on every scenario of
`scenario_names()` (the shipped plain walls, 50 and 20 Hz, straight and turned ±8°, and the
suite tasks) for the noise seeds `ctx.seeds`, run in worker processes through the sweep runner
(`suite.sweep.run_sweep`: the rows are metrics only, no recording), and judged with the
leaderboard's own criteria (`suite.leaderboard.judge_row` / `leaderboard`, i.e.
`analysis.criteria.judge_metrics`: smooth, passive, on_surface, free and all, absolute, from the
task's operator and `[expect]`; no run refers to another). `criterion_margins` gives each
criterion's bounds as margins, with the same thresholds.
The figures' data (handle paths in the wall frame and α, seed 0, plain walls) come from a few
in-process runs through the `Context` cache. `render(data, folder)` writes the Markdown from
that data only; `beyond_figures` draws the figures from it.

The extensions (`direct_impedance`, `indirect_robust`) and the peers (`sdof`, `band`) are
labelled as such; nothing here changes a claim's verdict.
"""

from __future__ import annotations

import math
import os

import numpy as np

from passive_haptic import resources
from passive_haptic.config import Scenario
from passive_haptic.sim.resolution import load
from passive_haptic.suite import leaderboard as lb
from passive_haptic.suite import sweep
from passive_haptic.analysis import criteria
from passive_haptic_lab.analysis import slide_geometry
from passive_haptic_lab.reproduction.context import Context, load_shipped, plain_wall_overrides
from passive_haptic_lab.reproduction.formatting import md_table

PAPER = ("none", "tdpc", "direct", "indirect")
EXTENSIONS = ("direct_impedance", "indirect_robust")
PEERS = ("sdof", "band")
CONTROLLERS = PAPER + EXTENSIONS + PEERS
PLAIN_WALLS = (
    "plain_wall_50hz",
    "plain_wall_20hz",
    "plain_wall_p8_50hz",
    "plain_wall_m8_50hz",
    "plain_wall_p8_20hz",
    "plain_wall_m8_20hz",
)
FIGURE_SCENARIOS = ("plain_wall_50hz", "plain_wall_m8_50hz")
FIGURE_CONTROLLERS = ("direct", "indirect", "direct_impedance", "indirect_robust", "sdof", "band")
SLIDE_ROTATIONS_DEG = (-8.0, -3.0, 0.0, 3.0, 8.0)
# Issue 10 §3's brake-2 goal (stuck less than this share of contact), retired as a criterion in
# the third round; kept as the diagnostic the slide-geometry sentence compares with.
STICK2_GOAL = 0.2
# Issue 10 §3's sensor variants: direct_impedance under F/T noise and bias, indirect_robust under
# velocity noise (with the F/T noise too: it must hold "with any F/T noise"), judged by the
# criteria. The velocity noise is added to the shaft-rate estimate, which indirect_robust never
# reads (it differentiates the encoder positions itself): it reaches the law only through the
# passive constraint's slip/stick test.
SENSOR_VARIANTS = (
    ("direct_impedance", "F/T noise 0.2 N", {"device.ft_noise_N": 0.2}),
    ("direct_impedance", "F/T bias +0.05 N", {"device.ft_bias_N": [0.05, 0.05]}),
    ("direct_impedance", "F/T bias −0.05 N", {"device.ft_bias_N": [-0.05, -0.05]}),
    ("indirect_robust", "velocity noise 0.3 rad/s", {"device.velocity_noise_rad_per_s": 0.3}),
    (
        "indirect_robust",
        "velocity noise 0.3 rad/s, F/T noise 0.2 N",
        {"device.velocity_noise_rad_per_s": 0.3, "device.ft_noise_N": 0.2},
    ),
)
SENSOR_SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
FIGURE_DECIMATE = 5  # every 5th control tick in the figures' data
LABEL = {c: "paper" for c in PAPER} | {c: "extension" for c in EXTENSIONS} | {c: "peer" for c in PEERS}
LABEL["none"] = "reference"


def _mean(values) -> float:
    """Mean over the finite values (nan when there is none, without numpy's warning)."""
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return sum(vals) / len(vals) if vals else math.nan


def suite_files() -> list:
    """The suite's task files, sorted by name."""
    return sorted((resources.scenarios_dir() / "suite").glob("*.toml"))


def scenario_names() -> list[str]:
    """The scenarios of the table: plain walls (shipped), then the suite tasks."""
    return list(PLAIN_WALLS) + [f"suite/{p.stem}" for p in suite_files()]


def _load(name: str) -> Scenario:
    if name.startswith("suite/"):
        return load(resources.scenarios_dir() / f"{name}.toml")
    return load_shipped(name)


def _workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


KEEP = (
    "task",
    "seed",
    "controller",
    "error",
    "contact_count",
    "passivity_min_J",
    "passivity_displayed_min_J",
    "max_penetration_m",
    "steady_penetration_m",
    "tangential_distance_m",
    "travel_fraction",
    "mean_tangential_hand_force_N",
    "stick_fraction_brake2",
    "first_contact_penetration_m",
    "chatter_rms_m_per_s",
    "stall_fraction",
    "surface_error_in_max_m",
)


def criterion_margins(row, scenario) -> dict[str, float]:
    """Each bound of the criteria as a margin (`analysis.criteria.margins`); a failed run has
    none (it meets no criterion)."""
    if row.get("error"):
        return {}
    return criteria.margins(row, scenario, str(row.get("controller", "")))


missed = criteria.missed


def compute(ctx: Context, progress=None, workers: int | None = None) -> dict:
    """The table's rows (metrics, criteria and margins per scenario × controller × seed), the
    board and the figures' data."""
    scenarios = {name: _load(name) for name in scenario_names()}
    tasks: list[sweep.Task] = []
    for name, sc in scenarios.items():
        ctx.note_scenario(name, sc)
        for t in sweep.expand(sc, {"seed": list(ctx.seeds)}, CONTROLLERS):
            tasks.append(sweep.Task(len(tasks), {"task": name, **t.params}, t.controller, t.scenario))
    judged_by: dict[str, Scenario] = dict(scenarios)
    for name in SENSOR_SCENARIOS:
        for controller, label, over in SENSOR_VARIANTS:
            point = scenarios[name].with_overrides(over)
            judged_by[f"{name} | {label}"] = point
            for t in sweep.expand(point, {"seed": list(ctx.seeds)}, [controller]):
                tasks.append(
                    sweep.Task(
                        len(tasks), {"task": f"{name} | {label}", **t.params}, t.controller, t.scenario
                    )
                )
    if progress is not None:
        progress(f"beyond the paper: {len(tasks)} runs in worker processes")
    rows = sweep.run_sweep(tasks, workers=workers or _workers())
    ctx.run_count += len(rows)
    ctx.sim_time_s += sum(float(r.get("sim_time_s") or 0.0) for r in rows)
    judged = []
    for r in rows:
        sc = judged_by[str(r["task"])]
        verdict = lb.judge_row(r, sc)
        judged.append({**{k: r.get(k) for k in KEEP}, **verdict, "margins": criterion_margins(r, sc)})
    sensor_rows = [r for r in judged if " | " in str(r["task"])]
    judged = [r for r in judged if " | " not in str(r["task"])]
    board = lb.leaderboard([r for r in rows if " | " not in str(r["task"])], scenarios)
    geometry = {}
    for rot in SLIDE_ROTATIONS_DEG:
        sc = load_shipped("plain_wall_50hz")
        sc = sc.with_overrides(plain_wall_overrides(wall_rotation_deg=rot, base=sc))
        geometry[rot] = slide_geometry.stick_share(sc, brake=1)
    nominal = scenarios["plain_wall_50hz"]
    return {
        "seeds": list(ctx.seeds),
        "scenarios": list(scenarios),
        "rows": judged,
        "slide_stick_share": geometry,
        "sensor_rows": sensor_rows,
        "thresholds": criteria.thresholds(nominal, nominal.operator.speed_m_per_s),
        "board": [
            {
                "controller": b.controller,
                "runs": b.runs,
                "shares": b.shares,
                "force": b.mean_tangential_hand_force_N,
            }
            for b in board
        ],
        "figures": figure_data(ctx),
    }


def figure_data(ctx: Context) -> dict:
    """Paths in the wall frame (s along the slide, δ into the wall) and α, seed 0."""
    out = {}
    for name in FIGURE_SCENARIOS:
        runs = {}
        for c in FIGURE_CONTROLLERS:
            r = ctx.result(name, c)
            rec, sc = r.recording, r.scenario
            pos = rec["handle_pos_m"][::FIGURE_DECIMATE]
            s_m = (pos - np.asarray(sc.operator.start_m)) @ np.asarray(sc.operator.direction)
            runs[c] = {
                "t_s": rec["t_s"][::FIGURE_DECIMATE].copy(),
                "s_m": s_m,
                "penetration_m": rec["penetration_m"][::FIGURE_DECIMATE].copy(),
                "alpha": rec["alpha"][::FIGURE_DECIMATE].copy(),
                "contacts": int(r.metrics["contact_count"]),
            }
        out[name] = runs
    return out


def _cell_range(values, scale: float = 1.0, fmt: str = "{:.2f}") -> str:
    vals = [float(v) * scale for v in values if v is not None and not math.isnan(float(v))]
    if not vals:
        return "–"
    lo, hi = min(vals), max(vals)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else (f"{fmt.format(lo)}–{fmt.format(hi)}")


def table_rows(d: dict) -> list[list]:
    """One row per scenario × controller, over the seeds."""
    by: dict[tuple, list] = {}
    for r in d["rows"]:
        by.setdefault((r["task"], r["controller"]), []).append(r)
    out = []
    for name in d["scenarios"]:
        ref = by.get((name, "none"), [])
        ref_force = (
            _mean([float(r["mean_tangential_hand_force_N"] or math.nan) for r in ref]) if ref else math.nan
        )
        for c in CONTROLLERS:
            rs = by.get((name, c), [])
            if not rs:
                continue
            n = len(rs)
            ok = lambda key: sum(bool(r[key]) for r in rs)  # noqa: E731
            force = _mean([float(r["mean_tangential_hand_force_N"] or math.nan) for r in rs])
            out.append(
                [
                    name,
                    c,
                    LABEL[c],
                    _cell_range([r["contact_count"] for r in rs], fmt="{:.0f}"),
                    f"{ok('smooth')}/{n}",
                    _cell_range([r["max_penetration_m"] for r in rs], 1e3),
                    _cell_range([r["steady_penetration_m"] for r in rs], 1e3),
                    f"{ok('on_surface')}/{n}",
                    _cell_range([r["passivity_displayed_min_J"] for r in rs], 1e3, "{:.1f}"),
                    f"{ok('passive')}/{n}",
                    f"{ok('free')}/{n}",
                    _cell_range([r["stick_fraction_brake2"] for r in rs]),
                    f"{force:.2f} ({ref_force:.2f})",
                    f"**{ok(criteria.ALL)}/{n}**",
                ]
            )
    return out


def _criteria_sentence(d: dict) -> str:
    """The criteria and their thresholds on the nominal plain wall (from the data)."""
    th = d.get("thresholds") or {}
    s_mm = 1e3 * th.get("surface_m", math.nan)
    return (
        "They are judged with the suite leaderboard's criteria (`suite/leaderboard.py`, i.e. "
        "`passive_haptic.judge` / `analysis/criteria.py`), absolute and per run, no run "
        "compared with another: *smooth* ≤ "
        f"{th.get('max_entries', math.nan):.0f} wall entries, normal speed in contact (RMS) ≤ a "
        "tenth of the reference's speed along the surface "
        f"({1e3 * th.get('chatter_m_per_s', math.nan):.1f} mm/s on the plain walls) and stalled "
        f"≤ {th.get('max_stall_fraction', math.nan):g} of the steady contact; *passive*: the "
        "observer on the force the brakes actually display (`passivity_displayed_min_J`) dips "
        f"by at most F·s ({1e3 * th.get('passive_J', math.nan):.0f} mJ for the 3 N hand); "
        f"*on_surface*: the handle within ±s = d/5 ({s_mm:.0f} mm for the 5 mm press) of the "
        "surface while the hand presses, first contact included; *free*: travel ≥ "
        f"{th.get('min_travel_fraction', math.nan):g} of the operator's reference along the "
        "surface (no jam) and drag ≤ the wall's own friction + F/2; *all*: the four; a task's "
        "`[expect]` may tighten a bound."
    )


def render(d: dict, fig_folder: str) -> list[str]:
    """The section's Markdown lines."""
    seeds = d["seeds"]
    n_runs = len(d["rows"])
    lines = [
        "## Beyond the paper: extensions and peers",
        "",
        "Not the paper's method: `direct_impedance` and `indirect_robust` are this testbed's "
        "**extensions** (laws in their modules' docstrings, `control/controllers/`), `sdof` "
        "(Swanson and Book) and `band` (Sakaguchi et al.) the **peers** the paper cites, "
        "written from its description (choices stated in their docstrings). "
        + _criteria_sentence(d)
        + " Scenarios: the shipped plain walls (50 and 20 Hz, straight and turned ±8°) and "
        f'every suite task; seeds {seeds[0]}–{seeds[-1]}; {n_runs} runs. A cell "k/N" '
        "counts the seeds meeting a criterion; ranges are over the seeds. Penetration stands "
        "beside smoothness on purpose: a law that lets the handle sink to the hand's reference "
        "depth is smooth and passive and no wall at all (it fails *on_surface*).",
        "",
        "### Board (all scenarios and seeds)",
        "",
        md_table(
            ["controller", "kind", "runs"]
            + [f"{c} [%]" for c in lb.CRITERIA]
            + ["mean tangential hand force [N]"],
            [
                [b["controller"], LABEL.get(b["controller"], ""), b["runs"]]
                + [f"{100 * b['shares'][c]:.0f}" for c in lb.CRITERIA]
                + [f"{b['force']:.3f}"]
                for b in d["board"]
            ],
        ),
        "",
        "### Per scenario",
        "",
        md_table(
            [
                "scenario",
                "controller",
                "kind",
                "contacts",
                "smooth",
                "max pen. [mm]",
                "steady pen. [mm]",
                "on_surface",
                "W_disp min [mJ]",
                "passive",
                "free",
                "brake 2 stuck",
                "tangential hand force [N] (none's)",
                "all",
            ],
            table_rows(d),
        ),
        "",
        _force_sentence(d),
        "",
    ]
    lines += _gaps(d)
    lines += _sensor(d)
    for name in FIGURE_SCENARIOS:
        lines += [f"![beyond_{name}.png]({fig_folder}/beyond_{name}.png)", ""]
    return lines


def _all_share(d: dict, controller: str) -> float:
    rs = [r for r in d["rows"] if r["controller"] == controller]
    return sum(bool(r[criteria.ALL]) for r in rs) / max(1, len(rs))


def _force_sentence(d: dict) -> str:
    """The tangential hand force against no control's, and why a lower mean is not better."""
    by: dict[str, list] = {}
    for r in d["rows"]:
        if r["task"] in PLAIN_WALLS and not r["error"]:
            by.setdefault(r["controller"], []).append(r)
    mean = {c: float(_mean([float(r["mean_tangential_hand_force_N"]) for r in rs])) for c, rs in by.items()}
    ref = mean.get("none", math.nan)
    parts = ", ".join(f"{c} {mean[c]:.2f} N" for c in CONTROLLERS if c in mean)
    return (
        f"Tangential hand force over the plain walls (mean over runs): {parts} (no control "
        f"{ref:.2f} N). Claim 8 found that it follows the hand's normal push × tan γ for "
        "every law, so it moves with how hard and how long the handle is held in the wall: "
        "a chattering run spends time out of the wall (no force at all) and a law that "
        "lets the handle sink is held by the hand's spring, not the wall; a lower mean is "
        "not by itself better, which is why the table puts it beside contacts and "
        "penetration."
    )


def gap_rows(d: dict, controllers=EXTENSIONS, scenarios=PLAIN_WALLS) -> list[list]:
    """(scenario, controller, bound, failing seeds, worst margin) for every bound of the
    criteria (`criterion_margins`, stored in each row's `margins`) missed on some seed."""
    out = []
    for name in scenarios:
        for c in controllers:
            rs = [r for r in d["rows"] if r["task"] == name and r["controller"] == c and not r["error"]]
            labels: list[str] = []
            for r in rs:
                labels += [k for k in r["margins"] if k not in labels]
            for label in labels:
                per = [(r["seed"], r["margins"][label]) for r in rs if label in r["margins"]]
                bad = [(seed, m) for seed, m in per if missed(m)]
                if bad:
                    finite = [m for _, m in bad if not math.isnan(m)]
                    out.append(
                        [
                            name,
                            c,
                            label,
                            f"{len(bad)}/{len(rs)} (seeds " + ",".join(str(s) for s, _ in bad) + ")",
                            f"{min(finite):+.3g}" if finite else "nan",
                        ]
                    )
    return out


def _sensor(d: dict) -> list[str]:
    """Issue 10 §3's sensor variants judged by the criteria, per scenario and variant: all
    criteria met on k of N seeds, and the bounds missed with their worst margin."""
    rows_in = d.get("sensor_rows", [])
    if not rows_in:
        return []
    tasks = sorted({r["task"] for r in rows_in}, key=lambda t: [r["task"] for r in rows_in].index(t))
    rows = []
    for task in tasks:
        name, label = task.split(" | ")
        controller = next(c for c, lab, _ in SENSOR_VARIANTS if lab == label)
        sub = {"rows": [{**r, "task": name} for r in rows_in if r["task"] == task]}
        gaps = gap_rows(sub, controllers=(controller,), scenarios=(name,))
        runs = [r for r in sub["rows"] if r["controller"] == controller]
        rows.append(
            [
                name,
                controller,
                label,
                f"{sum(bool(r[criteria.ALL]) for r in runs)}/{len(runs)}",
                "; ".join(f"{g[2]}: {g[3]}, worst {g[4]}" for g in gaps) or "–",
            ]
        )
    return [
        "### Sensor variants, judged by the criteria",
        "",
        "Each extension under sensor errors (F/T noise and bias, velocity noise), every criterion per seed:",
        "",
        md_table(
            ["scenario", "controller", "sensor", "all criteria met on", "missed (seeds, worst margin)"], rows
        ),
        "",
    ]


def _worst(d: dict, scenario_prefix: str, controller: str, label: str) -> float | None:
    """The worst (smallest) margin of `label` over the plain walls starting with the prefix."""
    vals = [
        r["margins"][label]
        for r in d["rows"]
        if str(r["task"]).startswith(scenario_prefix)
        and r["task"] in PLAIN_WALLS
        and r["controller"] == controller
        and label in r.get("margins", {})
    ]
    vals = [v for v in vals if math.isfinite(v)]
    return min(vals) if vals else None


def _first_contact_sentence(d: dict) -> str:
    """Plain walls where every first contact (every controller that touches the wall, every
    seed) is deeper than s."""
    s_m = (d.get("thresholds") or {}).get("surface_m", math.nan)
    deep = []
    for name in PLAIN_WALLS:
        rows = [r for r in d["rows"] if r["task"] == name and not r["error"]]
        vals = [float(r.get("first_contact_penetration_m") or 0.0) for r in rows]
        touching = [v for v in vals if v > 0.0]
        if touching and min(touching) > s_m:
            never = sorted({r["controller"] for r, v in zip(rows, vals) if v <= 0.0})
            deep.append(
                f"{name} (≥ {1e3 * min(touching):.2f} mm"
                + (
                    f"; {', '.join(never)} never touch{'es' if len(never) == 1 else ''} the wall"
                    if never
                    else ""
                )
                + ")"
            )
    if not deep:
        return ""
    return (
        "On " + ", ".join(deep) + " every first contact, on every seed, is deeper than "
        f"s = {1e3 * s_m:.0f} mm: until the first virtual-environment sample inside the wall "
        "Fd = 0 and no law brakes (the VE hold, claim 5), so no law in this table that touches "
        "the wall meets *on_surface* there, whatever it does after the first contact. "
    )


def _gaps(d: dict) -> list[str]:
    rows = gap_rows(d)
    share = d.get("slide_stick_share", {})
    geo = ", ".join(f"{rot:+g}°: {100 * v:.0f} %" for rot, v in share.items())
    sink = _worst(d, "plain_wall_m8", "direct_impedance", "on_surface: in ≤ s [mm]")
    stall = _worst(d, "plain_wall_m8", "indirect_robust", "smooth: stall ≤ 0.2")
    chatter = _worst(d, "plain_wall_", "indirect_robust", "smooth: chatter ≤ v/10 [mm/s]")
    tilt = []
    if sink is not None and sink < 0:
        tilt.append(f"`direct_impedance` lets the handle sink (in ≤ s missed by up to {-sink:.2f} mm)")
    if stall is not None and stall < 0:
        tilt.append(f"`indirect_robust` stalls it (stall ≤ 0.2 missed by up to {-stall:.2f})")
    return [
        "### Where the extensions miss the criteria (plain walls)",
        "",
        "Each bound of the criteria as a margin in its unit (negative: missed by that much), "
        "worst over the seeds that miss it:",
        "",
        md_table(["scenario", "controller", "bound", "missed on", "worst margin"], rows)
        if rows
        else "Every bound is met on every plain wall and seed.",
        "",
        _first_contact_sentence(d)
        + (
            f"`indirect_robust`'s normal speed in contact exceeds the chatter bound on plain walls by "
            f"up to {-chatter:.1f} mm/s (no law was changed for the new instrument). "
            if chatter is not None and chatter < 0
            else ""
        )
        + "On walls turned toward −8° the slide itself needs almost no turn of brake 2's shaft, "
        "and it reverses along the path (`passive_haptic_lab/analysis/slide_geometry.py`): on an "
        f"*ideal* slide at 0.5 mm depth |θ̇B2| is below the stick threshold on this share of the "
        f"path: {geo}. While brake 2 holds there, the handle moves on brake 1's free line, a few "
        "degrees into the wall, and the region-II force approximation gives brake 1 almost no "
        "share of Fc, so a scalar α cannot resist the sinking"
        + (": " + " and ".join(tilt) + "." if tilt else ".")
        + " Neither law was changed here.",
        "",
    ]


DRAWN = tuple(f"beyond_{name}.png" for name in FIGURE_SCENARIOS)
