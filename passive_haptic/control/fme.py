r"""Kinematics, the passive FME and the passive constraint (SPEC §4).

Conventions. Joint angles q = (θ1, θ2), θ2 relative to link 1. Brake shaft angles θB = C q.
The handle velocity is v = J q̇ = G θ̇B with

    G = J C⁻¹,

and brake torques and handle forces relate by τB = Gᵀ F (power: F·v = τB·θ̇B). The reference
force of brake i is the handle force when brake i alone applies a unit torque,

    R_i± = ± G⁻ᵀ e_i,

and the FME is the ellipse {F : ‖Gᵀ F‖ ≤ 1}. With C = I (brakes on the joints) G = J: the case of
the paper's Figs. 2–3.

Passive constraint (Karnopp, paper Eq. 1), per brake i, for the desired brake torque
τd_i = (Gᵀ Fd)_i: in slip (|θ̇B_i| > threshold) τd_i is realizable iff τd_i θ̇B_i < 0; in stick iff
τd_i τh_i < 0, τh = Gᵀ Fh the hand's torque on the shafts. Unrealizable brakes are released.
All realizable: region I, Fc = Fd. Some: region II, R = G⁻ᵀ τ_masked scaled to
Fc = R |Fd|² / (R·Fd) while R·Fd > 0. None, or R·Fd ≤ 0: active, Fc = 0.

The functions come twice: `constrain` works on Python floats for the 1 kHz loop (closed-form
2×2 algebra, no allocation); the numpy functions serve analysis, figures and tests, which check
that the two agree.
"""

from __future__ import annotations

import math

import numpy as np

REGION_NONE = 0  # no desired force
REGION_I = 1  # displayed exactly
REGION_II = 2  # approximated by the brakes that can act
REGION_ACTIVE = 3  # nothing displayable
REGION_NAMES = {REGION_NONE: "none", REGION_I: "I", REGION_II: "II", REGION_ACTIVE: "active"}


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


def force_map(q, l1, l2, coupling):
    """G = J C⁻¹: brake shaft rates to handle velocity."""
    return jacobian(q, l1, l2) @ np.linalg.inv(coupling)


def reference_forces(G):
    """The four reference forces {"R1+": ..., "R1-": ..., "R2+": ..., "R2-": ...}."""
    Ginv_T = np.linalg.inv(G).T
    out = {}
    for i in range(2):
        out[f"R{i + 1}+"] = Ginv_T[:, i].copy()
        out[f"R{i + 1}-"] = -Ginv_T[:, i]
    return out


def realizable(tau_d, shaft_rate, tau_hand, stick_threshold):
    """Per-brake passive constraint (Eq. 1): True where τd_i can be displayed."""
    tau_d, shaft_rate, tau_hand = map(np.asarray, (tau_d, shaft_rate, tau_hand))
    slip = np.abs(shaft_rate) > stick_threshold
    return np.where(slip, tau_d * shaft_rate < 0.0, tau_d * tau_hand < 0.0)


def approximate(Fd, G, shaft_rate, hand_force, stick_threshold):
    """Passive constraint and force approximation for one desired force.

    Args:
      Fd: desired handle force (2,), N.
      G: the force map J C⁻¹ (2×2).
      shaft_rate: brake shaft rates θ̇B (2,), rad/s.
      hand_force: the hand's force on the handle (2,), N (stick-mode directions).
      stick_threshold: |θ̇B_i| at or below which brake i is in stick mode, rad/s.

    Returns:
      (region, Fc, mask): the region code, the displayable force Fc (2,) and the per-brake
      realizability mask.
    """
    Fd = np.asarray(Fd, dtype=float)
    if not Fd.any():
        return REGION_NONE, np.zeros(2), np.zeros(2, dtype=bool)
    tau_d = G.T @ Fd
    mask = realizable(tau_d, shaft_rate, G.T @ np.asarray(hand_force, float), stick_threshold)
    if mask.all():
        return REGION_I, Fd.copy(), mask
    if not mask.any():
        return REGION_ACTIVE, np.zeros(2), mask
    R = np.linalg.solve(G.T, np.where(mask, tau_d, 0.0))
    along = R @ Fd
    if along <= 0.0:
        return REGION_ACTIVE, np.zeros(2), mask
    return REGION_II, R * (Fd @ Fd) / along, mask


def approximation_angle_deg(Fd, Fc):
    """Angle between Fd and Fc in degrees (nan where either is zero)."""
    Fd, Fc = np.asarray(Fd, float), np.asarray(Fc, float)
    nd, nc = np.linalg.norm(Fd, axis=-1), np.linalg.norm(Fc, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.sum(Fd * Fc, axis=-1) / (nd * nc)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def constrain(fdx, fdy, g11, g12, g21, g22, w1, w2, fhx, fhy, threshold):
    """Scalar fast path of `approximate` for the control loop.

    G = [[g11, g12], [g21, g22]]; (w1, w2) the shaft rates; (fhx, fhy) the hand force.

    Returns:
      (region, fcx, fcy, tau1, tau2): region code, displayable force and the brake torques
      Gᵀ Fc that make it.
    """
    if fdx == 0.0 and fdy == 0.0:
        return REGION_NONE, 0.0, 0.0, 0.0, 0.0
    t1 = g11 * fdx + g21 * fdy
    t2 = g12 * fdx + g22 * fdy
    if w1 > threshold or w1 < -threshold:
        ok1 = t1 * w1 < 0.0
    else:
        ok1 = t1 * (g11 * fhx + g21 * fhy) < 0.0
    if w2 > threshold or w2 < -threshold:
        ok2 = t2 * w2 < 0.0
    else:
        ok2 = t2 * (g12 * fhx + g22 * fhy) < 0.0
    if ok1 and ok2:
        return REGION_I, fdx, fdy, t1, t2
    if not (ok1 or ok2):
        return REGION_ACTIVE, 0.0, 0.0, 0.0, 0.0
    if not ok1:
        t1 = 0.0
    else:
        t2 = 0.0
    # R = G^-T tau: solve [[g11, g21], [g12, g22]] R = tau.
    det = g11 * g22 - g12 * g21
    if det == 0.0:  # a singular pose (e.g. an encoder reading q2 = 0 exactly): no R to scale
        return REGION_ACTIVE, 0.0, 0.0, 0.0, 0.0
    rx = (g22 * t1 - g21 * t2) / det
    ry = (g11 * t2 - g12 * t1) / det
    along = rx * fdx + ry * fdy
    if along <= 0.0:
        return REGION_ACTIVE, 0.0, 0.0, 0.0, 0.0
    scale = (fdx * fdx + fdy * fdy) / along
    return REGION_II, rx * scale, ry * scale, t1 * scale, t2 * scale


# Vectorized FME geometry (traces, figures, analysis): the one source of the quadrants.
QUADRANT_SIGNS = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))  # sign(τ1), sign(τ2)
FME_ARC_POINTS = 12  # points per quarter arc of an FME outline


def quadrant_torques(tau_max: float) -> np.ndarray:
    """(4, FME_ARC_POINTS + 2, 2) closed outlines of the four quadrants of the brake-torque disk
    ‖τ‖ ≤ tau_max; quadrant q has sign(τ_i) = QUADRANT_SIGNS[q][i]."""
    out = np.zeros((4, FME_ARC_POINTS + 2, 2))
    phi = np.linspace(0.0, math.pi / 2, FME_ARC_POINTS)
    for i, (s1, s2) in enumerate(QUADRANT_SIGNS):
        out[i, 1:-1] = tau_max * np.column_stack([s1 * np.cos(phi), s2 * np.sin(phi)])
    return out


def jacobians(q: np.ndarray, l1: float, l2: float) -> np.ndarray:
    """(n, 2, 2) handle Jacobians for joint angles q (n, 2); rows as `fme.jacobian`."""
    a = q[:, 0] + q[:, 1]
    s1, c1, s12, c12 = np.sin(q[:, 0]), np.cos(q[:, 0]), np.sin(a), np.cos(a)
    J = np.empty((len(q), 2, 2))
    J[:, 0, 0], J[:, 0, 1] = -l1 * s1 - l2 * s12, -l2 * s12
    J[:, 1, 0], J[:, 1, 1] = l1 * c1 + l2 * c12, l2 * c12
    return J


def available_signs(
    G: np.ndarray, shaft_rate: np.ndarray, hand_force: np.ndarray, stick_threshold: float
) -> np.ndarray:
    """(n, 2) brake torque signs the passive constraint allows (Eq. 1): opposite to the shaft
    rate when slipping, opposite to the hand's torque Gᵀ Fh on the shaft when stuck (−1 when
    that is zero). G (n, 2, 2), shaft_rate and hand_force (n, 2)."""
    tau_hand = np.einsum("nji,nj->ni", G, hand_force)
    ref = np.where(np.abs(shaft_rate) > stick_threshold, shaft_rate, tau_hand)
    return np.where(ref >= 0.0, -1.0, 1.0)


def quadrant_index(signs: np.ndarray) -> np.ndarray:
    """Index into QUADRANT_SIGNS for sign pairs (n, 2)."""
    code = (signs[:, 0] > 0).astype(int) + 2 * (signs[:, 1] > 0).astype(int)
    return np.array([0, 1, 3, 2])[code]  # (−,−) (+,−) (−,+) (+,+) → QUADRANT_SIGNS order
