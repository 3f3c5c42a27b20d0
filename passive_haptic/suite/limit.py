"""The limit on the board: each law's criteria margins beside the `oracle`'s, per task.

The `oracle` (privileged reference, not a deployable law: `passive_haptic.sim.oracle`) knows the
true state, the operator's model and the wall and searches the brake commands; what it reaches
on a task bounds what the laws written so far leave on the table. `passive-haptic suite
--controllers oracle,...` runs it like a law; the board puts it on the top row, and this module
sets every law's result beside it:

* `limit_table(rows, scenarios)`: per task and per bound of the criteria
  (`criteria.margins`: "smooth: chatter ≤ v/10 [mm/s]" etc.), the oracle's margin (mean over
  its seeds; ≥ 0 met) and each law's margin minus the oracle's, in the bound's unit (negative:
  the law is that much further from the bound than the oracle; positive: nearer, or better).
* `format_limit(table)`: that table as text, one block per task.
* `limit_figure(rows, scenarios)`: per task, the laws' surface error and chatter (means over
  seeds) against the oracle's.

Pure data and a figure: no simulation, no files.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import math
from dataclasses import dataclass
from typing import Iterable, Mapping

from passive_haptic.analysis import criteria

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

REFERENCE = "oracle"


@dataclass
class TaskLimit:
    """One task's margins beside the reference's.

    Attributes:
      task: the task name.
      reference: the reference controller (`oracle`).
      bounds: the bounds, in `criteria.margins` order ("criterion: bound [unit]").
      reference_margin: {bound: the reference's mean margin over its seeds}.
      difference: {controller: {bound: its mean margin − the reference's}}.
      met: {controller (reference included): {criterion: share of its seeds meeting it}}.
    """

    task: str
    reference: str
    bounds: list[str]
    reference_margin: dict[str, float]
    difference: dict[str, dict[str, float]]
    met: dict[str, dict[str, float]]


def _mean(values: list[float]) -> float:
    """The mean, NaN-free values only (−inf stays −inf: a bound missed outright)."""
    finite = [v for v in values if not math.isnan(v)]
    return sum(finite) / len(finite) if finite else math.nan


def limit_table(
    rows: Iterable[Mapping], scenarios: Mapping[str, Scenario], reference: str = REFERENCE
) -> list[TaskLimit]:
    """Per task with a `reference` run, every controller's margins beside the reference's.

    Args:
      rows: suite rows (`task`, `seed`, `controller`, flattened metrics, `error`).
      scenarios: {task: its Scenario}.
      reference: the reference controller.

    Returns:
      one `TaskLimit` per task the reference ran on, in the order tasks first appear. A failed
      run (non-empty `error`) enters with every margin −inf.
    """
    margins: dict[str, dict[str, list[dict[str, float]]]] = {}
    verdicts: dict[str, dict[str, list[dict[str, bool]]]] = {}
    for row in rows:
        task, name = str(row.get("task")), str(row.get("controller"))
        scenario = scenarios[task]
        m = criteria.margins(row, scenario, name)
        failed = bool(row.get("error"))
        if failed:
            m = {k: -math.inf for k in m}
        margins.setdefault(task, {}).setdefault(name, []).append(m)
        verdicts.setdefault(task, {}).setdefault(name, []).append(
            criteria.judge_metrics(row, scenario, name, failed=failed)
        )
    out = []
    for task, by_controller in margins.items():
        if reference not in by_controller:
            continue
        bounds = list(dict.fromkeys(k for runs in by_controller.values() for m in runs for k in m))
        mean = {
            name: {b: _mean([m.get(b, math.nan) for m in runs]) for b in bounds}
            for name, runs in by_controller.items()
        }
        ref = mean[reference]
        out.append(
            TaskLimit(
                task=task,
                reference=reference,
                bounds=bounds,
                reference_margin=ref,
                difference={
                    name: {b: _difference(values[b], ref[b]) for b in bounds}
                    for name, values in mean.items()
                    if name != reference
                },
                met={
                    name: {c: sum(v[c] for v in runs) / len(runs) for c in criteria.KEYS}
                    for name, runs in verdicts[task].items()
                },
            )
        )
    return out


def _difference(value: float, reference: float) -> float:
    if math.isinf(value) and math.isinf(reference) and value == reference:
        return 0.0
    return value - reference


def format_limit(table: list[TaskLimit]) -> str:
    """The limit table as text: per task, one line per bound, the reference's margin and each
    law's difference from it (in the bound's unit), then the share of seeds meeting `all`."""
    if not table:
        return ""
    lines = [
        f"the limit: margins of the {table[0].reference} (privileged reference, not a deployable law) "
        "and each law's margin minus the oracle's, in the bound's unit (mean over seeds; margin ≥ 0 "
        "meets the bound; a negative difference is how much further the law is from the bound)"
    ]
    for t in table:
        laws = list(t.difference)
        width = max(len(b) for b in t.bounds) + 2
        cols = [t.reference, *laws]
        colw = max(9, *(len(c) + 1 for c in cols))
        lines += ["", f"{t.task}", f"  {'bound':<{width}}" + "".join(f"{c:>{colw}}" for c in cols)]
        for b in t.bounds:
            cells = [_fmt(t.reference_margin[b], signed=False)] + [_fmt(t.difference[n][b]) for n in laws]
            lines.append(f"  {b:<{width}}" + "".join(f"{c:>{colw}}" for c in cells))
        met = [f"{100 * t.met[c][criteria.ALL]:.0f}%" for c in cols]
        lines.append(f"  {'seeds meeting all':<{width}}" + "".join(f"{c:>{colw}}" for c in met))
    return "\n".join(lines)


def _fmt(value: float, signed: bool = True) -> str:
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "-inf" if value < 0 else "+inf"
    return f"{value:+.3g}" if signed else f"{value:.3g}"


def limit_figure(rows: Iterable[Mapping], scenarios: Mapping[str, Scenario], reference: str = REFERENCE):
    """Per task (one panel each), every controller's surface error (`surface_error_rms_m`, mm)
    and chatter (`chatter_rms_m_per_s`, mm/s), means over its successful seeds, with the
    reference as a star and each criterion's bound as dashed lines (the surface tolerance s,
    the chatter bound v/10). No pyplot state is touched.

    Returns:
      a matplotlib Figure.
    """
    from matplotlib.figure import Figure

    points: dict[str, dict[str, list[tuple[float, float]]]] = {}
    for row in rows:
        if row.get("error"):
            continue
        task = str(row.get("task"))
        e = criteria.number(row, "surface_error_rms_m") * 1e3
        c = criteria.number(row, "chatter_rms_m_per_s") * 1e3
        points.setdefault(task, {}).setdefault(str(row.get("controller")), []).append((e, c))
    tasks = sorted(points)
    ncols = min(3, max(1, len(tasks)))
    nrows = max(1, math.ceil(len(tasks) / ncols))
    fig = Figure(figsize=(max(5.5, 4.2 * ncols), 3.6 * nrows + 0.4))
    names = sorted({n for t in points.values() for n in t} - {reference})
    colors = {n: f"C{i % 10}" for i, n in enumerate(names)}
    for i, task in enumerate(tasks):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        th = criteria.thresholds(scenarios[task]) if task in scenarios else None
        for name, pts in points[task].items():
            e = _mean([p[0] for p in pts])
            c = _mean([p[1] for p in pts])
            if not (math.isfinite(e) and math.isfinite(c)):
                continue
            if name == reference:
                ax.plot(e, c, marker="*", ms=14, color="k", ls="none", label=f"{name} (privileged)")
            else:
                ax.plot(e, c, marker="o", color=colors[name], ls="none", label=name)
        if th is not None:
            ax.axvline(th["surface_m"] * 1e3, color="0.5", ls="--", lw=0.8)
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_title(task, fontsize="medium")
        ax.set_xlabel("surface error rms (mm)")
        ax.set_ylabel("chatter rms (mm/s)")
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize="x-small")
    fig.suptitle("the limit: the laws against the oracle (star, privileged)", fontsize="medium")
    fig.tight_layout()
    return fig


__all__ = ["REFERENCE", "TaskLimit", "format_limit", "limit_figure", "limit_table"]
