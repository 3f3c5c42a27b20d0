"""The suite leaderboard: every run judged by the criteria (`passive_haptic.judge`,
`analysis/criteria.py`), one row per controller.

Each suite run is a row (`passive-haptic suite` writes them): `task`, `seed`, `controller`, the
flattened metrics, `error`. A run is judged on its own, from its task's operator and `[expect]`:
no run refers to another (the board before the third round judged against the `none` run of the
same task and seed, which jams on some tasks). A failed run (non-empty `error`) meets no
criterion.

The board has one row per controller: the share of its runs meeting each criterion and all of
them, the mean drag (`mean_tangential_hand_force_N`) over its successful runs, and for each
criterion the tasks where at least one run fails it. The privileged reference (`oracle`), when
the rows hold it, is the top row, marked `*` (`studies/limit.py` sets the laws beside it). Pure
data: no simulation, no files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

from passive_haptic.analysis import criteria

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

CRITERIA = criteria.KEYS  # smooth, passive, on_surface, free, all
# Privileged references (`oracle`): the top row when run, marked, never a law (SPEC §9).
PRIVILEGED = ("oracle",)
PRIVILEGED_NOTE = (
    "* privileged reference, not a deployable law (knows the true state, the operator and the wall)"
)


@dataclass
class BoardRow:
    """One controller on the board.

    Attributes:
      controller: its name.
      runs: runs judged (failed runs included).
      shares: {criterion: fraction of the runs that meet it}, in [0, 1] (`all` included).
      mean_tangential_hand_force_N: mean drag over successful runs (nan when none succeeded).
      failing_tasks: {criterion: sorted tasks with at least one run failing it}.
      per_task: {task: fraction of its runs meeting all criteria}.
    """

    controller: str
    runs: int
    shares: dict[str, float]
    mean_tangential_hand_force_N: float
    failing_tasks: dict[str, list[str]] = field(default_factory=dict)
    per_task: dict[str, float] = field(default_factory=dict)


def _num(row: Mapping | None, key: str) -> float:
    return math.nan if row is None else criteria.number(row, key)


def _ok(row: Mapping | None) -> bool:
    return row is not None and not row.get("error")


def judge_row(row: Mapping, scenario: Scenario) -> dict[str, bool]:
    """The criteria of one suite row (`criteria.judge_metrics` on its flattened metrics)."""
    return criteria.judge_metrics(row, scenario, str(row.get("controller", "")), failed=not _ok(row))


def leaderboard(rows: Iterable[Mapping], scenarios: Mapping[str, Scenario]) -> list[BoardRow]:
    """One `BoardRow` per controller, in the order controllers first appear in `rows`.

    Args:
      rows: suite rows with `task`, `seed`, `controller`, metrics and `error`.
      scenarios: {task: its Scenario} (thresholds and `[expect]` come from it).

    Returns:
      the board rows.

    Raises:
      KeyError: a row's task has no scenario.
    """
    order: list[str] = []
    judged: dict[str, list[tuple[Mapping, dict[str, bool]]]] = {}
    for row in rows:
        name = str(row.get("controller"))
        if name not in judged:
            order.append(name)
            judged[name] = []
        judged[name].append((row, judge_row(row, scenarios[str(row.get("task"))])))
    board = []
    order.sort(key=lambda name: name not in PRIVILEGED)  # the privileged reference on top
    for name in order:
        entries = judged[name]
        n = len(entries)
        forces = [_num(r, "mean_tangential_hand_force_N") for r, _ in entries if _ok(r)]
        forces = [f for f in forces if not math.isnan(f)]
        tasks: dict[str, list[bool]] = {}
        for r, v in entries:
            tasks.setdefault(str(r.get("task")), []).append(v[criteria.ALL])
        board.append(
            BoardRow(
                controller=name,
                runs=n,
                shares={c: sum(v[c] for _, v in entries) / n for c in CRITERIA},
                mean_tangential_hand_force_N=sum(forces) / len(forces) if forces else math.nan,
                failing_tasks={
                    c: sorted({str(r.get("task")) for r, v in entries if not v[c]})
                    for c in CRITERIA
                    if c != criteria.ALL
                },
                per_task={t: sum(v) / len(v) for t, v in tasks.items()},
            )
        )
    return board


def format_board(board: Sequence[BoardRow]) -> str:
    """The board as a plain-text table (shares in %), then, per controller, the tasks it fails
    under each criterion (one line per criterion, so the table stays narrow)."""
    width = max([len("controller"), *(len(r.controller) + 1 for r in board)]) + 2
    head = (
        f"{'controller':<{width}}{'runs':>5}"
        + "".join(f"{c:>{max(9, len(c) + 1)}}" for c in CRITERIA)
        + f"{'drag N':>9}"
    )
    lines = [head]
    for row in board:
        label = row.controller + ("*" if row.controller in PRIVILEGED else "")
        lines.append(
            f"{label:<{width}}{row.runs:>5}"
            + "".join(f"{100 * row.shares[c]:>{max(9, len(c) + 1) - 1}.0f}%" for c in CRITERIA)
            + f"{row.mean_tangential_hand_force_N:>9.3f}"
        )
    if any(row.controller in PRIVILEGED for row in board):
        lines.append(PRIVILEGED_NOTE)
    failing = [(row.controller, c, tasks) for row in board for c, tasks in row.failing_tasks.items() if tasks]
    if failing:
        lines += ["", "tasks failed (in any seed):"]
        lines += [f"  {name:<{width}}{c:<11}{', '.join(tasks)}" for name, c, tasks in failing]
    return "\n".join(lines)


__all__ = ["BoardRow", "CRITERIA", "format_board", "judge_row", "leaderboard"]
