"""`passive-haptic run SCENARIO [--controller KIND] [--json FILE] [--rrd FILE]`."""

from __future__ import annotations

import sys

from passive_haptic import scenario as scenario_mod
from passive_haptic.output import check_target, write_json
from passive_haptic.runner import run_scenario
from passive_haptic.summary import table


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run one scenario headless and print its metrics")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--controller", metavar="KIND", help="override [controller] kind")
    p.add_argument("--json", metavar="FILE", help="write the metrics as one JSON object")
    p.set_defaults(func=main)


def main(args) -> int:
    scenario = scenario_mod.load(args.scenario)
    if args.json:
        check_target(args.json)  # a bad output name fails before the run, exit 2
    result = run_scenario(scenario, controller=args.controller)
    metrics = dict(result.metrics)
    metrics = {"scenario": scenario.name, "controller": result.controller} | metrics
    print(f"{scenario.name}: controller {result.controller}, "
          f"{metrics['sim_time_s']:.3f} s simulated in {metrics['wall_time_s']:.3f} s")
    print(table({result.controller: result.metrics}))
    if args.json:
        write_json(args.json, metrics)
    if not result.completed:
        print("interrupted: metrics cover the part that ran", file=sys.stderr)
        return 130
    return 0
