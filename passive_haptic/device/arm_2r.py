r"""The coupled tendon arm's 2R geometry: link lengths and coupling read from the model, and
its closed-form kinematics (the paper's device, SPEC §4).

Joint angles q = (θ1, θ2), θ2 relative to link 1; base b, links l1, l2:

    P(q) = b + l1 (cos θ1, sin θ1) + l2 (cos(θ1 + θ2), sin(θ1 + θ2)),

    J(q) = ∂P/∂q = [[−l1 s1 − l2 s12, −l2 s12],
                    [ l1 c1 + l2 c12,  l2 c12]],

and the inverse with the elbow sign chosen (θ2 < 0 is the paper's case):
cos θ2 = (|P − b|² − l1² − l2²) / (2 l1 l2), θ1 = atan2(Δy, Δx) − atan2(l2 sin θ2, l1 + l2 cos θ2).

The device layer's own module: `device.kinematics` (every device) and `device.model` (the
[device] values) both read the arm from here, and the control layer's FME
(`passive_haptic.control.force_approximation`) takes J from here.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

JOINTS = ("j1", "j2")
BRAKES = ("brake1", "brake2")


def forward(q, base, l1, l2):
    """Handle position (x, y) for joint angles q."""
    a = q[0] + q[1]
    return np.array(
        [base[0] + l1 * math.cos(q[0]) + l2 * math.cos(a), base[1] + l1 * math.sin(q[0]) + l2 * math.sin(a)]
    )


def jacobian(q, l1, l2):
    """Handle Jacobian J = ∂x/∂q (2×2)."""
    a = q[0] + q[1]
    s1, c1, s12, c12 = math.sin(q[0]), math.cos(q[0]), math.sin(a), math.cos(a)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])


def inverse(x, base, l1, l2, elbow_sign=-1.0):
    """Joint angles that put the handle at x; elbow_sign -1 gives θ2 < 0 (the paper's case).

    Raises:
      ValueError: x is out of reach.
    """
    dx, dy = x[0] - base[0], x[1] - base[1]
    r2 = dx * dx + dy * dy
    c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not -1.0 <= c2 <= 1.0:
        raise ValueError(f"position {tuple(x)} is out of reach")
    q2 = elbow_sign * math.acos(c2)
    q1 = math.atan2(dy, dx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return np.array([q1, q2])


def jacobians(q: np.ndarray, l1: float, l2: float) -> np.ndarray:
    """(n, 2, 2) handle Jacobians for joint angles q (n, 2); rows as `jacobian`."""
    a = q[:, 0] + q[:, 1]
    s1, c1, s12, c12 = np.sin(q[:, 0]), np.cos(q[:, 0]), np.sin(a), np.cos(a)
    J = np.empty((len(q), 2, 2))
    J[:, 0, 0], J[:, 0, 1] = -l1 * s1 - l2 * s12, -l2 * s12
    J[:, 1, 0], J[:, 1, 1] = l1 * c1 + l2 * c12, l2 * c12
    return J


@dataclasses.dataclass(frozen=True)
class DeviceGeometry:
    """What the controller-side math needs to know about the device, read from the model.

    Attributes:
      base_m: joint 1 position (x, y).
      link1_m, link2_m: link lengths (joint 1 to joint 2, joint 2 to handle site).
      coupling: C, 2x2, θB = C q (rows: brakes; columns: joints).
    """

    base_m: tuple[float, float]
    link1_m: float
    link2_m: float
    coupling: np.ndarray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> "DeviceGeometry":
        base = model.body("base").pos
        link2 = model.body("link2").pos
        handle_body = model.body("handle")
        handle = handle_body.pos + model.site("handle").pos
        coupling = np.zeros((2, 2))
        joint_col = {model.joint(name).id: col for col, name in enumerate(JOINTS)}
        for row, name in enumerate(BRAKES):
            tid = model.tendon(name).id
            adr, num = int(model.tendon_adr[tid]), int(model.tendon_num[tid])
            for w in range(adr, adr + num):
                coupling[row, joint_col[int(model.wrap_objid[w])]] += model.wrap_prm[w]
        return cls(
            base_m=(float(base[0]), float(base[1])),
            link1_m=float(np.hypot(link2[0], link2[1])),
            link2_m=float(np.hypot(handle[0], handle[1])),
            coupling=coupling,
        )
