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
from passive_haptic.studies.reproduction.context import Context, load_shipped
from passive_haptic.studies.reproduction.formatting import md_table

PAPER = ("none", "tdpc", "direct", "indirect")
EXTENSIONS = ("direct_impedance", "indirect_robust")
PEERS = ("sdof", "band")
CONTROLLERS = PAPER + EXTENSIONS + PEERS
PLAIN_WALLS = ("plain_wall_50hz", "plain_wall_20hz", "plain_wall_p8_50hz", "plain_wall_m8_50hz",
               "plain_wall_p8_20hz", "plain_wall_m8_20hz")
FIGURE_SCENARIOS = ("plain_wall_50hz", "plain_wall_m8_50hz")
FIGURE_CONTROLLERS = ("direct", "indirect", "direct_impedance", "indirect_robust", "sdof", "band")
FIGURE_DECIMATE = 5  # every 5th control tick in the figures' data
LABEL = {c: "paper" for c in PAPER} | {c: "extension" for c in EXTENSIONS} | {
    c: "peer" for c in PEERS}
LABEL["none"] = "reference"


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
            tasks.append(sweep.Task(len(tasks), {"task": name, **t.params}, t.controller,
                                    t.scenario))
    if progress is not None:
        progress(f"beyond the paper: {len(tasks)} runs in worker processes")
    rows = sweep.run_sweep(tasks, workers=workers or _workers())
    ctx.run_count += len(rows)
    ctx.sim_time_s += sum(float(r.get("sim_time_s") or 0.0) for r in rows)
    expects = {name: sc.expect for name, sc in scenarios.items()}
    refs = {(r["task"], r["seed"]): r for r in rows if r["controller"] == lb.REFERENCE}
    keep = ("task", "seed", "controller", "error", "contact_count", "passivity_min_J",
            "max_penetration_m", "steady_penetration_m", "tangential_distance_m",
            "mean_tangential_hand_force_N", "stick_fraction_brake2")
    judged = []
    for r in rows:
        verdict = lb.judge(r, refs.get((r["task"], r["seed"])), expects.get(r["task"]))
        judged.append({**{k: r.get(k) for k in keep}, **verdict})
    board = lb.leaderboard(rows, expects)
    return {"seeds": list(ctx.seeds), "scenarios": list(scenarios), "rows": judged,
            "board": [{"controller": b.controller, "runs": b.runs, "shares": b.shares,
                       "force": b.mean_tangential_hand_force_N} for b in board],
            "figures": figure_data(ctx)}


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
            runs[c] = {"t_s": rec["t_s"][::FIGURE_DECIMATE].copy(), "s_m": s_m,
                       "penetration_m": rec["penetration_m"][::FIGURE_DECIMATE].copy(),
                       "alpha": rec["alpha"][::FIGURE_DECIMATE].copy(),
                       "contacts": int(r.metrics["contact_count"])}
        out[name] = runs
    return out


def _cell_range(values, scale: float = 1.0, fmt: str = "{:.2f}") -> str:
    vals = [float(v) * scale for v in values if v is not None and not math.isnan(float(v))]
    if not vals:
        return "–"
    lo, hi = min(vals), max(vals)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else (
        f"{fmt.format(lo)}–{fmt.format(hi)}")


def table_rows(d: dict) -> list[list]:
    """One row per scenario × controller, over the seeds."""
    by = {}
    for r in d["rows"]:
        by.setdefault((r["task"], r["controller"]), []).append(r)
    out = []
    for name in d["scenarios"]:
        ref = by.get((name, lb.REFERENCE), [])
        ref_force = np.nanmean([float(r["mean_tangential_hand_force_N"] or math.nan)
                                for r in ref]) if ref else math.nan
        for c in CONTROLLERS:
            rs = by.get((name, c), [])
            if not rs:
                continue
            n = len(rs)
            ok = lambda key: sum(bool(r[key]) for r in rs)  # noqa: E731
            every = sum(all(r[k] for k in lb.CRITERIA) for r in rs)
            force = np.nanmean([float(r["mean_tangential_hand_force_N"] or math.nan)
                                for r in rs])
            out.append([name, c, LABEL[c],
                        _cell_range([r["contact_count"] for r in rs], fmt="{:.0f}"),
                        f"{ok('smooth')}/{n}",
                        _cell_range([r["max_penetration_m"] for r in rs], 1e3),
                        _cell_range([r["steady_penetration_m"] for r in rs], 1e3),
                        f"{ok('bounded')}/{n}", f"{ok('passive')}/{n}", f"{ok('free')}/{n}",
                        _cell_range([r["stick_fraction_brake2"] for r in rs]),
                        f"{force:.2f} ({ref_force:.2f})", f"**{every}/{n}**"])
    return out


def render(d: dict, fig_folder: str) -> list[str]:
    """The section's Markdown lines."""
    seeds = d["seeds"]
    n_runs = len(d["rows"])
    lines = [
        "## Beyond the paper: extensions and peers", "",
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
        f"{seeds[0]}–{seeds[-1]}; {n_runs} runs. A cell \"k/N\" counts the seeds meeting a "
        "criterion; ranges are over the seeds. Penetration stands beside smoothness on "
        "purpose: a law that lets the handle sink to the hand's reference depth is smooth and "
        "passive and no wall at all.", "",
        "### Board (all scenarios and seeds)", "",
        md_table(["controller", "kind", "runs"] + [f"{c} [%]" for c in lb.CRITERIA]
                 + ["all four [%]", "mean tangential hand force [N]"],
                 [[b["controller"], LABEL.get(b["controller"], ""), b["runs"]]
                  + [f"{100 * b['shares'][c]:.0f}" for c in lb.CRITERIA]
                  + [f"{100 * _all_share(d, b['controller']):.0f}", f"{b['force']:.3f}"]
                  for b in d["board"]]), "",
        "### Per scenario", "",
        md_table(["scenario", "controller", "kind", "contacts", "smooth", "max pen. [mm]",
                  "steady pen. [mm]", "bounded", "passive", "free", "brake 2 stuck",
                  "tangential hand force [N] (none's)", "all four"], table_rows(d)), "",
        _force_sentence(d), "",
    ]
    for name in FIGURE_SCENARIOS:
        lines += [f"![beyond_{name}.png]({fig_folder}/beyond_{name}.png)", ""]
    return lines


def _all_share(d: dict, controller: str) -> float:
    rs = [r for r in d["rows"] if r["controller"] == controller]
    return sum(all(r[k] for k in lb.CRITERIA) for r in rs) / max(1, len(rs))


def _force_sentence(d: dict) -> str:
    """The tangential hand force against no control's, and why a lower mean is not better."""
    by = {}
    for r in d["rows"]:
        if r["task"] in PLAIN_WALLS and not r["error"]:
            by.setdefault(r["controller"], []).append(r)
    mean = {c: float(np.nanmean([float(r["mean_tangential_hand_force_N"]) for r in rs]))
            for c, rs in by.items()}
    ref = mean.get(lb.REFERENCE, math.nan)
    parts = ", ".join(f"{c} {mean[c]:.2f} N" for c in CONTROLLERS if c in mean)
    return (f"Tangential hand force over the plain walls (mean over runs): {parts} (no control "
            f"{ref:.2f} N). Claim 8 found that it follows the hand's normal push × tan γ for "
            "every law, so it moves with how hard and how long the handle is held in the wall: "
            "a chattering run spends time out of the wall (no force at all) and a law that "
            "lets the handle sink is held by the hand's spring, not the wall; a lower mean is "
            "not by itself better, which is why the table puts it beside contacts and "
            "penetration.")


DRAWN = tuple(f"beyond_{name}.png" for name in FIGURE_SCENARIOS)
