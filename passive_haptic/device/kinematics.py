r"""Device kinematics behind one interface, for any shipped planar device (the m-brake runner,
validation, the FME figure).

A device is recognised from the names its compiled model contains (docs/devices.md):

* ``coupled_tendon_arm``: bodies ``link1``, ``link2`` (a serial 2R arm, q = (j1, j2) = qpos);
* ``five_bar``: the equality ``closure`` and joints ``elbow1``, ``elbow2`` (a closed five-bar,
  q = (j1, j2) the base joints, the elbows passive; `passive_haptic.device.five_bar`);
* ``serial``: any other model whose only joints are j1 and j2 (no equality): its kinematics come
  from MuJoCo itself (the `handle` site's position and Jacobian on a scratch `MjData`), so a
  user's device runs with no code added (docs/devices.md).

Both give, for the base joint angles q, the handle position P(q) and the loop-closed handle
Jacobian J = ∂P/∂q (2×2) in plain floats (`forward_jacobian`), the coupling C (m × 2) from the
tendons ``brake1`` … ``brakeM``, and a full qpos that puts the handle at a point (`qpos_at`).
For the five-bar J is the analytic loop-closure Jacobian of `FiveBarGeometry.jacobian`
(J = D⁻¹ diag(a_i d_i·u⊥(θ_i))), written out in floats; tests check it against MuJoCo's
`mj_jacSite` applied to the loop-closed joint velocities of a run.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import mujoco
import numpy as np

from passive_haptic.device import five_bar as five_bar_mod
from passive_haptic.device.arm_2r import DeviceGeometry

ARM, FIVE_BAR, SERIAL = "coupled_tendon_arm", "five_bar", "serial"
BASE_JOINTS = ("j1", "j2")


def device_kind(model: mujoco.MjModel) -> str:
    """`ARM` or `FIVE_BAR` from the model's names.

    Raises:
      ValueError: the model is neither (it lacks the names docs/devices.md lists).
    """

    def has(kind, name):
        return mujoco.mj_name2id(model, kind, name) >= 0

    obj = mujoco.mjtObj
    if not (
        has(obj.mjOBJ_SITE, "handle")
        and has(obj.mjOBJ_JOINT, "j1")
        and has(obj.mjOBJ_JOINT, "j2")
        and has(obj.mjOBJ_TENDON, "brake1")
    ):
        raise ValueError(
            "the device model needs site 'handle', joints 'j1', 'j2' and tendons "
            "'brake1' … 'brakeM' (docs/devices.md)"
        )
    if has(obj.mjOBJ_BODY, "link1") and has(obj.mjOBJ_BODY, "link2"):
        return ARM
    if (
        has(obj.mjOBJ_EQUALITY, "closure")
        and has(obj.mjOBJ_JOINT, "elbow1")
        and has(obj.mjOBJ_JOINT, "elbow2")
    ):
        return FIVE_BAR
    if model.nv == 2 and model.neq == 0:
        return SERIAL
    raise ValueError(
        "the device model is neither the coupled tendon arm (bodies 'link1', 'link2'), nor a "
        "five-bar (equality 'closure', joints 'elbow1', 'elbow2'), nor a serial device whose only "
        f"joints are j1 and j2 (this model has {model.nv} dofs and {model.neq} equalities)"
    )


@dataclasses.dataclass(frozen=True)
class Kinematics:
    """A planar device's kinematics over its two base joints.

    Attributes:
      kind: `ARM` or `FIVE_BAR`.
      coupling: C (m × 2), θB = C q.
      qpos_adr, dof_adr: the base joints' qpos and dof addresses.
      forward_jacobian: q1, q2 → (x, y, j11, j12, j21, j22), floats (J = ∂P/∂q).
      qpos_at: handle position → full qpos (loop closed); ValueError out of reach.
      describe: one line with the device's dimensions (for messages).
      reach_error: handle position → None if `qpos_at` would accept it, else the reason (a
        cheap float check, for validating paths point by point).
    """

    kind: str
    coupling: np.ndarray
    qpos_adr: tuple[int, int]
    dof_adr: tuple[int, int]
    forward_jacobian: Callable[[float, float], tuple]
    qpos_at: Callable
    describe: str
    reach_error: Callable[[tuple], str | None]

    @property
    def n_brakes(self) -> int:
        return int(self.coupling.shape[0])

    def reachable(self, p) -> bool:
        """The handle can be put at p (in the device's assembly mode, away from singularities)."""
        return self.reach_error(p) is None


def brake_coupling(model: mujoco.MjModel) -> np.ndarray:
    """C (m × 2) from the tendons `brake1` … `brakeM` over (j1, j2)."""
    return five_bar_mod.brake_coupling(model)


def for_model(model: mujoco.MjModel) -> Kinematics:
    """The `Kinematics` of a compiled device model (ValueError if unknown)."""
    kind = device_kind(model)
    C = brake_coupling(model)
    qadr = tuple(int(model.joint(n).qposadr[0]) for n in BASE_JOINTS)
    dadr = tuple(int(model.joint(n).dofadr[0]) for n in BASE_JOINTS)
    if kind == ARM:
        return _arm(model, C, qadr, dadr)
    if kind == SERIAL:
        return _serial(model, C, qadr, dadr)
    return _five_bar(model, C, qadr, dadr)


def _serial(model, C, qadr, dadr) -> Kinematics:
    """Any serial device whose only joints are the base joints j1, j2: the handle site's
    position and Jacobian from MuJoCo (`mj_kinematics`, `mj_jacSite` on a scratch `MjData`),
    the pose for a handle position by damped Newton steps from the model's reference pose."""
    scratch = mujoco.MjData(model)
    site = model.site("handle").id
    jac = np.zeros((3, model.nv))
    ia, ib = qadr
    da, db = dadr

    def fj(q1, q2):
        scratch.qpos[ia], scratch.qpos[ib] = q1, q2
        mujoco.mj_kinematics(model, scratch)
        mujoco.mj_comPos(model, scratch)
        mujoco.mj_jacSite(model, scratch, jac, None, site)
        x, y, _ = scratch.site_xpos[site].tolist()
        return x, y, float(jac[0, da]), float(jac[0, db]), float(jac[1, da]), float(jac[1, db])

    def solve(p):
        q = np.array([float(model.qpos0[ia]), float(model.qpos0[ib])])
        for _ in range(100):
            x, y, j11, j12, j21, j22 = fj(*q)
            err = np.array([p[0] - x, p[1] - y])
            if float(np.hypot(*err)) < 1e-12:
                return q
            J = np.array([[j11, j12], [j21, j22]])
            q = q + np.linalg.solve(J.T @ J + 1e-9 * np.eye(2), J.T @ err)
        x, y, *_ = fj(*q)
        return q if float(np.hypot(p[0] - x, p[1] - y)) < 1e-9 else None

    def reach_error(p):
        if solve(p) is None:
            return (
                f"position ({p[0]:g}, {p[1]:g}) is out of the device's reach (no pose puts its handle there)"
            )
        return None

    def qpos_at(p):
        q = solve(p)
        if q is None:
            raise ValueError(reach_error(p))
        out = model.qpos0.copy()
        out[ia], out[ib] = q
        return out

    return Kinematics(SERIAL, C, qadr, dadr, fj, qpos_at, f"serial device, {C.shape[0]} brakes", reach_error)


def _arm(model, C, qadr, dadr) -> Kinematics:
    g = DeviceGeometry.from_model(model)
    bx, by = g.base_m
    l1, l2 = g.link1_m, g.link2_m
    sin, cos = math.sin, math.cos

    def fj(q1, q2):
        s1, c1, s12, c12 = sin(q1), cos(q1), sin(q1 + q2), cos(q1 + q2)
        return (
            bx + l1 * c1 + l2 * c12,
            by + l1 * s1 + l2 * s12,
            -l1 * s1 - l2 * s12,
            -l2 * s12,
            l1 * c1 + l2 * c12,
            l2 * c12,
        )

    def reach_error(p):
        reach = math.hypot(p[0] - bx, p[1] - by)
        if not abs(l1 - l2) + 1e-6 < reach < l1 + l2 - 1e-6:
            return (
                f"position ({p[0]:g}, {p[1]:g}) is out of reach ({reach:.4f} m from the "
                f"base, reachable {abs(l1 - l2):.4f}..{l1 + l2:.4f} m)"
            )
        return None

    def qpos_at(p):
        error = reach_error(p)
        if error:
            raise ValueError(error)
        # elbow θ2 < 0 (the paper's case), as `passive_haptic.device.arm_2r.inverse`
        dx, dy = p[0] - bx, p[1] - by
        q2 = -math.acos((dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2))
        q1 = math.atan2(dy, dx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        out = np.zeros(model.nq)
        out[list(qadr)] = (q1, q2)
        return out

    return Kinematics(
        ARM,
        C,
        qadr,
        dadr,
        fj,
        qpos_at,
        f"coupled tendon arm, l1 = {l1:g} m, l2 = {l2:g} m, base ({bx:g}, {by:g}) m",
        reach_error,
    )


# Poses closer than this to a singularity are refused as "out of the workspace": the
# transmission angle between the distal links (0°/180° parallel singularity) and the sine of
# the angle between a distal and its proximal link (0: serial singularity).
MIN_TRANSMISSION_DEG = 20.0
MIN_SERIAL_SINE = 0.2


def _five_bar(model, C, qadr, dadr) -> Kinematics:
    geo = five_bar_mod.FiveBarGeometry.from_model(model)
    (a1x, a1y), (a2x, a2y) = (tuple(float(v) for v in row) for row in geo.base_m)
    p1, p2 = geo.proximal_m
    b1, b2 = geo.distal_m
    t01, t02 = geo.theta0_rad
    branch = geo.branch
    sin, cos, sqrt = math.sin, math.cos, math.sqrt

    def fj(q1, q2):
        t1, t2 = t01 + q1, t02 + q2
        c1, s1, c2, s2 = cos(t1), sin(t1), cos(t2), sin(t2)
        e1x, e1y = a1x + p1 * c1, a1y + p1 * s1
        e2x, e2y = a2x + p2 * c2, a2y + p2 * s2
        dx, dy = e2x - e1x, e2y - e1y
        r2 = dx * dx + dy * dy
        r = sqrt(r2)
        along = (b1 * b1 - b2 * b2 + r2) / (2.0 * r)
        h2 = b1 * b1 - along * along
        h = sqrt(h2) if h2 > 0.0 else 0.0
        ux, uy = dx / r, dy / r
        x = e1x + along * ux - branch * h * uy
        y = e1y + along * uy + branch * h * ux
        # J = D⁻¹ diag(a_i d_i·u⊥(θ_i)), D = [d1ᵀ; d2ᵀ], d_i = P − E_i
        d1x, d1y, d2x, d2y = x - e1x, y - e1y, x - e2x, y - e2y
        k1 = p1 * (-d1x * s1 + d1y * c1)
        k2 = p2 * (-d2x * s2 + d2y * c2)
        det = d1x * d2y - d1y * d2x
        return (x, y, d2y * k1 / det, -d1y * k2 / det, -d2x * k1 / det, d1x * k2 / det)

    chains = (((a1x, a1y), p1, b1, geo.elbow_side[0]), ((a2x, a2y), p2, b2, geo.elbow_side[1]))
    cos_max = math.cos(math.radians(MIN_TRANSMISSION_DEG))

    def reach_error(p):
        px, py = float(p[0]), float(p[1])
        d = []
        for i, ((ax, ay), a, b, side) in enumerate(chains):
            dx, dy = px - ax, py - ay
            r = math.hypot(dx, dy)
            if r >= a + b or r <= abs(a - b) or r == 0.0:
                return f"position ({px:g}, {py:g}) is out of reach of chain {i + 1}"
            along = (a * a - b * b + r * r) / (2 * r)
            h = math.sqrt(max(a * a - along * along, 0.0))
            ux, uy = dx / r, dy / r
            ex, ey = ax + along * ux - side * h * uy, ay + along * uy + side * h * ux
            wx, wy = px - ex, py - ey  # distal link, elbow to handle
            sine = abs((ex - ax) * wy - (ey - ay) * wx) / (a * math.hypot(wx, wy))
            if sine < MIN_SERIAL_SINE:
                return (
                    f"position ({px:g}, {py:g}) is near a serial singularity (chain {i + 1} "
                    "almost straight or folded)"
                )
            d.append((wx, wy))
        (x1, y1), (x2, y2) = d
        cos = (x1 * x2 + y1 * y2) / (math.hypot(x1, y1) * math.hypot(x2, y2))
        if abs(cos) > cos_max:
            return f"position ({px:g}, {py:g}) is within {MIN_TRANSMISSION_DEG:g}° of a parallel singularity"
        return None

    def qpos_at(p):
        error = reach_error(p)
        if error:
            raise ValueError(error)
        return geo.qpos(model, p)

    return Kinematics(
        FIVE_BAR,
        C,
        qadr,
        dadr,
        fj,
        qpos_at,
        f"five-bar, bases ({a1x:g}, {a1y:g}) and ({a2x:g}, {a2y:g}) m, proximal {p1:g}/{p2:g} m, "
        f"distal {b1:g}/{b2:g} m",
        reach_error,
    )
