"""The tilted plain walls answered by search: the `oracle` (privileged reference, not a
deployable law) on the paper's plain wall turned −12° … +12° at 20 and 50 Hz, seeds 0–5, through
the sweep machinery (local processes or a Dask scheduler), and which criteria it meets.

    python -m passive_haptic_lab.experiments.tilted_wall_oracle [--angles -12,-8,-4,0,4,8,12]
        [--rates 20,50] [--seeds 0-5] [--workers N | --scheduler ADDR] [--duration-s 4.0]
        [--out passive_haptic_lab/experiments/tilted_wall_oracle]

The wall turns about the surface point under the handle's start, (0.055, 0.225) m, with
`[wall] angle_deg` = θ (n = (sin θ, −cos θ)); the slide direction turns with it, (cos θ, sin θ)
(the shipped `plain_wall_m8_50hz` is θ = −8°). Writes OUT.csv (one row per run, the sweep's
columns) and OUT.txt: per angle and rate, the share of seeds meeting each criterion and all of
them, and the bound the runs miss by the most (mean margin over seeds, in its unit) or, where
every bound is met, the tightest one. Wall time on this machine: see OUT.txt's last line.
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import sys

import passive_haptic as ph
from passive_haptic.analysis import criteria
from passive_haptic.cli.suite import parse_seeds
from passive_haptic.suite import sweep

PIVOT_M = (0.055, 0.225)  # the surface point under the shipped start (0.055, 0.215)
REACHED = "on_surface: reached the surface"


def tilted(base, angle_deg: float, rate_hz: int, duration_s: float | None):
    """The plain wall turned by `angle_deg` about `PIVOT_M`, the slide turned with it."""
    theta = math.radians(angle_deg)
    overrides = {
        "wall.angle_deg": float(angle_deg),
        "wall.point_m": list(PIVOT_M),
        "wall.update_rate_hz": rate_hz,
        "operator.direction": [math.cos(theta), math.sin(theta)],
    }
    if duration_s is not None:
        overrides["duration_s"] = duration_s
    return base.with_overrides(overrides)


def build_tasks(angles, rates, seeds, duration_s=None) -> list[sweep.Task]:
    base = ph.load_scenario("plain_wall_50hz")
    tasks: list[sweep.Task] = []
    for angle in angles:
        for rate in rates:
            scenario = tilted(base, angle, rate, duration_s)
            for t in sweep.expand(scenario, {"seed": seeds}, ["oracle"]):
                params = {"angle_deg": angle, "rate_hz": rate, **t.params}
                tasks.append(sweep.Task(len(tasks), params, t.controller, t.scenario))
    return tasks


def table(rows, tasks) -> list[dict]:
    """Per (angle, rate): the shares of seeds meeting each criterion, the worst bound."""
    scenario_of = {t.index: t.scenario for t in tasks}
    groups: dict[tuple, list[tuple[dict, dict]]] = {}
    for row in rows:
        scenario = scenario_of[row["run"]]
        failed = bool(row["error"])
        verdict = criteria.judge_metrics(row, scenario, "oracle", failed=failed)
        margins = criteria.margins(row, scenario, "oracle")
        if failed:
            margins = {k: -math.inf for k in margins}
        groups.setdefault((row["angle_deg"], row["rate_hz"]), []).append((verdict, margins))
    out = []
    for (angle, rate), runs in sorted(groups.items()):
        n = len(runs)
        bounds = list(runs[0][1])
        mean = {}
        for b in bounds:
            values = [m[b] for _, m in runs if not math.isnan(m[b])]
            mean[b] = sum(values) / len(values) if values else math.nan
        # "reached the surface" is 0 when met (−inf when not): no measure of how tight.
        graded = [b for b in bounds if b != REACHED or mean[b] < 0.0] or bounds
        worst = min(graded, key=lambda b: mean[b] if not math.isnan(mean[b]) else -math.inf)
        out.append(
            {
                "angle_deg": angle,
                "rate_hz": rate,
                "seeds": n,
                **{c: sum(v[c] for v, _ in runs) / n for c in criteria.KEYS},
                "worst_bound": worst,
                "worst_margin": mean[worst],
            }
        )
    return out


def format_table(summary: list[dict]) -> str:
    head = f"{'angle °':>8}{'rate Hz':>8}{'seeds':>6}" + "".join(f"{c:>11}" for c in criteria.KEYS)
    lines = [head + "   tightest or most missed bound (mean margin over seeds)"]
    for r in summary:
        lines.append(
            f"{r['angle_deg']:>8g}{r['rate_hz']:>8}{r['seeds']:>6}"
            + "".join(f"{100 * r[c]:>10.0f}%" for c in criteria.KEYS)
            + f"   {r['worst_bound']}: "
            + ("missing (missed)" if math.isnan(r["worst_margin"]) else f"{r['worst_margin']:+.3g}")
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--angles", default="-12,-8,-4,0,4,8,12")
    p.add_argument("--rates", default="20,50")
    p.add_argument("--seeds", default="0-5")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address (tcp://host:8786)")
    p.add_argument("--duration-s", type=float, default=None, help="shorten the runs (default: 4 s)")
    p.add_argument(
        "--out", default="passive_haptic_lab/experiments/tilted_wall_oracle", help="OUT.csv and OUT.txt"
    )
    p.add_argument("--table-only", action="store_true", help="rewrite OUT.txt's table from OUT.csv")
    args = p.parse_args(argv)
    angles = [float(a) for a in args.angles.split(",")]
    rates = [int(r) for r in args.rates.split(",")]
    tasks = build_tasks(angles, rates, parse_seeds(args.seeds), args.duration_s)
    out = pathlib.Path(args.out)
    if args.table_only:
        if not out.with_suffix(".csv").is_file():
            print(f"error: {out.with_suffix('.csv')}: no such file (--table-only reads it)", file=sys.stderr)
            return 2
        with out.with_suffix(".csv").open(encoding="utf-8", newline="") as f:
            rows = [
                r | {"run": int(r["run"]), "angle_deg": float(r["angle_deg"]), "rate_hz": int(r["rate_hz"])}
                for r in csv.DictReader(line for line in f if not line.startswith("#"))
            ]
        text = format_table(table(rows, tasks))
        txt = out.with_suffix(".txt")
        old = txt.read_text(encoding="utf-8").split("\n\n") if txt.is_file() else [f"From {out.name}.csv", ""]
        txt.write_text("\n\n".join([old[0], text, *old[2:]]), encoding="utf-8")
        print(text)
        return 0
    workers = args.workers or sweep.default_workers()
    print(f"{len(tasks)} oracle runs on {args.scheduler or f'{workers} worker(s)'}", file=sys.stderr)
    rows, interrupted, elapsed = sweep.run_with_progress(tasks, workers, args.scheduler)
    sweep.write_csv(out.with_suffix(".csv"), rows, ["angle_deg", "rate_hz", "seed"])
    text = format_table(table(rows, tasks))
    text += f"\n\n{len(rows)} runs in {elapsed:.0f} s wall on {args.scheduler or f'{workers} worker(s)'}"
    out.with_suffix(".txt").write_text(
        "The oracle (privileged reference, not a deployable law) on the plain wall turned about "
        f"{PIVOT_M} m\n(`python -m passive_haptic_lab.experiments.tilted_wall_oracle {' '.join(argv or sys.argv[1:])}`)\n\n"
        + text
        + "\n",
        encoding="utf-8",
    )
    print(text)
    return 130 if interrupted else 0


if __name__ == "__main__":
    raise SystemExit(main())
