"""The report's "Beyond the paper" section: extensions and peers against the paper's laws.

Data phase, `compute(ctx)`: every controller of `CONTROLLERS` on every scenario of
`scenario_names()` (the shipped plain walls, 50 and 20 Hz, straight and turned ±8°, and the
suite tasks) for the noise seeds `ctx.seeds`, run in worker processes through the sweep runner
(`studies.sweep.run_sweep`: the rows are metrics only, no recording), and judged with the
leaderboard's own criteria (`studies.leaderboard.judge` / `leaderboard`: smooth, passive,
bounded, free, against `none` on the same task and seed, with the task's `[expect]` bounds).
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
from passive_haptic.scenario import load
from passive_haptic.studies import leaderboard as lb
from passive_haptic.studies import sweep
from passive_haptic.analysis import slide_geometry
from passive_haptic.studies.reproduction.context import Context, load_shipped, plain_wall_overrides
from passive_haptic.studies.reproduction.formatting import md_table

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
STICK2_GOAL = 0.2  # issue 10 §3: brake 2 stuck less than this share of contact (strict)
STICK2_NAME = f"brake 2 stuck < {STICK2_GOAL:g}"
# Issue 10 §3's sensor goals: direct_impedance under F/T noise and bias, indirect_robust under
# velocity noise (with the F/T noise too: it must hold "with any F/T noise"). The velocity noise
# is added to the shaft-rate estimate, which indirect_robust never reads (it differentiates the
# encoder positions itself): the noise reaches it only through the passive constraint's
# slip/stick test, i.e. through Fc. The variant tests that path, not the law's own estimator.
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


def _load(name: str):
    if name.startswith("suite/"):
        return load(resources.scenarios_dir() / f"{name}.toml")
    return load_shipped(name)


def _workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def compute(ctx: Context, progress=None, workers: int | None = None) -> dict:
    """The table's rows (metrics per scenario × controller × seed), the board and the figures'
    data."""
    scenarios = {name: _load(name) for name in scenario_names()}
    tasks: list[sweep.Task] = []
    for name, sc in scenarios.items():
        for t in sweep.expand(sc, {"seed": list(ctx.seeds)}, CONTROLLERS):
            tasks.append(sweep.Task(len(tasks), {"task": name, **t.params}, t.controller, t.scenario))
    for name in SENSOR_SCENARIOS:
        for controller, label, over in SENSOR_VARIANTS:
            point = scenarios[name].with_overrides(over)
            for t in sweep.expand(point, {"seed": list(ctx.seeds)}, [controller, lb.REFERENCE]):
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
    expects = {name: sc.expect for name, sc in scenarios.items()}
    refs = {(r["task"], r["seed"]): r for r in rows if r["controller"] == lb.REFERENCE}
    keep = (
        "task",
        "seed",
        "controller",
        "error",
        "contact_count",
        "passivity_min_J",
        "max_penetration_m",
        "steady_penetration_m",
        "tangential_distance_m",
        "mean_tangential_hand_force_N",
        "stick_fraction_brake2",
    )
    judged = []
    for r in rows:
        verdict = lb.judge(r, refs.get((r["task"], r["seed"])), expects.get(r["task"]))
        judged.append({**{k: r.get(k) for k in keep}, **verdict})
    sensor_rows = [r for r in judged if " | " in str(r["task"])]
    judged = [r for r in judged if " | " not in str(r["task"])]
    board = lb.leaderboard([r for r in rows if " | " not in str(r["task"])], expects)
    geometry = {}
    for rot in SLIDE_ROTATIONS_DEG:
        sc = load_shipped("plain_wall_50hz")
        sc = sc.with_overrides(plain_wall_overrides(wall_rotation_deg=rot, base=sc))
        geometry[rot] = slide_geometry.stick_share(sc, brake=1)
    return {
        "seeds": list(ctx.seeds),
        "scenarios": list(scenarios),
        "rows": judged,
        "slide_stick_share": geometry,
        "sensor_rows": sensor_rows,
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
        ref = by.get((name, lb.REFERENCE), [])
        ref_force = (
            _mean([float(r["mean_tangential_hand_force_N"] or math.nan) for r in ref]) if ref else math.nan
        )
        for c in CONTROLLERS:
            rs = by.get((name, c), [])
            if not rs:
                continue
            n = len(rs)
            ok = lambda key: sum(bool(r[key]) for r in rs)  # noqa: E731
            every = sum(all(r[k] for k in lb.CRITERIA) for r in rs)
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
                    f"{ok('bounded')}/{n}",
                    f"{ok('passive')}/{n}",
                    f"{ok('free')}/{n}",
                    _cell_range([r["stick_fraction_brake2"] for r in rs]),
                    f"{force:.2f} ({ref_force:.2f})",
                    f"**{every}/{n}**",
                ]
            )
    return out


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
        "written from its description (choices stated in their docstrings). They are judged "
        "with the suite leaderboard's criteria (`studies/leaderboard.py`), per run against no "
        "control on the same scenario and seed: *smooth* ≤ "
        f"{lb.SMOOTH_MAX_CONTACTS} wall entries; *passive* W_min ≥ 0; *bounded* (the wall "
        "stays a wall) steady penetration ≤ no control's max penetration and max penetration "
        f"≤ {lb.REFERENCE_MAX_FACTOR:g} × no control's + {lb.REFERENCE_MAX_MARGIN_M * 1e3:g} mm "
        "(and the task's own `[expect]` bounds); *free* tangential distance ≥ "
        f"{lb.FREE_FRACTION:g} × no control's (no jam). Scenarios: the shipped plain walls "
        "(50 and 20 Hz, straight and turned ±8°) and every suite task; seeds "
        f'{seeds[0]}–{seeds[-1]}; {n_runs} runs. A cell "k/N" counts the seeds meeting a '
        "criterion; ranges are over the seeds. Penetration stands beside smoothness on "
        "purpose: a law that lets the handle sink to the hand's reference depth is smooth and "
        "passive and no wall at all.",
        "",
        "### Board (all scenarios and seeds)",
        "",
        md_table(
            ["controller", "kind", "runs"]
            + [f"{c} [%]" for c in lb.CRITERIA]
            + ["all four [%]", "mean tangential hand force [N]"],
            [
                [b["controller"], LABEL.get(b["controller"], ""), b["runs"]]
                + [f"{100 * b['shares'][c]:.0f}" for c in lb.CRITERIA]
                + [f"{100 * _all_share(d, b['controller']):.0f}", f"{b['force']:.3f}"]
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
                "bounded",
                "passive",
                "free",
                "brake 2 stuck",
                "tangential hand force [N] (none's)",
                "all four",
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
    return sum(all(r[k] for k in lb.CRITERIA) for r in rs) / max(1, len(rs))


def _force_sentence(d: dict) -> str:
    """The tangential hand force against no control's, and why a lower mean is not better."""
    by: dict[str, list] = {}
    for r in d["rows"]:
        if r["task"] in PLAIN_WALLS and not r["error"]:
            by.setdefault(r["controller"], []).append(r)
    mean = {c: float(_mean([float(r["mean_tangential_hand_force_N"]) for r in rs])) for c, rs in by.items()}
    ref = mean.get(lb.REFERENCE, math.nan)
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


def _margins(r: dict, ref: dict | None) -> dict:
    """Per goal: the margin (≥ 0 met) in the goal's own unit, against no control's run."""
    out = {
        "contacts ≤ 2": lb.SMOOTH_MAX_CONTACTS - float(r["contact_count"]),
        "passivity ≥ 0 [J]": float(r["passivity_min_J"]),
        STICK2_NAME: STICK2_GOAL - float(r["stick_fraction_brake2"]),
    }
    if ref is not None and not ref["error"]:
        rmax = float(ref["max_penetration_m"])
        out["steady pen. ≤ none's max [mm]"] = 1e3 * (rmax - float(r["steady_penetration_m"]))
        out["max pen. ≤ 1.1 none's + 0.1 mm [mm]"] = 1e3 * (
            lb.REFERENCE_MAX_FACTOR * rmax + lb.REFERENCE_MAX_MARGIN_M - float(r["max_penetration_m"])
        )
        out["travel ≥ 0.9 none's [mm]"] = 1e3 * (
            float(r["tangential_distance_m"]) - lb.FREE_FRACTION * float(ref["tangential_distance_m"])
        )
    return out


def gap_rows(d: dict, controllers=EXTENSIONS, scenarios=PLAIN_WALLS) -> list[list]:
    """(scenario, controller, goal, failing seeds, worst margin) where a goal of issue 10 §3 is
    missed on some seed."""
    refs = {(r["task"], r["seed"]): r for r in d["rows"] if r["controller"] == lb.REFERENCE}
    out = []
    for name in scenarios:
        for c in controllers:
            rs = [r for r in d["rows"] if r["task"] == name and r["controller"] == c]
            per = [_margins(r, refs.get((name, r["seed"]))) for r in rs if not r["error"]]
            for goal in per[0] if per else {}:
                vals = [m[goal] for m in per if goal in m]
                bad = [
                    r["seed"]
                    for r, m in zip(rs, per)
                    if goal in m and (m[goal] <= 0.0 if goal == STICK2_NAME else m[goal] < 0.0)
                ]
                if bad:
                    out.append(
                        [
                            name,
                            c,
                            goal,
                            f"{len(bad)}/{len(rs)} (seeds " + ",".join(str(b) for b in bad) + ")",
                            f"{min(vals):+.3g}",
                        ]
                    )
    return out


def _sensor(d: dict) -> list[str]:
    """Issue 10 §3's sensor goals, per scenario and variant: every goal met on k of N seeds,
    and the goals missed with their worst margin."""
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
        n = sum(1 for r in sub["rows"] if r["controller"] == controller)
        missed = set()
        for g in gaps:
            missed |= {int(x) for x in g[3].split("seeds ")[1].rstrip(")").split(",")}
        rows.append(
            [
                name,
                controller,
                label,
                f"{n - len(missed)}/{n}",
                "; ".join(f"{g[2]}: {g[3]}, worst {g[4]}" for g in gaps) or "–",
            ]
        )
    return [
        "### Sensor goals of issue 10 §3",
        "",
        "Every goal (contacts ≤ 2, passivity ≥ 0, brake 2 stuck < 0.2, penetrations and "
        "travel against no control under the same sensor) per seed:",
        "",
        md_table(
            ["scenario", "controller", "sensor", "all goals met on", "missed (seeds, worst margin)"], rows
        ),
        "",
    ]


def _gaps(d: dict) -> list[str]:
    rows = gap_rows(d)
    share = d.get("slide_stick_share", {})
    geo = ", ".join(f"{rot:+g}°: {100 * v:.0f} %" for rot, v in share.items())
    return [
        "### Where the extensions miss the goals of issue 10 §3 (plain walls)",
        "",
        "Margins in each goal's unit (negative: missed by that much), worst over the seeds that miss it:",
        "",
        md_table(["scenario", "controller", "goal", "missed on", "worst margin"], rows)
        if rows
        else "Every goal is met on every plain wall and seed.",
        "",
        "Why, from the signals (`passive_haptic/analysis/slide_geometry.py`, and the laws' "
        "docstrings): on walls turned toward −8° the slide itself needs almost no turn of "
        "brake 2's shaft, and it reverses along the path; on an *ideal* slide at 0.5 mm depth "
        f"|θ̇B2| is below the stick threshold on this share of the path: {geo}. A law that "
        "keeps any torque on brake 2 there counts as stuck, so the brake-2 goal cannot be met "
        "at −8° by holding the wall with brake 2. While brake 2 holds, the handle moves on "
        "brake 1's free line, a few degrees into the wall, and the region-II force "
        "approximation gives brake 1 almost no share of Fc, so a scalar α cannot resist the "
        "sinking: `direct_impedance` then sinks (its max penetration above no control's), and "
        "`indirect_robust`, which holds a stuck handle rather than release it deeper than the "
        "first contact, stays at the first contact's depth (its steady penetration a few "
        "hundredths of a mm above no control's max at 20 Hz). `direct_impedance`'s passivity "
        "misses are of −1e-5 to −2e-3 J: after the first contact its spring term "
        "k_s(δ − δ_ref) pushes the handle back out toward δ_ref with an outward command while "
        "it moves out, which the common observer (along n_d, from t = 0, with little stored "
        "since α is small from the first in-wall tick) books as returned energy. An energy "
        "bound on the law's own observer (α capped so that Ŵ stays ≥ 0 when pushing out on an "
        "outward-moving handle) was tried and dropped: it left W_min at −2e-3 J at 20 Hz (the "
        "law's estimated velocity is not the observer's true one) and raised brake 2's stuck "
        "share there from 0.19 to 0.32. Neither law was changed here: the tilted-wall misses "
        "need a command beyond α Fc (loading brake 1 along its free line), not a retuned "
        "constant.",
        "",
    ]


DRAWN = tuple(f"beyond_{name}.png" for name in FIGURE_SCENARIOS)
