"""`passive-haptic check PATH...`: run scenarios against their [expect] bounds."""

from __future__ import annotations

import math
import sys
import pathlib
from typing import TYPE_CHECKING

from passive_haptic.cli import overrides
from passive_haptic.sim import resolution as scenario_mod
from passive_haptic import resources
from passive_haptic.errors import ScenarioError
from passive_haptic.analysis.metrics import flatten

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


def add_parser(sub) -> None:
    p = sub.add_parser(
        "check", help="run scenarios against their [expect] bounds (non-zero exit on any failure)"
    )
    p.add_argument(
        "paths",
        nargs="+",
        metavar="PATH",
        help="scenario files, folders of them (searched recursively) or shipped names",
    )
    overrides.add_set_argument(p)
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="N",
        help="run the scenarios in N local processes (default 1); the table is the same for any N",
    )
    p.set_defaults(func=main)


def scenario_files(paths) -> list[pathlib.Path]:
    files = []
    for raw in paths:
        path = pathlib.Path(raw)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.toml") if p.is_file())  # subfolders too (suite/)
            if not found:
                raise ScenarioError(f"{path}: no .toml scenario files in this folder")
            files += found
        elif path.is_file():
            files.append(path)
        else:  # a shipped scenario's bare name, as `run` takes it (or the shipped name's error)
            files.append(resources.resolve_scenario(raw))
    return files


def controllers_to_check(scenario: Scenario) -> list[str]:
    named = [k for k in scenario.expect if k != "*"]
    return named or [scenario.controller.kind]


def evaluate(metrics: dict, bounds: dict) -> list[tuple[str, float, str, float, bool]]:
    """Rows (metric, value, op, bound, ok) for every bound."""
    flat = flatten(metrics)
    rows = []
    for metric, bound in bounds.items():
        value = flat.get(metric, math.nan)
        for op, limit in bound.items():
            ok = (value >= limit) if op == "min" else (value <= limit)
            ok = bool(ok) and not (isinstance(value, float) and math.isnan(value))
            rows.append((metric, value, "≥" if op == "min" else "≤", limit, ok))
    return rows


def _run_all(scenarios, workers: int) -> list[dict]:
    """The flattened metrics (and `error`) of every scenario × checked controller, in order, run
    through the sweep machinery (one process, or a local pool of `workers`)."""
    from passive_haptic.suite import sweep

    pairs = [
        (scenario, kind)
        for scenario in scenarios
        if any(scenario.expect.values()) or len(scenario.expect) > 1
        for kind in controllers_to_check(scenario)
    ]
    tasks = [
        sweep.Task(i, {}, kind, scenario.with_overrides({"controller.kind": kind}))
        for i, (scenario, kind) in enumerate(pairs)
    ]
    return sweep.run_sweep(tasks, workers=max(1, workers))


def main(args) -> int:
    sets = overrides.parse_sets(args.set)
    scenarios = [
        overrides.apply(scenario_mod.load(p), sets) for p in scenario_files(args.paths)
    ]  # validate all first
    if args.workers < 1:
        raise ScenarioError(f"--workers: expected a whole number ≥ 1, got {args.workers}")
    try:
        rows = iter(_run_all(scenarios, args.workers))
    except KeyboardInterrupt as err:  # Ctrl-C: a cut-short check proves nothing either way
        done = len(getattr(err, "rows", []))
        print(f"interrupted after {done} runs: nothing judged")
        return 130
    failures = checked = 0
    sw = max([len("scenario"), *(len(s.name) for s in scenarios)])
    cw = max([len("controller"), *(len(k) for s in scenarios for k in controllers_to_check(s))])
    print(f"{'scenario':<{sw}} {'controller':<{cw}} {'metric':<32} {'value':>12}   bound        result")
    for scenario in scenarios:
        if not any(scenario.expect.values()) and len(scenario.expect) <= 1:
            print(f"{scenario.name:<{sw}} {'-':<{cw}} (no [expect] table: skipped)")
            continue
        for kind in controllers_to_check(scenario):
            row = next(rows)
            if row["error"]:  # a failed run fails the check; the others still run
                checked += 1
                failures += 1
                print(f"{scenario.name:<{sw}} {kind:<{cw}} run failed: {row['error']}")
                continue
            bounds = dict(scenario.expect.get("*", {})) | scenario.expect.get(kind, {})
            for metric, value, op, limit, ok in evaluate(row, bounds):
                checked += 1
                failures += not ok
                print(
                    f"{scenario.name:<{sw}} {kind:<{cw}} {metric:<32} {value:>12.5g}   "
                    f"{op} {limit:<10.4g} {'pass' if ok else 'FAIL'}"
                )
    print(f"{checked - failures} passed, {failures} failed")
    if checked == 0:  # a gate that checks nothing must not pass silently
        print("check: no [expect] bounds in any scenario given: nothing was checked", file=sys.stderr)
        return 1
    return 1 if failures else 0
