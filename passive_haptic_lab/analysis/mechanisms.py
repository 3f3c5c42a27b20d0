r"""Mechanism measurements (issue 10 §1): pure functions of a `RunResult`'s recording.

Each function reads only the recorded signals (`passive_haptic.sim.recording`) and the scenario,
so the report, the benchmarks and the tests share one definition of every number.

Definitions used throughout:
  in-wall tick   the held VE sample is inside the wall (Fd ≠ 0).
  stuck          brake i's true shaft rate |θ̇B_i| ≤ the stick threshold while its lagged
                 torque exceeds `masks.STUCK_TORQUE_N_M` (`masks.stuck`, as `stick_fraction`).
  outward speed  v·n with the true handle velocity (> 0 leaving the wall).
  exit           a tick at which the true penetration goes from > 0 to 0.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from passive_haptic.analysis import masks

if TYPE_CHECKING:
    from passive_haptic.sim.simulation import RunResult


def stuck_mask(result: RunResult, brake: int) -> np.ndarray:
    """Per tick: brake `brake` (0-based) is stuck (`masks.stuck`, the `stick_fraction` one)."""
    rec = result.recording
    return masks.stuck_of(rec, result.scenario.device.stick_threshold_rad_per_s)[:, brake]


def in_wall_mask(result) -> np.ndarray:
    """Per tick: the held VE sample is inside the wall (Fd ≠ 0)."""
    return np.any(result.recording["desired_force_N"] != 0.0, axis=1)


def outward_speed(result: RunResult, estimated: bool = False) -> np.ndarray:
    """v·n per tick, m/s: true velocity, or the estimate G θ̇B the controller sees."""
    name = "handle_vel_est_m_per_s" if estimated else "handle_vel_m_per_s"
    return result.recording[name] @ np.asarray(result.scenario.wall.normal)


def exits(result) -> np.ndarray:
    """Tick indices at which the true penetration returns to 0 (the handle leaves the wall)."""
    inside = result.recording["penetration_m"] > 0.0
    return np.flatnonzero(inside[:-1] & ~inside[1:]) + 1


@dataclasses.dataclass
class StuckInWall:
    """Brake `brake` stuck while the VE sample is in the wall.

    Attributes:
      ticks: number of stuck in-wall ticks.
      fd_dot_v_positive: share of them with Fd·v_est > 0 (direct's literal condition for Eq. 14).
      median_outward_speed_m_per_s: median true v·n over them (> 0: moving out).
      median_alpha, max_alpha: α over them.
      unstick_events: stuck → not stuck transitions while the handle is still in the wall
        (true penetration > 0 on the tick after).
      episodes: stuck episodes (maximal runs of stuck ticks) with at least one in-wall tick.
      episodes_ended_in_contact: of those, the ones that end (the brake slips again) while the
        handle is still in the wall (true penetration > 0 on the tick after the episode).
    """

    ticks: int
    fd_dot_v_positive: float
    median_outward_speed_m_per_s: float
    median_alpha: float
    max_alpha: float
    unstick_events: int
    episodes: int = 0
    episodes_ended_in_contact: int = 0


def stuck_episodes(stuck: np.ndarray, in_wall: np.ndarray, penetration: np.ndarray) -> tuple[int, int]:
    """(episodes, ended in contact): maximal runs of `stuck` with an `in_wall` tick, and those
    whose next tick has penetration > 0 (a run still going at the last tick has not ended)."""
    edges = np.diff(np.concatenate([[0], stuck.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)  # [start, end)
    n, ended = 0, 0
    for a, b in zip(starts, ends):
        if not in_wall[a:b].any():
            continue
        n += 1
        ended += bool(b < len(stuck) and penetration[b] > 0.0)
    return n, ended


def stuck_in_wall(result, brake: int = 1) -> StuckInWall:
    """Statistics of brake `brake` (0-based; default brake 2) stuck on in-wall ticks."""
    rec = result.recording
    stuck = stuck_mask(result, brake)
    sel = stuck & in_wall_mask(result)
    pen = rec["penetration_m"]
    released = stuck[:-1] & ~stuck[1:] & (pen[1:] > 0.0)
    episodes, ended = stuck_episodes(stuck, in_wall_mask(result), pen)
    if not sel.any():
        return StuckInWall(
            0, float("nan"), float("nan"), float("nan"), float("nan"), int(released.sum()), episodes, ended
        )
    fd_v = np.sum(rec["desired_force_N"] * rec["handle_vel_est_m_per_s"], axis=1)
    alpha = rec["alpha"]
    return StuckInWall(
        ticks=int(sel.sum()),
        fd_dot_v_positive=float((fd_v[sel] > 0.0).mean()),
        median_outward_speed_m_per_s=float(np.median(outward_speed(result)[sel])),
        median_alpha=float(np.median(alpha[sel])),
        max_alpha=float(alpha[sel].max()),
        unstick_events=int(released.sum()),
        episodes=episodes,
        episodes_ended_in_contact=ended,
    )


@dataclasses.dataclass
class Ratchet:
    """α's up-steps at the rate limit before the handle leaves the wall.

    Attributes:
      step: the rate limit per tick in use (absolute).
      median_alpha_in_wall: median α over in-wall ticks (the α in use).
      step_over_alpha: step / median α (≈ 100 for direct at the defaults).
      up_steps: in-wall ticks whose α rose by the full step (the α = 1 branch under the limit).
      exits: number of wall exits.
      exits_after_up_steps: exits with at least one up-step in the preceding `window_s`.
      median_alpha_peak_before_exit: median over exits of the largest α in that window.
    """

    step: float
    median_alpha_in_wall: float
    step_over_alpha: float
    up_steps: int
    exits: int
    exits_after_up_steps: int
    median_alpha_peak_before_exit: float


def alpha_ratchet(result: RunResult, window_s: float = 0.05) -> Ratchet:
    """How often an exit follows α steps of the full (absolute) rate limit.

    An up-step is an in-wall tick with α(k) − α(k−1) ≥ 0.99 × the limit per tick: with α in use
    ≈ 1e-4 and a limit of 0.01, one such step multiplies the brake force by ~100.
    """
    sc = result.scenario
    step = sc.controller.alpha_rate_limit
    if sc.controller.alpha_rate_limit_period == "brake_response":
        step *= sc.control_period_s / sc.device.brake_response_time_s
    alpha = result.recording["alpha"]
    wall = in_wall_mask(result)
    d_alpha = np.diff(alpha, prepend=alpha[:1])
    up = wall & (d_alpha >= 0.99 * step)
    median = float(np.median(alpha[wall])) if wall.any() else float("nan")
    out = exits(result)
    window = max(1, int(round(window_s / sc.control_period_s)))
    after, peaks = 0, []
    for k in out:
        lo = max(0, k - window)
        after += bool(up[lo:k].any())
        peaks.append(float(alpha[lo:k].max()) if k > lo else float("nan"))
    return Ratchet(
        step,
        median,
        step / median if median > 0 else float("inf"),
        int(up.sum()),
        int(len(out)),
        int(after),
        float(np.median(peaks)) if peaks else float("nan"),
    )


def contacts_per_seed(run, scenario, controller: str, seeds, overrides: dict | None = None) -> list[int]:
    """`contact_count` for each seed: `run(scenario, controller)` returns a RunResult."""
    out = []
    for seed in seeds:
        s = scenario.with_overrides({**(overrides or {}), "seed": int(seed)})
        out.append(int(run(s, controller).metrics["contact_count"]))
    return out
