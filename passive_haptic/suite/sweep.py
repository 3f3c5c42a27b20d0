"""Parameter sweeps: a grid of scenario overrides times controllers, run in parallel.

    grid = parse_grid(["wall.update_rate_hz=20,50", "device.brake_response_time_s=0.01,0.02"])
    tasks = expand(scenario, grid, ["direct", "indirect"])   # 2 × 2 × 2 = 8 runs
    rows = run_sweep(tasks, workers=2)                         # or scheduler="tcp://host:8786"
    write_csv("sweep.csv", rows, list(grid))

Each run is independent and deterministic (a scenario's noise comes from its `seed`), so the
rows do not depend on the number of workers or on where the runs execute; only `wall_time_s`
does (and the provenance columns, `output.provenance`, when workers run other installs). Every combination is validated (`Scenario.with_overrides`) before anything runs: a bad
key or value is bad input (`ScenarioError`). A run that fails while it runs (e.g. a
`SimulationError`) records its error in the row's `error` column and the others go on.

Execution: `workers == 1` runs in this process; more workers use a
`concurrent.futures.ProcessPoolExecutor`; `scheduler` submits the runs to an existing Dask
distributed cluster (the optional extra `passive_haptic[dask]`; every Dask worker needs
`passive_haptic` installed, since tasks run `passive_haptic.suite.sweep.run_task` there). A controller
registered from Python with `register()` exists in forked worker processes (the Linux default)
but not in spawned ones or on Dask workers: install it as an entry point for those.

Cost: runs are independent, so a sweep's wall time is (runs × cost of one run) / workers, plus
the pool's start-up; `benchmarks/sweep_scaling.py` measures the throughput against 1 worker.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time
import tomllib
import uuid
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Sequence

from passive_haptic.errors import ScenarioError
from passive_haptic.analysis.metrics import EXTRA_METRICS, METRIC_NAMES, PER_BRAKE, flatten
from passive_haptic.output.files import atomic_path
from passive_haptic.output.progress import SweepProgress
from passive_haptic.output.provenance import FIELDS as PROVENANCE_FIELDS, provenance
from passive_haptic.config import Scenario

Progress = Callable[[int, int, int], None]  # (done, total, failed)
CONNECT_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class Task:
    """One run of a sweep.

    Attributes:
      index: position in the cartesian product (the CSV's `run` column).
      params: the grid values of this run, {dotted key: value}.
      controller: the controller name.
      scenario: the validated scenario with `params` applied.
    """

    index: int
    params: dict
    controller: str
    scenario: Scenario


def _split_values(text: str) -> list[str]:
    """Splits on commas outside brackets and quotes: `[0,1],[2,3]` → two values."""
    parts, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def parse_value(text: str) -> Any:
    """A grid value as TOML reads it (50 → int, 1e7 → float, true, [0.0, 0.2], "s"); a bare
    word that is not TOML (`rise_10_90`) is a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_grid(specs: Iterable[str]) -> dict[str, list]:
    """Parses `--grid KEY=V1,V2,...` options into {dotted key: [values]}, in the given order.

    Raises:
      ScenarioError: a spec without `=`, an empty key or value, or a key given twice.
    """
    grid: dict[str, list] = {}
    for spec in specs:
        key, sep, values = spec.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ScenarioError(f"--grid '{spec}': expected KEY=V1,V2,... (e.g. wall.update_rate_hz=20,50)")
        if key in grid:
            raise ScenarioError(f"--grid '{spec}': key '{key}' is given twice")
        texts = _split_values(values)
        if any(not t for t in texts):
            raise ScenarioError(f"--grid '{spec}': empty value in '{values}'")
        grid[key] = [parse_value(t) for t in texts]
    return grid


def expand(scenario: Scenario, grid: dict[str, list], controllers: Sequence[str] | None = None) -> list[Task]:
    """The cartesian product of the grid values times the controllers, every run validated.

    Args:
      scenario: the base scenario.
      grid: {dotted key: values} (`parse_grid`).
      controllers: controller names (default: the scenario's `[controller] kind`).

    Raises:
      ScenarioError: a key or value that does not make a valid scenario (the message names the
        combination), an unknown controller, or `controller.kind` both in the grid and given.
    """
    from passive_haptic.control.controllers import registry

    if controllers and "controller.kind" in grid:
        raise ScenarioError(
            "give the controllers either as --controllers or as --grid controller.kind=..., not both"
        )
    names: list[str | None] = list(controllers) if controllers else [None]
    for name in names:
        if name is not None:
            registry.require(name, "--controllers")  # a FILE.py:Class or module:Class resolves here
    keys = list(grid)
    tasks: list[Task] = []
    for values in itertools.product(*(grid[k] for k in keys)):
        params = dict(zip(keys, values))
        for name in names:
            overrides = dict(params)
            if name is not None:
                overrides["controller.kind"] = name
            try:
                point = scenario.with_overrides(overrides)
            except ScenarioError as err:
                shown = ", ".join(f"{k}={_text(v)}" for k, v in params.items())
                raise ScenarioError(f"sweep point ({shown}): {err}") from None
            tasks.append(Task(len(tasks), params, point.controller.kind, point))
    return tasks


def run_task(task: Task) -> dict:
    """Runs one task and returns its row; never raises for a failed run (see `error`)."""
    from passive_haptic.sim.runner import run_scenario

    row = {"run": task.index, **task.params, "controller": task.controller}
    try:
        result = run_scenario(task.scenario)
    except Exception as err:  # a failed run is data: record it, let the sweep go on
        row["error"] = f"{type(err).__name__}: {err}"
        return _with_provenance(row, task)
    if not result.completed:  # the runner caught Ctrl-C: stop the sweep, not just this run
        raise KeyboardInterrupt
    row.update(flatten(result.metrics))
    row["error"] = ""
    return _with_provenance(row, task)


def _with_provenance(row: dict, task: Task) -> dict:
    """`row` with the run's provenance fields (`output.provenance`) where the row has no such
    key yet (a `seed` grid value is the seed already); computed where the run ran."""
    return row | {k: v for k, v in provenance(task.scenario).items() if k not in row}


def _error_row(task: Task, err: BaseException) -> dict:
    row = {
        "run": task.index,
        **task.params,
        "controller": task.controller,
        "error": f"{type(err).__name__}: {err}",
    }
    return _with_provenance(row, task)


def run_sweep(
    tasks: Sequence[Task],
    workers: int = 1,
    scheduler: str | None = None,
    progress: Progress | None = None,
    connect_timeout_s: float = CONNECT_TIMEOUT_S,
) -> list[dict]:
    """Runs every task; returns the rows in task order.

    Args:
      tasks: from `expand`.
      workers: local worker processes (1: run in this process). Ignored with `scheduler`.
      scheduler: a Dask distributed scheduler address (e.g. "tcp://10.0.0.5:8786").
      progress: called with (done, total, failed) after each finished run.
      connect_timeout_s: how long to wait for the Dask scheduler.

    Returns:
      one row per task: `run`, the parameters, `controller`, the flattened metrics, `error`,
      and the run's provenance fields (`output.provenance.FIELDS`).
      Interrupted (KeyboardInterrupt): re-raised with `.rows` set to the rows finished so far.
    """
    rows: dict[int, dict] = {}
    total = len(tasks)

    def finished(row: dict) -> None:
        rows[row["run"]] = row
        if progress is not None:
            progress(len(rows), total, sum(1 for r in rows.values() if r["error"]))

    try:
        if scheduler:
            _run_dask(tasks, scheduler, finished, connect_timeout_s)
        elif workers <= 1 or total <= 1:
            for task in tasks:
                finished(run_task(task))
        else:
            _run_processes(tasks, workers, finished)
    except KeyboardInterrupt as err:
        setattr(err, "rows", [rows[i] for i in sorted(rows)])  # the rows so far ride on it
        raise
    return [rows[i] for i in sorted(rows)]


def _run_processes(tasks, workers, finished) -> None:
    pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)))
    futures = {pool.submit(run_task, task): task for task in tasks}
    recorded = set()
    try:
        for future in as_completed(futures):
            recorded.add(future)
            try:
                finished(future.result())
            except Exception as err:  # a worker died (BrokenProcessPool) or unpickling
                finished(_error_row(futures[future], err))
    except KeyboardInterrupt:
        # Only the parent may have been interrupted (kill -INT, a CI timeout): drop the runs
        # not started, let the running ones end, and keep every row that did finish.
        for future in futures:
            future.cancel()
        pool.shutdown(wait=True)
        for future in futures:
            if future in recorded or future.cancelled() or not future.done():
                continue
            if future.exception() is None:
                finished(future.result())
        raise
    finally:
        pool.shutdown(wait=True)


def _run_dask(tasks, scheduler, finished, timeout_s) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ScenarioError(
            "--scheduler needs Dask distributed: pip install 'passive_haptic[dask]'"
        ) from None
    try:
        client = Client(scheduler, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError, ValueError) as err:
        raise ScenarioError(f"--scheduler {scheduler}: cannot connect ({err})") from None
    try:
        tag = uuid.uuid4().hex[:8]
        futures = {
            client.submit(run_task, task, key=f"passive-haptic-{tag}-{task.index}", pure=False): task
            for task in tasks
        }
        try:
            for future in dask_completed(list(futures)):
                try:
                    finished(future.result())
                except Exception as err:  # e.g. the worker lacks passive_haptic
                    finished(_error_row(futures[future], err))
        except KeyboardInterrupt:
            client.cancel(list(futures))
            raise
    finally:
        client.close()


def metric_columns(rows: Sequence[dict]) -> list[str]:
    """The metric columns, in SPEC order, then any extra ones the rows hold."""
    ordered = []
    for name in METRIC_NAMES + EXTRA_METRICS:
        ordered += [f"{name}_brake{i}" for i in (1, 2)] if name in PER_BRAKE else [name]
    present = set().union(*(r.keys() for r in rows)) if rows else set()
    extra = sorted(present - set(ordered) - {"run", "controller", "error", *PROVENANCE_FIELDS})
    return [c for c in ordered if c in present or not rows] + extra


def _text(value) -> str:
    if isinstance(value, (list, tuple)):
        return json.dumps(list(value))
    if isinstance(value, dict):  # the overrides column
        return json.dumps(value, default=str)
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return str(value)  # floats: repr, so they read back exactly


def write_csv(path, rows: Sequence[dict], param_keys: Sequence[str]) -> None:
    """Writes the rows atomically: `run`, the parameters, `controller`, metrics, the provenance
    fields (`output.provenance.FIELDS`, `seed` only when it is no parameter; `overrides` as a
    JSON object, `git_commit` empty outside a checkout), `error`."""
    params = list(param_keys)
    metric_cols = [c for c in metric_columns(rows) if c not in params]
    origin = [c for c in PROVENANCE_FIELDS if c not in params]
    header = ["run", *params, "controller", *metric_cols, *origin, "error"]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            for row in rows:
                writer.writerow([_text(row.get(col)) for col in header])


def plot_summary(path, rows: Sequence[dict], param_keys: Sequence[str], scenario_name: str = "") -> None:
    """Writes the sweep figure (`passive_haptic.output.figures.sweep`) as a PNG, atomically."""
    from passive_haptic.output.figures.compare import save_figure
    from passive_haptic.output.figures.sweep import sweep_figure

    save_figure(sweep_figure(rows, param_keys, scenario_name), path)


def default_workers() -> int:
    """The CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


__all__ = [
    "Task",
    "default_workers",
    "expand",
    "metric_columns",
    "parse_grid",
    "parse_value",
    "plot_summary",
    "run_sweep",
    "run_task",
    "write_csv",
]


def run_with_progress(tasks, workers: int, scheduler: str | None) -> tuple[list[dict], bool, float]:
    """`run_sweep` with a progress bar on stderr; Ctrl-C keeps the rows that finished.

    Returns:
      (rows, interrupted, elapsed wall time in s).
    """
    started = time.perf_counter()
    interrupted = False
    bar = SweepProgress()
    try:
        rows = run_sweep(tasks, workers=workers, scheduler=scheduler, progress=bar)
    except KeyboardInterrupt as err:
        rows, interrupted = getattr(err, "rows", []), True
    finally:
        bar.close()  # an interrupted bar ends its line before the summary
    return rows, interrupted, time.perf_counter() - started
