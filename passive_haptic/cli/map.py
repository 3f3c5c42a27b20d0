"""`passive-haptic map SCENARIO --controllers a,b [--stiffness 1e3,1e5,1e7] [--rates 20,50,1000]
[--damping 0,200] [--seeds 0-5] [--workers N] [--scheduler ADDR] [--set KEY=VALUE] --out DIR`.

The renderable-stiffness map (`passive_haptic.suite.stiffness_map`): for each controller, every
wall stiffness × virtual-environment rate (× wall damping with --damping) × seed, run through the
sweep machinery (local processes, or a Dask cluster with --scheduler; a tqdm progress bar on
stderr) and judged by the criteria (`passive_haptic.judge`). Writes `DIR/map.csv` (one row per
cell × controller × seed: the grid keys, the verdicts, the metrics, the provenance columns of
`output.provenance`, `error`) and `DIR/map_CONTROLLER.png` (one heatmap per law), atomically,
and prints each law's grid. Exit 0 when every run ran (whatever the verdicts), 1 when a run
failed (its row says why), 2 for bad input (nothing is written), 130 when interrupted (the
files then hold the runs that finished).
"""

from __future__ import annotations

import os
import pathlib
import re
import sys
import time

from passive_haptic.cli import overrides
from passive_haptic.cli.suite import parse_controllers, parse_seeds
from passive_haptic.cli.sweep import add_parallel_arguments
from passive_haptic.errors import ScenarioError
from passive_haptic.output.figures.stiffness_map import stiffness_text
from passive_haptic.output.files import check_target
from passive_haptic.suite import stiffness_map as smap
from passive_haptic.suite import sweep

DEFAULT_SEEDS = "0-5"


def _numbers(values) -> str:
    return ",".join(stiffness_text(v) for v in values)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "map",
        help="map which walls each law renders: stiffness × update rate (× damping), judged by the criteria",
        description="The renderable-stiffness map: every wall stiffness × virtual-environment rate "
        "(× wall damping) × seed for each controller, judged by the criteria; DIR/map.csv and one "
        "heatmap DIR/map_CONTROLLER.png per law.",
    )
    p.add_argument("scenario", help="a wall scenario: TOML file or shipped name (passive-haptic list)")
    p.add_argument(
        "--controllers",
        required=True,
        metavar="A,B",
        help="comma-separated controllers (any registered name)",
    )
    p.add_argument(
        "--stiffness",
        default=_numbers(smap.DEFAULT_STIFFNESS_N_PER_M),
        metavar="K1,K2,...",
        help="wall stiffness values in N/m, each > 0 (default %(default)s)",
    )
    p.add_argument(
        "--rates",
        default=_numbers(smap.DEFAULT_RATES_HZ),
        metavar="F1,F2,...",
        help="virtual-environment update rates in Hz, each dividing the control rate (default %(default)s)",
    )
    p.add_argument(
        "--damping",
        default=None,
        metavar="B1,B2,...",
        help="wall damping values in N·s/m, each ≥ 0: a third key, one heatmap panel per value "
        "(default: the scenario's damping, no third key)",
    )
    p.add_argument(
        "--seeds",
        default=DEFAULT_SEEDS,
        metavar="SPEC",
        help=f"seeds every cell runs: ranges and lists, e.g. 0-5 or 0,3 (default {DEFAULT_SEEDS})",
    )
    add_parallel_arguments(p)
    overrides.add_set_argument(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.set_defaults(func=main)


def figure_name(controller: str) -> str:
    """`map_CONTROLLER.png`, with characters a file name should not hold replaced by `_`."""
    return f"map_{re.sub(r'[^A-Za-z0-9_.+-]', '_', controller)}.png"


def _check_out(folder: pathlib.Path) -> None:
    """Fails before any run when DIR cannot hold the outputs (it is created only later)."""
    if folder.exists() and not folder.is_dir():
        raise ScenarioError(f"--out {folder}: is a file; expected a folder")
    parent = next((p for p in [folder, *folder.parents] if p.exists()), pathlib.Path("."))
    if not parent.is_dir():
        raise ScenarioError(f"--out {folder}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK):
        raise ScenarioError(f"--out {folder}: {parent} is not writable")


class TqdmProgress:
    """`sweep.run_sweep`'s progress callback as a tqdm bar on stderr; when stderr is not a
    terminal (a log, CI), the same tqdm line printed once per tenth of the runs instead."""

    def __init__(self, total: int, stream=None):
        from tqdm import tqdm

        self.stream = stream or sys.stderr
        self.total = total
        self.started = time.perf_counter()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_tenth = -1
        self._format = tqdm.format_meter
        self.bar = tqdm(total=total, unit="run", file=self.stream, dynamic_ncols=True) if self.tty else None

    def __call__(self, done: int, total: int, failed: int) -> None:
        if self.bar is not None:
            if failed:
                self.bar.set_postfix(failed=failed, refresh=False)
            self.bar.update(done - self.bar.n)
            return
        tenth = done * 10 // total if total else 10
        if tenth != self._last_tenth:
            self._last_tenth = tenth
            elapsed = time.perf_counter() - self.started
            line = self._format(done, total, elapsed, unit="run", ascii=True, ncols=80)
            print(line + (f", {failed} failed" if failed else ""), file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def main(args) -> int:
    controllers = parse_controllers(args.controllers)
    grid = smap.MapGrid(
        stiffness_N_per_m=smap.parse_values(args.stiffness, "--stiffness"),
        update_rate_hz=smap.parse_values(args.rates, "--rates"),
        damping_N_s_per_m=None
        if args.damping is None
        else smap.parse_values(args.damping, "--damping", inclusive=True),
        seeds=parse_seeds(args.seeds),
    )
    if args.workers is not None and args.workers < 1:
        raise ScenarioError(f"--workers must be ≥ 1, got {args.workers}")
    workers = args.workers or sweep.default_workers()
    out = pathlib.Path(args.out)
    _check_out(out)
    base = overrides.load(args.scenario, args.set)
    tasks = smap.build_tasks(base, grid, controllers)  # every cell validated before any run
    names = list(dict.fromkeys(t.controller for t in tasks))
    files = [figure_name(n) for n in names]
    clash = sorted({f for f in files if files.count(f) > 1})
    if clash:
        raise ScenarioError(f"--controllers: {', '.join(names)} would share the figure {clash[0]}")
    shape = " × ".join(str(len(v)) for v in grid.keys().values())
    axes = "k × f_VE × b × seeds" if grid.damping_N_s_per_m is not None else "k × f_VE × seeds"
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{workers} worker(s)"
    print(
        f"map of {base.name}: {len(names)} controller(s) × {shape} ({axes}) = {len(tasks)} runs on {where}",
        file=sys.stderr,
    )
    started = time.perf_counter()
    bar = TqdmProgress(len(tasks))
    interrupted = False
    try:
        rows = sweep.run_sweep(tasks, workers=workers, scheduler=args.scheduler, progress=bar)
    except KeyboardInterrupt as err:
        rows, interrupted = getattr(err, "rows", []), True
    finally:
        bar.close()
    elapsed = time.perf_counter() - started
    judged = smap.judged_rows(rows, tasks)
    out.mkdir(parents=True, exist_ok=True)
    smap.write_csv(out / "map.csv", judged, grid)
    written = [out / "map.csv"]
    for name in names:
        cells = _all_cells(smap.aggregate(judged, name), grid, name)
        written.append(_draw(cells, name, base.name, out))
        print(format_cells(cells, name))
    failed = [r for r in judged if r.get("error")]
    print(
        f"{len(judged)} runs in {elapsed:.1f} s, {len(failed)} failed: {', '.join(map(str, written))}",
        file=sys.stderr,
    )
    for row in failed[:10]:
        print(f"  run {row['run']} ({row['controller']}): {row['error']}", file=sys.stderr)
    if interrupted:
        print(f"interrupted: {len(judged)} of {len(tasks)} runs written", file=sys.stderr)
        return 130
    return 1 if failed else 0


def _all_cells(cells: list[smap.Cell], grid: smap.MapGrid, controller: str) -> list[smap.Cell]:
    """The law's cells with an empty one (0 seeds) wherever no run finished (after Ctrl-C)."""
    have = {(c.damping_N_s_per_m, c.stiffness_N_per_m, c.update_rate_hz) for c in cells}
    dampings = [None] if grid.damping_N_s_per_m is None else list(grid.damping_N_s_per_m)
    empty = [
        smap.Cell(controller, k, f, b, 0, 0)
        for b in dampings
        for k in grid.stiffness_N_per_m
        for f in grid.update_rate_hz
        if (b, k, f) not in have
    ]
    return cells + empty


def _draw(cells, controller: str, scenario_name: str, out: pathlib.Path) -> pathlib.Path:
    from passive_haptic.output.figures.compare import save_figure
    from passive_haptic.output.figures.stiffness_map import map_figure

    path = check_target(out / figure_name(controller), suffix=".png", option="--out")
    save_figure(map_figure(cells, controller, scenario_name), path)
    return path


def format_cells(cells: list[smap.Cell], controller: str) -> str:
    """The law's map as text: one block per damping value, rows = rates (high first), columns
    = stiffness; each cell `passed/seeds worst-criterion`."""
    ks = sorted({c.stiffness_N_per_m for c in cells})
    rates = sorted({c.update_rate_hz for c in cells}, reverse=True)
    dampings = sorted({c.damping_N_s_per_m for c in cells}, key=lambda b: -1.0 if b is None else b)
    by_key = {(c.damping_N_s_per_m, c.stiffness_N_per_m, c.update_rate_hz): c for c in cells}
    width = 16
    lines = []
    for b in dampings:
        title = f"{controller}" + ("" if b is None else f", wall damping {b:g} N·s/m")
        lines.append(f"{title}: seeds meeting all (worst criterion); rows f_VE [Hz], columns k [N/m]")
        lines.append(" " * 8 + "".join(f"{stiffness_text(k):>{width}}" for k in ks))
        for f in rates:
            texts = []
            for k in ks:
                c = by_key[(b, k, f)]
                text = "no runs" if not c.seeds else f"{c.passed}/{c.seeds}"
                if c.worst_criterion:
                    text += f" {c.worst_criterion}"
                texts.append(f"{text:>{width}}")
            lines.append(f"{f:>8g}" + "".join(texts))
    return "\n".join(lines)
