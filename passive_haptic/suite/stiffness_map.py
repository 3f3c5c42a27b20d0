r"""The renderable-stiffness map: which walls a brake law renders well, cell by cell.

A map is a grid of wall stiffness k (log steps) × virtual-environment update rate f_VE,
optionally × wall damping b as a third key, run for each controller over several seeds. Haptics
characterises an impedance display by the range of environments it renders well (Colgate and
Brown's Z-width); for a brake-only display the limits come from force approximation, stick and
lag, so every run here is judged by the product's criteria (`analysis/criteria.py`, the function
`passive_haptic.judge` uses), not by a stability test.

    grid = MapGrid(stiffness_N_per_m=[1e3, 1e5], update_rate_hz=[20, 1000], seeds=[0, 1])
    tasks = build_tasks(scenario, grid, ["direct"])     # 2 × 2 × 2 seeds = 8 runs
    rows = judged_rows(sweep.run_sweep(tasks, workers=2), tasks)
    cells = aggregate(rows, "direct")                    # one `Cell` per (k, f_VE[, b])

The runs go through the sweep machinery (`suite.sweep`: one process, a local process pool,
or a Dask cluster); a cell's scenario is the map's scenario with `wall.stiffness_N_per_m`,
`wall.update_rate_hz` (and `wall.damping_N_s_per_m`) and `seed` overridden, which the rows'
`overrides` provenance column records.

How a cell is judged. Each run meets or misses each criterion (`criteria.judge_metrics`). For a
missed bound with margin m < 0 (`criteria.margins`, in the bound's unit) the *relative miss* is

    r = −m / B

with B the bound's default threshold in the same unit (`criteria.thresholds`: 2 contacts, v/10
for chatter, 0.2 stall, F·s for the displayed energy, s for the three surface errors, 0.8
travel, F/2 drag); a bound whose metric is missing (NaN), or a run that never reached the
surface, has r = ∞. A cell's colour is the share of its seeds meeting `all`. Its *worst
criterion* is the one missed by the most seeds; a tie goes to the larger relative miss over
those seeds; within it the *worst bound* is chosen by the same rule. A run that never reached
the surface has no contact, so its contact metrics (chatter, stall, ...) are undefined: for the
ranking only the cause counts then (`on_surface: reached the surface`, with its finite misses
such as the displayed energy), not the undefined consequences. A run that failed (its row has
an `error`) counts under the pseudo-criterion `error` instead (r = ∞), so a cell whose runs
crash says so rather than naming a criterion.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

from passive_haptic.analysis import criteria
from passive_haptic.errors import ScenarioError
from passive_haptic.output.figures.stiffness_map import short_bound
from passive_haptic.config import Scenario
from passive_haptic.suite import sweep

STIFFNESS_KEY = "wall.stiffness_N_per_m"
RATE_KEY = "wall.update_rate_hz"
DAMPING_KEY = "wall.damping_N_s_per_m"
SEED_KEY = "seed"
CONTROLLER_KEY = "controller.kind"
MAP_KEYS = (STIFFNESS_KEY, RATE_KEY, DAMPING_KEY, SEED_KEY, CONTROLLER_KEY)

# Defaults: k from 1e3 to 1e7 N/m in decades; f_VE from 20 Hz to the 1 kHz control rate (each
# rate must divide the control rate: 20 and 50 Hz are the paper's, 200 Hz between, 1000 Hz the
# loop itself, no hold).
DEFAULT_STIFFNESS_N_PER_M = (1e3, 1e4, 1e5, 1e6, 1e7)
DEFAULT_RATES_HZ = (20.0, 50.0, 200.0, 1000.0)
ERROR = "error"  # the pseudo-criterion of a run that failed
NOT_REACHED = "on_surface: reached the surface"  # the `criteria.margins` label
VERDICT_COLUMNS = (*criteria.KEYS, "worst_criterion", "worst_bound", "missed_bounds")

# Which default threshold (criteria.thresholds key, and the factor to the margin's unit) scales
# each bound's margin, by the bound's short name (`short_bound`).
_SCALES = {
    "contacts": ("max_entries", 1.0),
    "chatter": ("chatter_m_per_s", 1e3),
    "stall": ("max_stall_fraction", 1.0),
    "W_disp min": ("passive_J", 1e3),
    "reached the surface": ("surface_m", 1e3),
    "in": ("surface_m", 1e3),
    "out": ("surface_m", 1e3),
    "first contact": ("surface_m", 1e3),
    "travel": ("min_travel_fraction", 1.0),
    "drag": ("drag_N", 1.0),
}


@dataclass(frozen=True)
class MapGrid:
    """The cells and seeds of a map.

    Attributes:
      stiffness_N_per_m: wall stiffness values k (each > 0).
      update_rate_hz: virtual-environment update rates f_VE (each > 0, dividing the control rate).
      damping_N_s_per_m: wall damping values b (each ≥ 0), or None to keep the scenario's (no
        third key).
      seeds: the seeds every cell runs.
    """

    stiffness_N_per_m: Sequence[float] = DEFAULT_STIFFNESS_N_PER_M
    update_rate_hz: Sequence[float] = DEFAULT_RATES_HZ
    damping_N_s_per_m: Sequence[float] | None = None
    seeds: Sequence[int] = (0,)

    def keys(self) -> dict[str, list]:
        """{dotted scenario key: values} in the order the sweep expands them (seed innermost)."""
        grid: dict[str, list] = {
            STIFFNESS_KEY: list(self.stiffness_N_per_m),
            RATE_KEY: list(self.update_rate_hz),
        }
        if self.damping_N_s_per_m is not None:
            grid[DAMPING_KEY] = list(self.damping_N_s_per_m)
        grid[SEED_KEY] = list(self.seeds)
        return grid

    def cell_keys(self) -> list[str]:
        """The keys that make a cell (the grid keys but the seed)."""
        return [k for k in self.keys() if k != SEED_KEY]


@dataclass(frozen=True)
class Cell:
    """One controller's verdict on one cell of the map, over its seeds.

    Attributes:
      controller: the controller's name.
      stiffness_N_per_m, update_rate_hz: the cell.
      damping_N_s_per_m: the cell's damping, None when the map has no damping key.
      seeds: runs in the cell (failed runs included).
      passed: runs meeting `all`.
      missed: {criterion or `error`: runs missing it}, only those missed at least once.
      worst_criterion: the criterion (or `error`) that limits the cell ("" when every run passes).
      worst_bound: the bound of that criterion that limits it (its label in `criteria.margins`;
        "" for `error` or when every run passes).
    """

    controller: str
    stiffness_N_per_m: float
    update_rate_hz: float
    damping_N_s_per_m: float | None
    seeds: int
    passed: int
    missed: dict[str, int] = field(default_factory=dict)
    worst_criterion: str = ""
    worst_bound: str = ""

    @property
    def share(self) -> float:
        """The share of the cell's runs meeting `all` (NaN for an empty cell)."""
        return self.passed / self.seeds if self.seeds else math.nan


def parse_values(text: str, option: str, minimum: float = 0.0, inclusive: bool = False) -> list[float]:
    """A comma-separated list of numbers (`1e3,1e5,1e7`), order kept, repeats dropped.

    Args:
      text: the option's value.
      option: the option's name, for messages.
      minimum: every value must be above it (or equal, with `inclusive`).
      inclusive: allow `minimum` itself.

    Raises:
      ScenarioError: an empty item, an item that is no finite number, or one out of range.
    """
    values: list[float] = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            raise ScenarioError(f"{option} '{text}': empty value; expected numbers like 1e3,1e5,1e7")
        try:
            value = float(item)
        except ValueError:
            raise ScenarioError(f"{option} '{text}': '{item}' is not a number") from None
        if not math.isfinite(value):
            raise ScenarioError(f"{option} '{text}': '{item}' is not a finite number")
        if value < minimum or (value == minimum and not inclusive):
            relation = "≥" if inclusive else ">"
            raise ScenarioError(f"{option} '{text}': {item} must be {relation} {minimum:g}")
        if value not in values:
            values.append(value)
    return values


def check_wall_scenario(scenario: Scenario) -> None:
    """Raises ScenarioError unless the scenario has a wall whose keys the map varies."""
    wall = scenario.document.get("wall")
    if not isinstance(wall, dict) or scenario.wall is None:
        raise ScenarioError(
            f"{scenario.source}: not a wall scenario (no [wall] table); the map varies "
            f"{STIFFNESS_KEY} and {RATE_KEY}"
        )


def build_tasks(scenario: Scenario, grid: MapGrid, controllers: Sequence[str]) -> list[sweep.Task]:
    """Every cell × seed × controller as a validated sweep task.

    Args:
      scenario: the map's scenario (any `--set` already applied, none of the map's own keys).
      grid: the cells and seeds.
      controllers: controller names (at least one; any registered name).

    Raises:
      ScenarioError: not a wall scenario, no controller, an unknown controller, a map key
        already overridden (set it through the grid instead), or a cell that makes no valid
        scenario (e.g. a rate that does not divide the control rate; the message names the cell).
    """
    check_wall_scenario(scenario)
    if not controllers:
        raise ScenarioError("--controllers: give at least one controller")
    taken = [key for key, _ in scenario.overrides if key in MAP_KEYS]
    if taken:
        raise ScenarioError(
            f"{', '.join(taken)}: set by the map itself (--stiffness, --rates, --damping, --seeds, "
            "--controllers), not by --set"
        )
    try:
        return sweep.expand(scenario, grid.keys(), controllers)
    except ScenarioError as err:  # the sweep names the point; here it is a cell of the map
        raise ScenarioError(str(err).replace("sweep point", "map cell", 1)) from None


def relative_misses(metrics: Mapping[str, Any], scenario: Scenario, controller: str) -> dict[str, float]:
    """{bound label: relative miss r} of every bound the run misses (module docstring)."""
    th = criteria.thresholds(scenario, criteria.reference_speed(metrics, scenario))
    out: dict[str, float] = {}
    for label, margin in criteria.margins(metrics, scenario, controller).items():
        if not criteria.missed(margin):
            continue
        key, factor = _SCALES[short_bound(label)]
        scale = th[key] * factor
        out[label] = -margin / scale if math.isfinite(margin) and scale > 0 else math.inf
    return out


def judge_row(row: Mapping[str, Any], scenario: Scenario) -> dict[str, Any]:
    """The verdict columns of one run's row (`VERDICT_COLUMNS`).

    Args:
      row: a sweep row (`controller`, flattened metrics, `error`).
      scenario: the scenario the row ran (its cell's).

    Returns:
      the five criteria (bool), `worst_criterion` and `worst_bound` of this run alone ("" when
      it meets `all`; `error` for a failed run), `missed_bounds` {bound label: relative miss}.
    """
    controller = str(row.get("controller", ""))
    failed = bool(row.get("error"))
    verdict: dict[str, Any] = dict(criteria.judge_metrics(row, scenario, controller, failed=failed))
    misses = {} if failed else relative_misses(row, scenario, controller)
    verdict["missed_bounds"] = misses
    worst, bound = _worst([(failed, misses)])
    verdict["worst_criterion"], verdict["worst_bound"] = worst, bound
    return verdict


def judged_rows(rows: Iterable[Mapping[str, Any]], tasks: Sequence[sweep.Task]) -> list[dict]:
    """The sweep rows with their verdict columns, each judged with its own task's scenario."""
    by_run = {task.index: task for task in tasks}
    return [dict(row) | judge_row(row, by_run[int(row["run"])].scenario) for row in rows]


def _flag(value: Any) -> bool:
    """A verdict as read from a row: a bool, or the CSV's `true`/`false`."""
    return value is True or (isinstance(value, str) and value.strip().lower() == "true")


def _misses(value: Any) -> dict[str, float]:
    """A row's `missed_bounds` (a dict, or the CSV's JSON; null → ∞)."""
    if isinstance(value, str):
        value = json.loads(value) if value.strip() else {}
    return {k: (math.inf if v is None else float(v)) for k, v in (value or {}).items()}


def _worst(runs: Sequence[tuple[bool, Mapping[str, float]]]) -> tuple[str, str]:
    """(worst criterion, worst bound) of a cell's runs, each (failed, missed bounds).

    The criterion missed by most runs wins, a tie the larger relative miss; likewise the bound
    within it. A failed run counts under `error` with r = ∞.
    """
    count: dict[str, int] = {}
    largest: dict[str, float] = {}
    bound_count: dict[str, int] = {}
    bound_largest: dict[str, float] = {}
    for failed, misses in runs:
        if failed:
            count[ERROR] = count.get(ERROR, 0) + 1
            largest[ERROR] = math.inf
            continue
        if NOT_REACHED in misses:  # no contact: the undefined contact metrics are consequences
            misses = {b: r for b, r in misses.items() if b == NOT_REACHED or math.isfinite(r)}
        by_criterion: dict[str, float] = {}
        for label, r in misses.items():
            crit = label.partition(":")[0]
            by_criterion[crit] = max(by_criterion.get(crit, -math.inf), r)
            bound_count[label] = bound_count.get(label, 0) + 1
            bound_largest[label] = max(bound_largest.get(label, -math.inf), r)
        for crit, r in by_criterion.items():
            count[crit] = count.get(crit, 0) + 1
            largest[crit] = max(largest.get(crit, -math.inf), r)
    if not count:
        return "", ""
    order = {c: i for i, c in enumerate((ERROR, *criteria.CRITERIA))}  # the last tie: a fixed order
    worst = max(count, key=lambda c: (count[c], largest[c], -order.get(c, len(order))))
    if worst == ERROR:
        return ERROR, ""
    labels = [b for b in bound_count if b.partition(":")[0] == worst]
    bound = max(labels, key=lambda b: (bound_count[b], bound_largest[b]))
    return worst, bound


def aggregate(rows: Iterable[Mapping[str, Any]], controller: str | None = None) -> list[Cell]:
    """One `Cell` per (controller, k, f_VE[, b]) from judged rows (`judged_rows`, or map.csv).

    Args:
      rows: rows with `controller`, the grid keys, the verdict columns and `error`.
      controller: keep this controller's rows only (None: every controller).

    Returns:
      the cells in the order they first appear in `rows`.
    """
    groups: dict[tuple, list[Mapping[str, Any]]] = {}
    for row in rows:
        if controller is not None and str(row.get("controller")) != controller:
            continue
        damping = row.get(DAMPING_KEY)
        key = (
            str(row.get("controller")),
            float(row[STIFFNESS_KEY]),
            float(row[RATE_KEY]),
            None if damping is None or damping == "" else float(damping),
        )
        groups.setdefault(key, []).append(row)
    cells = []
    for (name, k, f, b), members in groups.items():
        runs = [(bool(r.get("error")), _misses(r.get("missed_bounds"))) for r in members]
        missed: dict[str, int] = {}
        for r, (failed, misses) in zip(members, runs):
            for crit in (ERROR,) if failed else [c for c in criteria.CRITERIA if not _flag(r.get(c))]:
                missed[crit] = missed.get(crit, 0) + 1
        worst, bound = _worst(runs)
        passed = sum(1 for r in members if not r.get("error") and _flag(r.get(criteria.ALL)))
        cells.append(Cell(name, k, f, b, len(members), passed, missed, worst, bound))
    return cells


def write_csv(path, rows: Sequence[dict[str, Any]], grid: MapGrid) -> None:
    """Writes map.csv atomically: `run`, the grid keys (seed last), `controller`, the verdict
    columns, the metrics, the provenance fields (`output.provenance.FIELDS` but the seed, a
    grid key; `overrides` as JSON), `error`. `missed_bounds` is JSON, ∞ written as null."""
    import csv

    from passive_haptic.output.files import atomic_path
    from passive_haptic.output.provenance import FIELDS

    params = list(grid.keys())
    metric_cols = [c for c in sweep.metric_columns(rows) if c not in (*params, *VERDICT_COLUMNS)]
    origin = [c for c in FIELDS if c not in params]
    header = ["run", *params, "controller", *VERDICT_COLUMNS, *metric_cols, *origin, "error"]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            for row in rows:
                writer.writerow([_cell_text(col, row.get(col)) for col in header])


def _cell_text(column: str, value: Any) -> str:
    if column == "missed_bounds":
        misses = {k: (v if math.isfinite(v) else None) for k, v in (value or {}).items()}
        return json.dumps(misses, ensure_ascii=False)
    return sweep._text(value)  # the sweep CSV's spelling: floats exact, lists and dicts as JSON


__all__ = [
    "Cell",
    "DEFAULT_RATES_HZ",
    "DEFAULT_STIFFNESS_N_PER_M",
    "MapGrid",
    "aggregate",
    "build_tasks",
    "check_wall_scenario",
    "judge_row",
    "judged_rows",
    "parse_values",
    "relative_misses",
    "write_csv",
]
