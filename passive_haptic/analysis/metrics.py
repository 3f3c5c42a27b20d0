"""Metrics of a run (SPEC §7), computed from the recorded signals only.

Definitions (SI units):
  max_penetration_m      max true penetration δ over the run.
  steady_penetration_m   max δ later than SETTLE_S after the first contact began (0 if the
                         run ends before then or never touches).
  contact_count          entries into the wall with hysteresis: an entry when δ exceeds
                         +CONTACT_HYSTERESIS_M, counted again only after the handle was more
                         than CONTACT_HYSTERESIS_M outside the surface.
  passivity_min_J, passivity_final_J
                         the common observer W(k) = W(k−1) + f(k−1) v(k) Δt along n_d with
                         f = −Fc'·n_d and the true handle velocity (SPEC §5): ≥ 0 passive.
  brake_energy_J         Σ τ_brake·θ̇B dt of MuJoCo's friction constraint forces (≤ 0).
  stick_fraction         per brake: share of in-contact time (δ > 0) with the brake holding
                         (`masks.stuck`: |θ̇B| ≤ stick threshold, torque > STUCK_TORQUE_N_M).
  mean_tangential_hand_force_N
                         mean hand force along the direction of travel while in contact: the
                         retarding force the operator overcomes (positive: pushing forward).
  tangential_distance_m  handle displacement along the wall tangent of travel.
  approx_angle_deg_min/max
                         the approximation angle between the force the controller asks for
                         (Fd; tdpc's damped force for tdpc) and Fc, over in-contact ticks with
                         both non-zero: region II scaling keeps it below 90°.
  alpha_mean             mean α over ticks where the held VE sample is inside the wall.
  brake_saturation_fraction
                         per brake: share of ticks whose command was clipped to the limit.
"""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.analysis import masks
from passive_haptic.analysis.masks import SETTLE_S, STUCK_TORQUE_N_M  # noqa: F401 (re-exported)
from passive_haptic.control import fme
from passive_haptic.environments import walls

# Re-exported: the metric names live in the schema (one source), readers import them from here.
from passive_haptic.scenario.schema import (  # noqa: F401
    BOUNDABLE_METRICS,
    EXTRA_METRICS,
    METRIC_NAMES,
    PER_BRAKE,
)

CONTACT_HYSTERESIS_M = 5e-5


def contact_entries(
    penetration: np.ndarray, signed_gap: np.ndarray | None = None, band: float = CONTACT_HYSTERESIS_M
) -> np.ndarray:
    """Tick indices at which the handle enters the wall (with hysteresis).

    Args:
      penetration: δ ≥ 0 per tick.
      signed_gap: distance outside the surface per tick (> 0 outside); needed to re-arm.
    """
    entries, armed = [], True
    outside = signed_gap if signed_gap is not None else -penetration
    for k in range(len(penetration)):
        if armed and penetration[k] > band:
            entries.append(k)
            armed = False
        elif not armed and outside[k] > band:
            armed = True
    return np.array(entries, dtype=int)


def compute(rec, scenario) -> dict:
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
        gamma = fme.approximation_angle_deg(fd[both], fc[both])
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
    return out


def _along_surface(rec, scenario, pos: np.ndarray) -> tuple[np.ndarray, float]:
    """The hand force along the surface per tick and the distance covered along it.

    A plane: along its tangent in the direction of travel. A circle or polygon: along the
    tangent at the nearest surface point (counter-clockwise about the shape, or clockwise for a
    `contour` operator with `sense = "cw"`), and the arc length covered, unwrapped.
    """
    if scenario.wall.kind == "plane":
        tangent = _travel_tangent(scenario)
        return rec["hand_force_N"] @ tangent, float((pos[-1] - pos[0]) @ tangent)
    wall = walls.make_wall(scenario.wall)
    op = scenario.operator
    sign = -1.0 if op.kind == "contour" and op.sense == "cw" else 1.0
    fh_t = sign * np.sum(rec["hand_force_N"] * wall.tangent(pos), axis=1)
    arc = wall.arc_length(pos)
    return fh_t, float(sign * (arc[-1] - arc[0]))


def _travel_tangent(scenario) -> np.ndarray:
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
