"""Metrics of a run (SPEC §7, §9), computed from the recorded signals only.

Each metric's definition, unit and ticks are in the registry (`analysis/metric_registry.py`),
which generates docs/metrics.md; this module computes them.
"""

from __future__ import annotations

import bisect
import math
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from passive_haptic.analysis import masks
from passive_haptic.analysis.masks import SETTLE_S, STUCK_TORQUE_N_M  # noqa: F401 (re-exported)
from passive_haptic.control import force_approximation
from passive_haptic.world import walls

# Re-exported: the metric names live in the schema (one source), readers import them from here.
from passive_haptic.config.schema import (  # noqa: F401
    BOUNDABLE_METRICS,
    EXTRA_METRICS,
    METRIC_NAMES,
    PER_BRAKE,
)

from passive_haptic.analysis.metric_registry import (  # noqa: E402
    CONTACT_HYSTERESIS_M,
    PRESS_SHARE,
    STALL_SHARE,
)

if TYPE_CHECKING:
    from passive_haptic.config import Scenario
    from passive_haptic.sim.recording import Recording

MIN_REFERENCE_TRAVEL_M = 1e-3  # a reference that moves less along the surface has no travel


def contact_entries(
    penetration: np.ndarray, signed_gap: np.ndarray | None = None, band: float = CONTACT_HYSTERESIS_M
) -> np.ndarray:
    """Tick indices at which the handle enters the wall (with hysteresis).

    An entry is a tick with δ > band while armed; it disarms, and the first later tick with the
    signed gap > band re-arms (a tick can do one of the two: entering, if armed, else re-arming).
    The search jumps from one event to the next (`bisect` on the event ticks), as many steps as
    entries; `contact_entries_reference` is the plain tick-by-tick loop it equals.

    Args:
      penetration: δ ≥ 0 per tick, 1-D.
      signed_gap: distance outside the surface per tick (> 0 outside), the same length; needed
        to re-arm (without it, −δ).

    Raises:
      ValueError: an input that is not 1-D, or a gap of another length.
    """
    penetration = np.asarray(penetration, dtype=float)
    outside = -penetration if signed_gap is None else np.asarray(signed_gap, dtype=float)
    if penetration.ndim != 1 or outside.shape != penetration.shape:
        raise ValueError(
            f"contact_entries: penetration and signed gap must be 1-D and of one length, got "
            f"shapes {penetration.shape} and {outside.shape}"
        )
    enters = np.flatnonzero(penetration > band).tolist()
    rearms = np.flatnonzero(outside > band).tolist()
    entries, start = [], 0
    while True:
        i = bisect.bisect_left(enters, start)  # the first entering tick at or after `start`
        if i == len(enters):
            break
        entry = enters[i]
        entries.append(entry)
        j = bisect.bisect_right(rearms, entry)  # the first re-arming tick after it
        if j == len(rearms):
            break
        start = rearms[j] + 1  # re-armed there; that tick itself cannot enter
    return np.array(entries, dtype=int)


def contact_entries_reference(
    penetration: np.ndarray, signed_gap: np.ndarray | None = None, band: float = CONTACT_HYSTERESIS_M
) -> np.ndarray:
    """`contact_entries`, tick by tick: the plain loop the fast search is tested against."""
    entries, armed = [], True
    outside = signed_gap if signed_gap is not None else -penetration
    for k in range(len(penetration)):
        if armed and penetration[k] > band:
            entries.append(k)
            armed = False
        elif not armed and outside[k] > band:
            armed = True
    return np.array(entries, dtype=int)


def compute(rec: Recording, scenario: Scenario) -> dict:
    """All metrics of SPEC §7 (except sim_time_s and wall_time_s, which the runner adds)."""
    n = rec.n
    m = getattr(rec, "n_brakes", 2)  # per-brake lists: one entry per brake
    out: dict = {}
    if n == 0:
        return {name: math.nan for name in METRIC_NAMES} | {
            "stick_fraction": [0.0] * m,
            "brake_saturation_fraction": [0.0] * m,
            "contact_count": 0,
        }
    pos = rec["handle_pos_m"]
    gap = walls.make_wall(scenario.wall).signed_gap(pos)  # > 0 in free space, any wall kind
    pen = rec["penetration_m"]
    t = rec["t_s"]
    out["max_penetration_m"] = float(pen.max())
    entries = contact_entries(pen, gap)
    out["contact_count"] = int(len(entries))
    if len(entries):
        late = masks.settled(t, pen)
        out["steady_penetration_m"] = float(pen[late].max()) if late.any() else 0.0
    else:
        out["steady_penetration_m"] = 0.0
    W = rec["passivity_J"]
    out["passivity_min_J"] = float(min(0.0, W.min()))
    out["passivity_final_J"] = float(W[-1])
    out["brake_energy_J"] = float(rec["brake_energy_J"][-1])

    contact = masks.contact(pen)
    stuck = masks.stuck_of(rec, scenario.device.stick_threshold_rad_per_s)
    if contact.any():
        out["stick_fraction"] = [float(stuck[contact, i].mean()) for i in range(m)]
    else:
        out["stick_fraction"] = [0.0] * m

    fh_t, distance = _along_surface(rec, scenario, pos)
    out["mean_tangential_hand_force_N"] = float(fh_t[contact].mean()) if contact.any() else 0.0
    out["tangential_distance_m"] = distance

    # γ measures force approximation: the force the controller asked the passive constraint
    # for (Fd, or tdpc's damped force) against what the brakes can make of it.
    fd, fc = rec["controller_desired_force_N"], rec["control_force_N"]
    both = contact & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    if both.any():
        gamma = force_approximation.approximation_angle_deg(fd[both], fc[both])
        out["approx_angle_deg_min"] = float(gamma.min())
        out["approx_angle_deg_max"] = float(gamma.max())
    else:
        out["approx_angle_deg_min"] = out["approx_angle_deg_max"] = math.nan
    in_wall = np.any(rec["desired_force_N"] != 0.0, axis=1)
    out["alpha_mean"] = float(rec["alpha"][in_wall].mean()) if in_wall.any() else math.nan
    limit = scenario.device.brake_max_torque_N_m
    out["brake_saturation_fraction"] = [
        float((rec["brake_command_N_m"][:, i] >= limit).mean()) for i in range(m)
    ]
    out.update(display_metrics(rec, scenario, gap, contact, fh_t, distance))
    return out


def display_metrics(rec: Recording, scenario: Scenario, gap, contact, fh_t, distance) -> dict:
    """The display metrics of SPEC §9 (definitions: `metric_registry`)."""
    out: dict = {}
    t, pos, vel = rec["t_s"], rec["handle_pos_m"], rec["handle_vel_m_per_s"]
    wall = walls.make_wall(scenario.wall)
    normal = wall.normal(pos)
    W = rec["passivity_displayed_J"]
    out["passivity_displayed_min_J"] = float(min(0.0, W.min()))
    out["passivity_displayed_final_J"] = float(W[-1])
    error = np.linalg.norm(rec["desired_force_N"] - rec["displayed_force_N"], axis=1)
    out["force_error_rms_N"] = _rms(error[contact])
    fh = rec["hand_force_N"]
    inward = -np.sum(fh * normal, axis=1)
    mu = scenario.wall.friction_coefficient
    out["wall_friction_drag_N"] = float(mu * inward[contact].mean()) if contact.any() else 0.0
    pressing = inward >= PRESS_SHARE * scenario.operator.max_force_N
    e = -gap  # signed surface error, > 0 inside
    v_n = np.sum(vel * normal, axis=1)
    touched = contact.any()
    first = int(np.argmax(contact)) if touched else len(t)
    after = np.arange(len(t)) >= first
    window = pressing & after
    steady = window & masks.settled(t, rec["penetration_m"])
    if touched:
        episode_end = first + (
            int(np.argmax(~contact[first:])) if (~contact[first:]).any() else len(t) - first
        )
        out["first_contact_penetration_m"] = float(e[first:episode_end].max())
        out["first_contact_speed_m_per_s"] = float(-v_n[first])
        out["surface_error_rms_m"] = _rms(e[steady])
        out["surface_error_in_max_m"] = float(max(0.0, e[steady].max())) if steady.any() else 0.0
        out["surface_error_out_max_m"] = float(max(0.0, (-e[window]).max())) if window.any() else 0.0
    else:
        out["first_contact_penetration_m"] = 0.0
        out["first_contact_speed_m_per_s"] = math.nan
        out["surface_error_rms_m"] = math.nan
        out["surface_error_in_max_m"] = 0.0
        out["surface_error_out_max_m"] = float(gap[pressing].min()) if pressing.any() else math.nan
    out["chatter_rms_m_per_s"] = _rms(v_n[steady])
    ref_distance = reference_distance_m(rec, scenario, wall)
    if ref_distance is None or abs(ref_distance) < MIN_REFERENCE_TRAVEL_M:
        out["travel_fraction"] = out["stall_fraction"] = math.nan
    else:
        out["travel_fraction"] = float(distance / ref_distance)
        ref_speed = abs(ref_distance) / max(float(t[-1] - t[0]), scenario.control_period_s)
        speed_t = _tangential_speed(rec, scenario, wall) * math.copysign(1.0, ref_distance)
        slow = speed_t < STALL_SHARE * ref_speed
        out["stall_fraction"] = float(slow[steady].mean()) if steady.any() else math.nan
    return out


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values * values))) if len(values) else math.nan


def reference_distance_m(rec: Recording | Mapping[str, Any], scenario: Scenario, wall) -> float | None:
    """The distance the operator's reference path covers along the surface over the recorded
    ticks, in the coordinate of `tangential_distance_m`; None for an operator with no path.

    The path is a function of the operator and wall sections and the ticks' times alone (every
    controller and seed of a suite task shares it), so it is kept per process for all but a
    replayed hand (whose path is a file); a plane needs only the path's two ends."""
    t = rec["t_s"]
    key = None
    if scenario.operator.kind != "replay" and len(t):
        key = (scenario.operator, scenario.wall, len(t), float(t[0]), float(t[-1]))
        if key in _REFERENCE_DISTANCE:
            return _REFERENCE_DISTANCE[key]
    distance = _reference_distance_m(t, scenario, wall)
    if key is not None:
        if len(_REFERENCE_DISTANCE) >= _REFERENCE_DISTANCE_MAX:
            _REFERENCE_DISTANCE.pop(next(iter(_REFERENCE_DISTANCE)))
        _REFERENCE_DISTANCE[key] = distance
    return distance


_REFERENCE_DISTANCE: dict = {}  # (operator, wall, ticks, first t, last t) → distance
_REFERENCE_DISTANCE_MAX = 64


def _reference_distance_m(t, scenario: Scenario, wall) -> float | None:
    from passive_haptic.world import hand

    try:
        reference = hand.reference_of(hand.make(scenario, wall))
    except ValueError:
        return None
    if reference is None:
        return None
    if scenario.wall.kind == "plane" and len(t) > 2:
        t = t[[0, -1]]  # a plane's distance is (end − start)·tangent: the ends suffice
    path = np.array([reference(float(tk)) for tk in t])
    _, distance = _along_surface_path(scenario, wall, path)
    return distance


def _tangential_speed(rec: Recording, scenario: Scenario, wall) -> np.ndarray:
    """The true handle speed along the surface coordinate of `tangential_distance_m`."""
    vel = rec["handle_vel_m_per_s"]
    if scenario.wall.kind == "plane":
        return vel @ _travel_tangent(scenario)
    op = scenario.operator
    sign = -1.0 if op.kind == "contour" and op.sense == "cw" else 1.0
    return sign * np.sum(vel * wall.tangent(rec["handle_pos_m"]), axis=1)


def _along_surface_path(scenario: Scenario, wall, path: np.ndarray) -> tuple[None, float]:
    if scenario.wall.kind == "plane":
        return None, float((path[-1] - path[0]) @ _travel_tangent(scenario))
    op = scenario.operator
    sign = -1.0 if op.kind == "contour" and op.sense == "cw" else 1.0
    arc = wall.arc_length(path)
    return None, float(sign * (arc[-1] - arc[0]))


def _along_surface(rec: Recording, scenario: Scenario, pos: np.ndarray) -> tuple[np.ndarray, float]:
    """The hand force along the surface per tick and the distance covered along it.

    A plane: along its tangent in the direction of travel. A circle or polygon: along the
    tangent at the nearest surface point (counter-clockwise about the shape, or clockwise for a
    `contour` operator with `sense = "cw"`), and the arc length covered, unwrapped.
    """
    wall = walls.make_wall(scenario.wall)
    _, distance = _along_surface_path(scenario, wall, pos)
    if scenario.wall.kind == "plane":
        return rec["hand_force_N"] @ _travel_tangent(scenario), distance
    op = scenario.operator
    sign = -1.0 if op.kind == "contour" and op.sense == "cw" else 1.0
    return sign * np.sum(rec["hand_force_N"] * wall.tangent(pos), axis=1), distance


def _travel_tangent(scenario: Scenario) -> np.ndarray:
    nx, ny = scenario.wall.normal
    tangent = np.array([-ny, nx])
    op = scenario.operator
    if op.kind == "slide" and np.dot(op.direction, tangent) < 0:
        tangent = -tangent
    elif op.kind != "slide" and tangent[0] < 0:
        tangent = -tangent
    return tangent


def flatten(values: dict) -> dict:
    """Per-brake lists as `name_brake1`, `name_brake2` (for bounds and tables)."""
    flat = {}
    for key, value in values.items():
        if isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                flat[f"{key}_brake{i + 1}"] = v
        else:
            flat[key] = value
    return flat
