"""The suite leaderboard: the criteria that rank brake laws across tasks, in one place.

Each suite run is a row (`passive-haptic suite` writes them): `task`, `seed`, `controller`, the
flattened metrics, `error`. A run is judged against the run of the same task and seed with no
control (`none`, the reference) and against the task's `[expect]` bounds:

- *smooth*: ``contact_count ≤ SMOOTH_MAX_CONTACTS`` (2): at most two wall entries.
- *passive*: ``passivity_min_J ≥ 0``: the energy the device has absorbed never goes negative.
- *bounded*: both penetrations within the task's bounds. If the task's `[expect]` (the common
  table merged with the controller's own, as `passive-haptic check` merges them) gives
  ``max_penetration_m.max`` and/or ``steady_penetration_m.max``, those bounds apply:
  ``p_max ≤ B_max`` and ``p_steady ≤ B_steady``. A penetration without a bound of its own uses the
  reference: ``p_steady ≤ p_max,none`` and ``p_max ≤ 1.1 · p_max,none + 0.1 mm``. A law that lets the
  hand sink through the wall is not following it.
- *free*: ``d ≥ 0.9 · d_none`` with d = `tangential_distance_m`: the handle covers at least 90 % of
  the distance along the surface that the uncontrolled device covers (no jam).

A failed run (non-empty `error`) meets no criterion. A criterion that needs the reference is
failed when the reference run is missing or failed (the run cannot be shown to meet it).

The board has one row per controller: the share of its runs meeting each criterion, the mean of
`mean_tangential_hand_force_N` over its successful runs, and for each criterion the tasks where
at least one run fails it. Pure data: no simulation, no files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

REFERENCE = "none"
CRITERIA = ("smooth", "passive", "bounded", "free")
SMOOTH_MAX_CONTACTS = 2
PASSIVE_MIN_J = 0.0
REFERENCE_MAX_FACTOR = 1.1
REFERENCE_MAX_MARGIN_M = 1e-4
FREE_FRACTION = 0.9


@dataclass
class BoardRow:
    """One controller on the board.

    Attributes:
      controller: its name.
      runs: runs judged (failed runs included).
      shares: {criterion: fraction of the runs that meet it}, in [0, 1].
      mean_tangential_hand_force_N: mean over successful runs (nan when none succeeded).
      failing_tasks: {criterion: sorted tasks with at least one run failing it}.
    """

    controller: str
    runs: int
    shares: dict[str, float]
    mean_tangential_hand_force_N: float
    failing_tasks: dict[str, list[str]] = field(default_factory=dict)


def _num(row: Mapping | None, key: str) -> float:
    if row is None:
        return math.nan
    value = row.get(key)
    if value is None or value == "":
        return math.nan
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _ok(row: Mapping | None) -> bool:
    return row is not None and not row.get("error")


def _bound(expect: Mapping | None, controller: str, metric: str) -> float | None:
    if not expect:
        return None
    merged = dict(expect.get("*", {})) | dict(expect.get(controller, {}))
    limit = merged.get(metric, {}).get("max")
    return None if limit is None else float(limit)


def judge(row: Mapping, reference: Mapping | None, expect: Mapping | None = None) -> dict[str, bool]:
    """The four criteria for one run.

    Args:
      row: the run (metrics flattened, `controller`, `error`).
      reference: the `none` run of the same task and seed (or None when missing).
      expect: the task's `Scenario.expect` ({"*": {...}, controller: {...}}), or None.

    Returns:
      {criterion: met}. NaN comparisons are False (a missing metric meets nothing).
    """
    if not _ok(row):
        return {c: False for c in CRITERIA}
    ref_ok = _ok(reference)
    controller = str(row.get("controller", ""))
    p_max, p_steady = _num(row, "max_penetration_m"), _num(row, "steady_penetration_m")
    ref_max = _num(reference, "max_penetration_m") if ref_ok else math.nan
    max_bound = _bound(expect, controller, "max_penetration_m")
    steady_bound = _bound(expect, controller, "steady_penetration_m")
    # Both the task's own bounds (its CI guard) and the reference rule must hold: a law that
    # lets the hand sink deeper than no control on the same task and seed is not following.
    reference_max = REFERENCE_MAX_FACTOR * ref_max + REFERENCE_MAX_MARGIN_M
    max_bound = reference_max if max_bound is None else min(max_bound, reference_max)
    steady_bound = ref_max if steady_bound is None else min(steady_bound, ref_max)
    ref_distance = _num(reference, "tangential_distance_m") if ref_ok else math.nan
    return {
        "smooth": _num(row, "contact_count") <= SMOOTH_MAX_CONTACTS,
        "passive": _num(row, "passivity_min_J") >= PASSIVE_MIN_J,
        "bounded": p_max <= max_bound and p_steady <= steady_bound,
        # With no forward travel under no control there is no distance to keep up with.
        "free": (
            _num(row, "tangential_distance_m") >= FREE_FRACTION * ref_distance
            if not ref_distance <= 0.0
            else True
        ),
    }


def leaderboard(rows: Iterable[Mapping], expects: Mapping[str, Mapping] | None = None) -> list[BoardRow]:
    """One `BoardRow` per controller, in the order controllers first appear in `rows`.

    Args:
      rows: suite rows with `task`, `seed`, `controller`, metrics and `error`; `none` rows are
        the references (and are ranked too, when present).
      expects: {task: that task's `Scenario.expect`}; a task not in it has no bounds of its own.

    Returns:
      the board rows.
    """
    rows = list(rows)
    expects = expects or {}
    references = {(r.get("task"), str(r.get("seed"))): r for r in rows if r.get("controller") == REFERENCE}
    order: list[str] = []
    judged: dict[str, list[tuple[Mapping, dict[str, bool]]]] = {}
    for row in rows:
        name = str(row.get("controller"))
        if name not in judged:
            order.append(name)
            judged[name] = []
        ref = references.get((row.get("task"), str(row.get("seed"))))
        judged[name].append((row, judge(row, ref, expects.get(str(row.get("task"))))))
    board = []
    for name in order:
        entries = judged[name]
        n = len(entries)
        forces = [_num(r, "mean_tangential_hand_force_N") for r, _ in entries if _ok(r)]
        forces = [f for f in forces if not math.isnan(f)]
        board.append(
            BoardRow(
                controller=name,
                runs=n,
                shares={c: sum(v[c] for _, v in entries) / n for c in CRITERIA},
                mean_tangential_hand_force_N=sum(forces) / len(forces) if forces else math.nan,
                failing_tasks={
                    c: sorted({str(r.get("task")) for r, v in entries if not v[c]}) for c in CRITERIA
                },
            )
        )
    return board


def format_board(board: Sequence[BoardRow]) -> str:
    """The board as a plain-text table (shares in %), then, per controller, the tasks it fails
    under each criterion (one line per criterion, so the table stays narrow)."""
    width = max([len("controller"), *(len(r.controller) for r in board)]) + 2
    head = (
        f"{'controller':<{width}}{'runs':>5}" + "".join(f"{c:>9}" for c in CRITERIA) + f"{'F_t mean N':>12}"
    )
    lines = [head]
    for row in board:
        lines.append(
            f"{row.controller:<{width}}{row.runs:>5}"
            + "".join(f"{100 * row.shares[c]:>8.0f}%" for c in CRITERIA)
            + f"{row.mean_tangential_hand_force_N:>12.3f}"
        )
    failing = [(row.controller, c, tasks) for row in board for c, tasks in row.failing_tasks.items() if tasks]
    if failing:
        lines += ["", "tasks failed (in any seed):"]
        lines += [f"  {name:<{width}}{c:<9}{', '.join(tasks)}" for name, c, tasks in failing]
    return "\n".join(lines)


__all__ = ["BoardRow", "CRITERIA", "REFERENCE", "format_board", "judge", "leaderboard"]
