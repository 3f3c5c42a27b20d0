r"""Kinematics of the planar five-bar (models/five_bar/), read from its compiled model.

Two chains share the base: chain i has its base joint at A_i (joint `j1`, `j2`), a proximal link
of length a_i at absolute angle θ_i, an elbow E_i = A_i + a_i u(θ_i) (joint `elbow1`, `elbow2`)
and a distal link of length b_i to the handle P. The equality `connect` closes the loop at P.
The brakes act on q = (q1, q2), the base joint angles measured from the model's home pose
(qpos = 0): θ_i = θ_i⁰ + q_i.

Velocity: differentiating |P − E_i|² = b_i² gives d_iᵀ Ṗ = a_i (d_i · u⊥(θ_i)) q̇_i with
d_i = P − E_i, so

    J = D⁻¹ diag(a_1 d_1·u⊥(θ_1), a_2 d_2·u⊥(θ_2)),   D = [d_1ᵀ; d_2ᵀ],

with a parallel (type-2) singularity where d_1 ∥ d_2 (D singular) and a serial (type-1) one
where a distal link lines up with its proximal link (a diagonal entry 0). A torque on joint i
alone (the other base joint free) pushes the handle along distal link i: R ∥ d_i.

Analysis-side only (numpy, not the 1 kHz loop).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

BASE_JOINTS = ("j1", "j2")
ELBOWS = ("elbow1", "elbow2")
PROXIMAL = ("proximal1", "proximal2")
DISTAL = ("distal1", "distal2")
TIPS = ("handle", "distal2_tip")  # sites the closure pins together


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _angle(v) -> float:
    return math.atan2(v[1], v[0])


@dataclasses.dataclass(frozen=True)
class FiveBarGeometry:
    """The five-bar's geometry as the compiled model holds it.

    Attributes:
      base_m: the two base joint positions A_1, A_2 (2×2, rows), m.
      proximal_m, distal_m: link lengths a_i, b_i, m.
      theta0_rad: proximal link angles θ_i⁰ at the home pose (qpos = 0), rad from +x.
      elbow_side: for each chain, the sign of (P − A_i) × (E_i − A_i) at home: which of the two
        elbow positions the chain is assembled in (+1: elbow counter-clockwise of A_i→P).
      home_handle_m: the handle position at the home pose, m.
      branch: the side of the line E_1→E_2 the handle is on at home (+1: left of it).
      coupling: C (m × 2) from the tendons `brake1` … over (j1, j2); empty (0 × 2) if the model
        has no brakes (the bare device file).
    """

    base_m: np.ndarray
    proximal_m: tuple[float, ...]  # one per chain
    distal_m: tuple[float, ...]  # one per chain
    theta0_rad: tuple[float, ...]  # one per chain
    elbow_side: tuple[float, ...]  # one per chain
    home_handle_m: np.ndarray
    branch: float
    coupling: np.ndarray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> "FiveBarGeometry":
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        xy = lambda body: data.body(body).xpos[:2].copy()
        bases = np.array([xy(name) for name in PROXIMAL])
        elbows = np.array([xy(name) for name in DISTAL])
        tips = np.array([data.site(name).xpos[:2] for name in TIPS])
        a = tuple(float(np.linalg.norm(elbows[i] - bases[i])) for i in range(2))
        b = tuple(float(np.linalg.norm(tips[i] - elbows[i])) for i in range(2))
        theta0 = tuple(_angle(elbows[i] - bases[i]) for i in range(2))
        side = tuple(math.copysign(1.0, _cross(tips[0] - bases[i], elbows[i] - bases[i])) for i in range(2))
        branch = math.copysign(1.0, _cross(elbows[1] - elbows[0], tips[0] - elbows[0]))
        return cls(
            base_m=bases,
            proximal_m=a,
            distal_m=b,
            theta0_rad=theta0,
            elbow_side=side,
            home_handle_m=tips[0].copy(),
            branch=branch,
            coupling=brake_coupling(model),
        )

    def elbows(self, q) -> np.ndarray:
        """Elbow positions E_1, E_2 (2×2, rows) for base joint angles q."""
        out = np.empty((2, 2))
        for i in range(2):
            t = self.theta0_rad[i] + q[i]
            out[i] = self.base_m[i] + self.proximal_m[i] * np.array([math.cos(t), math.sin(t)])
        return out

    def forward(self, q) -> np.ndarray:
        """Handle position P for base joint angles q (the assembly branch of the home pose).

        Raises:
          ValueError: the two distal links cannot meet (q is outside the workspace).
        """
        e = self.elbows(q)
        b1, b2 = self.distal_m
        dvec = e[1] - e[0]
        r = float(np.linalg.norm(dvec))
        if r > b1 + b2 or r < abs(b1 - b2) or r == 0.0:
            raise ValueError(f"base joint angles {tuple(q)}: the distal links cannot meet")
        x = (b1 * b1 - b2 * b2 + r * r) / (2 * r)
        h = math.sqrt(max(b1 * b1 - x * x, 0.0))
        ex = dvec / r
        n = np.array([-ex[1], ex[0]])
        # the home pose's branch: the side of E1→E2 the handle is on
        return e[0] + x * ex + self.branch * h * n

    def inverse(self, p) -> np.ndarray:
        """Base joint angles q that put the handle at p, in the home pose's elbow assembly.

        Raises:
          ValueError: p is out of reach of a chain.
        """
        q = np.empty(2)
        for i in range(2):
            e = _elbow(
                self.base_m[i], np.asarray(p, float), self.proximal_m[i], self.distal_m[i], self.elbow_side[i]
            )
            q[i] = _wrap(_angle(e - self.base_m[i]) - self.theta0_rad[i])
        return q

    def qpos(self, model: mujoco.MjModel, p) -> np.ndarray:
        """A full, loop-closed qpos (all four hinges) with the handle at p."""
        q = self.inverse(p)
        e = self.elbows(q)
        e0 = self.elbows((0.0, 0.0))
        p0 = self.home_handle_m
        out = np.zeros(model.nq)
        for i in range(2):
            out[model.joint(BASE_JOINTS[i]).qposadr[0]] = q[i]
            distal_now = _angle(np.asarray(p, float) - e[i]) - (self.theta0_rad[i] + q[i])
            distal_home = _angle(p0 - e0[i]) - self.theta0_rad[i]
            out[model.joint(ELBOWS[i]).qposadr[0]] = _wrap(distal_now - distal_home)
        return out

    def jacobian(self, q) -> np.ndarray:
        """J = ∂P/∂q (2×2), from the loop's velocity equations (module docstring)."""
        p = self.forward(q)
        e = self.elbows(q)
        dmat = np.array([p - e[0], p - e[1]])
        diag = np.empty(2)
        for i in range(2):
            t = self.theta0_rad[i] + q[i]
            diag[i] = self.proximal_m[i] * float(dmat[i] @ np.array([-math.sin(t), math.cos(t)]))
        return np.linalg.solve(dmat, np.diag(diag))

    def transmission_angle_deg(self, q) -> float:
        """Angle between the two distal links at the handle (90°: best; 0°/180°: singular)."""
        p = self.forward(q)
        e = self.elbows(q)
        d1, d2 = p - e[0], p - e[1]
        c = float(d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2)))
        return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def brake_coupling(model: mujoco.MjModel) -> np.ndarray:
    """C (m × 2): the fixed tendons `brake1` … `brakeM`'s coefficients over (j1, j2).

    Raises:
      ValueError: a brake tendon spans a joint other than j1, j2.
    """
    cols = {model.joint(name).id: k for k, name in enumerate(BASE_JOINTS)}
    rows = []
    i = 1
    while True:
        try:
            tid = model.tendon(f"brake{i}").id
        except KeyError:
            break
        row = np.zeros(2)
        adr, num = int(model.tendon_adr[tid]), int(model.tendon_num[tid])
        for w in range(adr, adr + num):
            jid = int(model.wrap_objid[w])
            if jid not in cols:
                raise ValueError(f"tendon brake{i} spans joint {model.joint(jid).name!r}, not j1/j2")
            row[cols[jid]] += model.wrap_prm[w]
        rows.append(row)
        i += 1
    return np.array(rows).reshape(len(rows), 2)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _elbow(base, p, a, b, side) -> np.ndarray:
    dvec = p - base
    r = float(np.linalg.norm(dvec))
    if r > a + b or r < abs(a - b) or r == 0.0:
        raise ValueError(f"position {tuple(p)} is out of reach")
    x = (a * a - b * b + r * r) / (2 * r)
    h = math.sqrt(max(a * a - x * x, 0.0))
    ex = dvec / r
    return base + x * ex + side * h * np.array([-ex[1], ex[0]])
