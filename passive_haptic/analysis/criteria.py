r"""The criteria a run is judged by: absolute, device-agnostic, from the task and the operator.

`judge(result)` (exported as `passive_haptic.judge`) returns `{criterion: bool}` for the five
criteria below; the suite, its leaderboard and the report use this one function. No criterion
refers to another run (no `none` reference). Each threshold comes from the task's operator, its
virtual environment or the physics, as derived here; a task's `[expect]` table (common and
per-controller, merged as `passive-haptic check` merges them) may tighten any of them, never
loosen it. A metric that is NaN fails the bound it enters, except where "not applicable" is
stated (an operator with no path along the surface has no travel or stall to judge).

Thresholds (d = the operator's press depth `depth_m`, F = its force bound `max_force_N`,
v = the mean speed of its reference path along the surface):

- **on_surface**: the true handle stays within ±s of the surface while the hand presses, with
  s = d / 5 (1 mm for the shipped 5 mm press). The hand is a spring pressing toward a
  reference d beyond the surface; a wall displayed at least 4× stiffer than the hand lets the
  handle sink at most d / (1 + 4). The same s bounds both sides, so a wall shown early counts
  like a wall shown late: ``surface_error_in_max_m ≤ s`` (steady window),
  ``surface_error_out_max_m ≤ s`` (pressing window, or the closest approach if the wall is never
  reached), ``first_contact_penetration_m ≤ s``, and a run must have reached the surface at
  all (``surface_error_rms_m`` finite). A law that releases the wall lets the hand reach its
  reference (δ → d): it fails. Measured consequence: at a 20 Hz virtual environment the hold
  alone lets the first contact on the paper's wall sink 1.9 mm, so no law that waits for the
  virtual environment to report contact is on_surface there (at 50 Hz: 0.69 mm); a law that
  brakes ahead of the surface can be. By design a wall shown up to s early passes like one
  shown s late; `surface_error_out_max_m` reports how early.
- **smooth**: ``contact_count ≤ 2`` (one entry, one re-entry allowed); ``chatter_rms_m_per_s ≤
  v / 10`` (normal speed under a tenth of the travel speed: the path stays within 6° of the
  surface; 4 mm/s, the paper's 0.04 m/s / 10, for an operator with no path along the surface);
  ``stall_fraction ≤ 0.2`` (the handle crawls below a fifth of the reference speed for at most a
  fifth of the steady contact; not applicable without a path).
- **passive**: ``passivity_displayed_min_J ≥ −F·s``: the observer on the force the brakes actually
  display (SPEC §9) along n_d may dip by at most the work the pressing hand does across the
  surface band (3 N × 1 mm = 3 mJ for the shipped hand). Physically a brake only dissipates
  (`brake_energy_J ≤ 0` is a tested invariant); the 1-DOF observer goes negative when force
  approximation turns tangential motion into outward normal motion, which is what this bounds.
- **free**: ``travel_fraction ≥ 0.8``: the handle covers at least 80 % of the distance its
  operator's reference covers along the surface (a jam fails; not applicable without a path);
  and ``mean_tangential_hand_force_N ≤ wall_friction_drag_N + F/2``: the hand, whose force is
  bounded by F, spends at most half of it dragging the handle along beyond what the wall's own
  friction asks (a law that brakes the slide but lets it creep on fails).
- **all**: the four together.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping

if TYPE_CHECKING:
    from passive_haptic.config import Scenario
    from passive_haptic.sim.simulation import RunResult

CRITERIA = ("smooth", "passive", "on_surface", "free")
ALL = "all"
KEYS = (*CRITERIA, ALL)

SURFACE_SHARE_OF_DEPTH = 0.2  # s = d / 5: the wall at least 4x stiffer than the hand
DEFAULT_SURFACE_TOLERANCE_M = 1e-3  # operators with no press depth: the shipped hand's s
MAX_ENTRIES = 2
CHATTER_SHARE_OF_SPEED = 0.1
DEFAULT_CHATTER_M_PER_S = 0.004  # the paper's slide speed 0.04 m/s / 10
MAX_STALL_FRACTION = 0.2
MIN_TRAVEL_FRACTION = 0.8
DRAG_SHARE_OF_FORCE = 0.5


def thresholds(scenario: Scenario, reference_speed_m_per_s: float | None = None) -> dict[str, float]:
    """The default thresholds of a task (before its `[expect]` tightens them).

    Args:
      scenario: the task.
      reference_speed_m_per_s: v, the operator reference's mean speed along the surface (None
        when it has no path along the surface).

    Returns:
      {name: value}: `surface_m` (s), `passive_J` (F·s), `max_entries`, `chatter_m_per_s`,
      `max_stall_fraction`, `min_travel_fraction`, `drag_N` (F/2, above the wall's own).
    """
    op = scenario.operator
    depth = getattr(op, "depth_m", None)
    surface = SURFACE_SHARE_OF_DEPTH * depth if depth else DEFAULT_SURFACE_TOLERANCE_M
    v = reference_speed_m_per_s
    return {
        "surface_m": surface,
        "passive_J": op.max_force_N * surface,
        "max_entries": float(MAX_ENTRIES),
        "chatter_m_per_s": CHATTER_SHARE_OF_SPEED * v if v else DEFAULT_CHATTER_M_PER_S,
        "max_stall_fraction": MAX_STALL_FRACTION,
        "min_travel_fraction": MIN_TRAVEL_FRACTION,
        "drag_N": DRAG_SHARE_OF_FORCE * op.max_force_N,
    }


def reference_speed(metrics: Mapping[str, Any], scenario: Scenario) -> float | None:
    """v from a run's metrics: travelled reference distance over the simulated time."""
    travel = number(metrics, "tangential_distance_m")
    fraction = number(metrics, "travel_fraction")
    duration = number(metrics, "sim_time_s")
    if not (math.isfinite(travel) and math.isfinite(fraction) and fraction != 0.0 and duration > 0):
        return None
    return abs(travel / fraction) / duration


def number(metrics: Mapping[str, Any], key: str) -> float:
    """A metric as a float (a CSV string too); NaN when missing, empty or not a number."""
    value = metrics.get(key)
    if value is None or value == "":
        return math.nan
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _tightened(expect: Mapping | None, controller: str, metric: str, side: str, default: float) -> float:
    """The default bound, tightened by the task's `[expect]` bound on `metric` if stricter."""
    if not expect:
        return default
    merged = dict(expect.get("*", {})) | dict(expect.get(controller, {}))
    value = merged.get(metric, {}).get(side)
    if value is None:
        return default
    return min(default, float(value)) if side == "max" else max(default, float(value))


def margins(metrics: Mapping[str, Any], scenario: Scenario, controller: str = "") -> dict[str, float]:
    """Every bound of the criteria as a margin: ≥ 0 met, negative missed by that much, NaN (a
    metric missing) missed. The one place the criteria's rules are written (`judge_metrics`
    derives the verdicts from these, the report shows them).

    Args:
      metrics: the run's metrics (flattened or not, CSV strings too).
      scenario: the task that ran (its operator and `[expect]`).
      controller: the controller's name (selects `[expect.<controller>]`).

    Returns:
      {"criterion: bound [unit]": margin}; a criterion is met when all of its margins are.
    """
    v = reference_speed(metrics, scenario)
    th = thresholds(scenario, v)

    def num(metric: str) -> float:
        return number(metrics, metric)

    def bound(metric: str, default: float, side: str = "max") -> float:
        return _tightened(scenario.expect, controller, metric, side, default)

    out = {
        "smooth: contacts ≤ 2": bound("contact_count", th["max_entries"]) - num("contact_count"),
        "smooth: chatter ≤ v/10 [mm/s]": 1e3
        * (bound("chatter_rms_m_per_s", th["chatter_m_per_s"]) - num("chatter_rms_m_per_s")),
    }
    if v is not None:
        out["smooth: stall ≤ 0.2"] = bound("stall_fraction", th["max_stall_fraction"]) - num("stall_fraction")
    out["passive: W_disp min ≥ −F·s [mJ]"] = 1e3 * (
        num("passivity_displayed_min_J") - bound("passivity_displayed_min_J", -th["passive_J"], "min")
    )
    out["on_surface: reached the surface"] = 0.0 if math.isfinite(num("surface_error_rms_m")) else -math.inf
    for metric, label in (
        ("surface_error_in_max_m", "on_surface: in ≤ s [mm]"),
        ("surface_error_out_max_m", "on_surface: out ≤ s [mm]"),
        ("first_contact_penetration_m", "on_surface: first contact ≤ s [mm]"),
    ):
        out[label] = 1e3 * (bound(metric, th["surface_m"]) - num(metric))
    if v is not None:
        out["free: travel ≥ 0.8"] = num("travel_fraction") - bound(
            "travel_fraction", th["min_travel_fraction"], "min"
        )
    wall_drag = num("wall_friction_drag_N")
    wall_drag = wall_drag if math.isfinite(wall_drag) else 0.0
    out["free: drag ≤ wall's + F/2 [N]"] = bound(
        "mean_tangential_hand_force_N", wall_drag + th["drag_N"]
    ) - num("mean_tangential_hand_force_N")
    return out


def missed(margin: float) -> bool:
    """A margin that does not meet its bound (negative or NaN)."""
    return not margin >= 0.0


def judge_metrics(
    metrics: Mapping[str, Any], scenario: Scenario, controller: str = "", failed: bool = False
) -> dict[str, bool]:
    """The criteria from a run's metrics (a `RunResult.metrics` or a suite row).

    Args:
      metrics: the run's metrics (flattened or not).
      scenario: the task that ran (its operator and `[expect]`).
      controller: the controller's name (selects `[expect.<controller>]`).
      failed: the run did not complete (it meets no criterion).

    Returns:
      {criterion: met} for `smooth`, `passive`, `on_surface`, `free` and `all`: met when every
      margin of that criterion (`margins`) is.
    """
    if failed:
        return {key: False for key in KEYS}
    m = margins(metrics, scenario, controller)
    verdict = {c: not any(missed(v) for k, v in m.items() if k.split(":")[0] == c) for c in CRITERIA}
    verdict[ALL] = all(verdict.values())
    return verdict


def judge(result: RunResult) -> dict[str, bool]:
    """The five criteria of a run.

    Args:
      result: a `passive_haptic.RunResult`.

    Returns:
      {"smooth", "passive", "on_surface", "free", "all"} → bool.

    Example:
      >>> import passive_haptic as ph
      >>> ph.judge(ph.run_scenario(ph.load_scenario("plain_wall_50hz"), controller="none"))["smooth"]
      False
    """
    return judge_metrics(result.metrics, result.scenario, result.controller, failed=not result.completed)


def markdown() -> str:
    """The reference page docs/criteria.md: this module's docstring and the default thresholds."""
    body = (__doc__ or "").strip().splitlines()
    lines = [
        "# Criteria: how a run is judged",
        "",
        "Generated from `passive_haptic/analysis/criteria.py` by",
        "`python -m passive_haptic.analysis.criteria > docs/criteria.md`; do not edit by hand (a",
        "test compares this page with the module). The metrics they read are defined in",
        "[metrics.md](metrics.md).",
        "",
        *body[1:],
        "",
        "## Default thresholds (the shipped operator: 5 mm press, 3 N, 0.03 m/s)",
        "",
        "| constant | value |",
        "|---|---|",
        f"| `SURFACE_SHARE_OF_DEPTH` | {SURFACE_SHARE_OF_DEPTH:g} (s = {SURFACE_SHARE_OF_DEPTH * 5:g} mm) |",
        f"| `DEFAULT_SURFACE_TOLERANCE_M` | {DEFAULT_SURFACE_TOLERANCE_M:g} m |",
        f"| `MAX_ENTRIES` | {MAX_ENTRIES} |",
        f"| `CHATTER_SHARE_OF_SPEED` | {CHATTER_SHARE_OF_SPEED:g} (3 mm/s at 0.03 m/s) |",
        f"| `DEFAULT_CHATTER_M_PER_S` | {DEFAULT_CHATTER_M_PER_S:g} m/s |",
        f"| `MAX_STALL_FRACTION` | {MAX_STALL_FRACTION:g} |",
        f"| `MIN_TRAVEL_FRACTION` | {MIN_TRAVEL_FRACTION:g} |",
        f"| `DRAG_SHARE_OF_FORCE` | {DRAG_SHARE_OF_FORCE:g} (1.5 N above the wall's friction for 3 N) |",
        f"| passive tolerance | F·s = {3.0 * SURFACE_SHARE_OF_DEPTH * 5e-3 * 1e3:g} mJ |",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(), end="")
