r"""The passive FME and force approximation for m ≥ 2 brakes on a planar device (SPEC §4).

One module for every device: the paper's two-brake form is its m = 2 case, and for m > 2 the
torque split is chosen with the brake torque limit in mind.

Conventions. Joint angles q (n = 2 base joints); brake shaft rates θ̇B = C q̇ with C m × 2 (rows
c_i: one per brake tendon); joint torques τ_q = Cᵀ τB; handle velocity v = J q̇. Brake i alone,
applying a unit torque, gives the handle force (its reference force)

    R_i+ = J⁻ᵀ c_iᵀ,   R_i− = −R_i+,

and any brake torques τB give F = Σ_i τB_i R_i+ = W τB with W = J⁻ᵀ Cᵀ (2 × m).

**m = 2: the paper's form.** C is invertible, G = J C⁻¹ maps shaft rates to handle velocity
(v = G θ̇B), τB = Gᵀ F, R_i± = ±G⁻ᵀ e_i, and the FME is the ellipse {F : ‖Gᵀ F‖ ≤ 1} (with
C = I, G = J: the paper's Figs. 2–3). Passive constraint (Karnopp, paper Eq. 1), per brake i,
for the desired torque τd_i = (Gᵀ Fd)_i: in slip (|θ̇B_i| > threshold) τd_i is realizable iff
τd_i θ̇B_i < 0; in stick iff τd_i τh_i < 0, τh = Gᵀ Fh the hand's torque on the shafts.
Unrealizable brakes are released. All realizable: region I, Fc = Fd. Some: region II,
R = G⁻ᵀ τ_masked scaled to Fc = R |Fd|² / (R·Fd) while R·Fd > 0. None, or R·Fd ≤ 0: active,
Fc = 0. `approximate_two` (numpy) and `constrain_two` (floats, the 1 kHz loop) are this form;
`approximate` with m = 2 and every brake enabled is `approximate_two`.

**m brakes: the cone.** Each brake may apply only one sign s_i, opposing

- in slip: its shaft's rate, s_i = −sign(θ̇B_i);
- in stick: the torque the hand puts on its shaft, s_i = −sign(τh_i), where

      τh = C (CᵀC)⁻¹ Jᵀ Fh                                       (the shafts' share)

  With m > 2 the brake torques that balance the hand (Cᵀ τ = Jᵀ Fh) are not unique: τh is
  the least-squares share, the one solution in range(C), which is how equally compliant brake
  shafts share a load. For m = 2 it is the unique C⁻ᵀ Jᵀ Fh = Gᵀ Fh. A brake whose τh_i is 0
  (or whose rate is exactly 0 in slip) has no allowed sign and contributes nothing.

The available set is the cone K = {Σ_i x_i a_i : x_i ≥ 0} of the allowed rays a_i = s_i R_i+:
the whole plane (the rays positively span it), a half-plane, or a wedge between two extreme
rays a_lo (clockwise end) and a_hi. For Fd ≠ 0, with the wedge decomposition
Fd = α a_lo + β a_hi:

- I (exact display): Fd in the interior of K (α > 0 and β > 0; always, if K is the plane);
- II (approximation): exactly one of α, β positive: the ray a on that side,
  Fc = a |Fd|² / (a·Fd) while a·Fd > 0 (Fc's component along Fd equals |Fd|), made by that
  ray's brake alone (of parallel rays there, the longest: the least torque);
- active: α ≤ 0 and β ≤ 0 (Fd in −K), or a·Fd ≤ 0, or no brake has an allowed sign: Fc = 0.

For m = 2 the two rays are the extreme rays and (α, β) = (s_1 τd_1, s_2 τd_2), which is the
paper's rule (the cone fast path `constrain` is tested equal to the paper's form on random
samples, tests/test_fme_m.py). The rule is the paper's "oblique" choice, not the Euclidean projection onto K.

**The torque split (m > 2) and the limit.** In region I with m > 2 many brake torques make Fd
(W has a null space); `passive_haptic.control.torque_split` chooses them: the split of least
total torque, or, where that asks a brake for more than the limit τ̄ = brake_max_torque_N_m
and another split keeps every brake within τ̄, the split of least peak torque (its docstring
has the math). The plain pseudo-inverse W⁺ Fd would ignore both the passive signs and τ̄. For
m = 2 the split is unique: τ̄ changes nothing.

Enabled subset (`ControlState.brake_enabled`, set by a controller such as `sdof`): the FME over
a subset S of the brakes. A brake outside S has no allowed sign (its torque is exactly 0), and
the stuck brakes' share of the hand torque is taken over S alone, τh_S = (C_S⁺)ᵀ Jᵀ Fh
(`subset_share_matrix`). With |S| = 2 that is G_Sᵀ Fh with G_S = J C_S⁻¹: the FME of two
enabled brakes is the 2-brake FME of the device made of those two brakes.

`approximate` / `approximate_two` are the numpy references (analysis, figures, tests);
`constrain` / `constrain_two` the allocation-free fast paths for the 1 kHz loop (plain floats,
caller's lists), tested to agree. The arm's kinematics (J(q), P(q)) live in
`passive_haptic.device.arm_2r`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from passive_haptic.control.torque_split import PARALLEL_RTOL as _PARALLEL_RTOL
from passive_haptic.control.torque_split import cross as _cross
from passive_haptic.control.torque_split import exact_split, least_peak_split_reference, least_torque_solution
from passive_haptic.device.arm_2r import jacobian

REGION_NONE = 0  # no desired force
REGION_I = 1  # displayed exactly
REGION_II = 2  # approximated by the brakes that can act
REGION_ACTIVE = 3  # nothing displayable
REGION_NAMES = {REGION_NONE: "none", REGION_I: "I", REGION_II: "II", REGION_ACTIVE: "active"}


class Approximation(NamedTuple):
    """What `approximate` returns.

    Attributes:
      region: the region code (REGION_*).
      force: the displayable force Fc (2,), N.
      torque: the brake torques τB (m,), N·m, with Σ τB_i R_i+ = Fc.
      signs: the allowed signs s (m,) in {−1, 0, +1}.
    """

    region: int
    force: np.ndarray
    torque: np.ndarray
    signs: np.ndarray


# -- the paper's two-brake form ---------------------------------------------------------------


def force_map(q, l1, l2, coupling):
    """G = J C⁻¹ of the arm at joint angles q: brake shaft rates to handle velocity."""
    return jacobian(q, l1, l2) @ np.linalg.inv(coupling)


def reference_forces_two(G):
    """The paper's four reference forces {"R1+": ..., "R1-": ..., "R2+": ..., "R2-": ...}
    (R_i± = ±G⁻ᵀ e_i) of a two-brake device with force map G."""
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


def approximate_two(Fd, G, shaft_rate, hand_force, stick_threshold):
    """The paper's passive constraint and force approximation, two brakes, one desired force.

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
    region, fc, _, mask = _two_brakes(Fd, G, shaft_rate, hand_force, stick_threshold)
    return region, fc, mask


def _two_brakes(Fd, G, shaft_rate, hand_force, stick_threshold):
    """`approximate_two` with the brake torques τB = Gᵀ Fc: (region, Fc, τB, mask)."""
    Fd = np.asarray(Fd, dtype=float)
    if not Fd.any():
        return REGION_NONE, np.zeros(2), np.zeros(2), np.zeros(2, dtype=bool)
    tau_d = G.T @ Fd
    mask = realizable(tau_d, shaft_rate, G.T @ np.asarray(hand_force, float), stick_threshold)
    if mask.all():
        return REGION_I, Fd.copy(), tau_d, mask
    if not mask.any():
        return REGION_ACTIVE, np.zeros(2), np.zeros(2), mask
    tau = np.where(mask, tau_d, 0.0)
    R = np.linalg.solve(G.T, tau)
    along = R @ Fd
    if along <= 0.0:
        return REGION_ACTIVE, np.zeros(2), np.zeros(2), mask
    return REGION_II, R * (Fd @ Fd) / along, tau * (Fd @ Fd) / along, mask


def approximation_angle_deg(Fd, Fc):
    """Angle between Fd and Fc in degrees (nan where either is zero)."""
    Fd, Fc = np.asarray(Fd, float), np.asarray(Fc, float)
    nd, nc = np.linalg.norm(Fd, axis=-1), np.linalg.norm(Fc, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.sum(Fd * Fc, axis=-1) / (nd * nc)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def constrain_two(fdx, fdy, g11, g12, g21, g22, w1, w2, fhx, fhy, threshold):
    """Scalar fast path of `approximate_two` for the control loop.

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


# -- m brakes ------------------------------------------------------------------------------------


def reference_forces(J, C) -> np.ndarray:
    """R_i+ = J⁻ᵀ c_iᵀ for each brake, as rows (m × 2); R_i− = −R_i+.

    Args:
      J: handle Jacobian ∂x/∂q (2 × 2).
      C: coupling (m × 2), θB = C q.
    """
    C = np.atleast_2d(np.asarray(C, float))
    return np.linalg.solve(np.asarray(J, float).T, C.T).T


def share_matrix(C) -> np.ndarray:
    """P = C (CᵀC)⁻¹ (m × 2): τh = P Jᵀ Fh, the shafts' least-squares share of the hand's joint
    torques (module docstring). Constant for a device: compute it once."""
    C = np.atleast_2d(np.asarray(C, float))
    return C @ np.linalg.inv(C.T @ C)


def subset_share_matrix(C, enabled) -> np.ndarray:
    """The share matrix (m × 2) of the enabled brakes only: rows of S = {i : enabled[i]} are
    those of (C_S⁺)ᵀ (= C_S (C_SᵀC_S)⁻¹ when C_S has rank 2; C_S⁻ᵀ for |S| = 2), the other
    rows 0. All enabled: exactly `share_matrix(C)`.

    Args:
      C: coupling (m × 2).
      enabled: (m,) booleans.
    """
    C = np.atleast_2d(np.asarray(C, float))
    enabled = np.asarray(enabled, bool)
    if enabled.all():
        return share_matrix(C)
    P = np.zeros_like(C)
    if enabled.any():
        P[enabled] = np.linalg.pinv(C[enabled]).T
    return P


def hand_shaft_torques(J, C, hand_force) -> np.ndarray:
    """τh = C (CᵀC)⁻¹ Jᵀ Fh (m,): the torque the hand puts on each brake shaft."""
    return share_matrix(C) @ (np.asarray(J, float).T @ np.asarray(hand_force, float))


def allowed_signs(shaft_rate, tau_hand, stick_threshold) -> np.ndarray:
    """s_i ∈ {−1, 0, +1}: the sign of torque brake i may apply (0: none)."""
    shaft_rate, tau_hand = np.asarray(shaft_rate, float), np.asarray(tau_hand, float)
    slip = np.abs(shaft_rate) > stick_threshold
    return np.where(slip, -np.sign(shaft_rate), -np.sign(tau_hand))


def _extreme_rays(rays, idx):
    """(lo, hi) indices of the cone's clockwise and counter-clockwise boundary rays, or None if
    the rays positively span the plane. Parallel duplicates: the longest ray wins."""

    def is_lo(i):
        a = rays[i]
        for j in idx:
            c = _cross(a, rays[j])
            if c < -_PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(rays[j]):
                return False
        return True

    def is_hi(i):
        a = rays[i]
        for j in idx:
            c = _cross(rays[j], a)
            if c < -_PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(rays[j]):
                return False
        return True

    def longest(cands):
        # among parallel candidates (same direction), the largest |R|
        best = max(cands, key=lambda i: np.linalg.norm(rays[i]))
        same = [i for i in cands if rays[i] @ rays[best] > 0]
        return max(same, key=lambda i: np.linalg.norm(rays[i]))

    los = [i for i in idx if is_lo(i)]
    his = [i for i in idx if is_hi(i)]
    if not los or not his:
        return None
    lo, hi = longest(los), longest(his)
    if len(los) > 1 and any(rays[i] @ rays[lo] < 0 for i in los):
        # antiparallel rays on both ends: a half-plane; lo is the one with the others ccw of it
        lo = next(i for i in los if all(_cross(rays[i], rays[j]) >= 0 or rays[i] @ rays[j] > 0 for j in idx))
    return lo, hi


def approximate(
    Fd, J, C, shaft_rate, hand_force, stick_threshold, enabled=None, torque_limit_N_m=math.inf
) -> Approximation:
    """Passive constraint and force approximation for m brakes (module docstring).

    With m = 2 and every brake enabled this is the paper's form, `approximate_two` with
    G = J C⁻¹.

    Args:
      Fd: desired handle force (2,), N.
      J: handle Jacobian (2 × 2) at the present pose.
      C: coupling (m × 2).
      shaft_rate: brake shaft rates θ̇B = C q̇ (m,), rad/s.
      hand_force: the hand's force on the handle (2,), N.
      stick_threshold: |θ̇B_i| at or below which brake i is in stick, rad/s.
      enabled: (m,) booleans, the brakes the FME may use (default: all; module docstring).
      torque_limit_N_m: τ̄, the brake torque limit the split keeps to where it can (m > 2).

    Returns:
      `Approximation` (region, Fc, τB, signs): region code, displayable force Fc (2,), the
      brake torques τB (m,) with Σ τB_i R_i+ = Fc, and the allowed signs s (m,).
    """
    C = np.atleast_2d(np.asarray(C, float))
    J = np.asarray(J, float)
    if enabled is None:
        tau_hand = hand_shaft_torques(J, C, hand_force)
    else:
        P = subset_share_matrix(C, enabled)
        tau_hand = P @ (J.T @ np.asarray(hand_force, float))
    signs = allowed_signs(shaft_rate, tau_hand, stick_threshold)
    if enabled is not None:
        signs = np.where(np.asarray(enabled, bool), signs, 0.0)
    if C.shape[0] == 2 and (enabled is None or all(enabled)):
        G = J @ np.linalg.inv(C)
        region, fc, tau, _ = _two_brakes(Fd, G, shaft_rate, hand_force, stick_threshold)
        return Approximation(region, fc, tau, signs)
    return approximate_from_signs(Fd, reference_forces(J, C), signs, torque_limit_N_m)


def constrain(
    fdx, fdy, rx, ry, w, share, tqx, tqy, threshold, tau_out, ax, ay, enabled=None, tau_max=math.inf
):
    """Allocation-free fast path of `approximate` for the control loop (plain floats).

    Args:
      fdx, fdy: desired force, N.
      rx, ry: lists of the reference forces R_i+ (length m), this tick's.
      w: list of shaft rates θ̇B_i, rad/s.
      share: list of (p_i1, p_i2), the rows of `share_matrix(C)` (constant).
      tqx, tqy: Jᵀ Fh, the hand's joint torques, N·m.
      threshold: stick threshold, rad/s.
      tau_out: list of length m, overwritten with the brake torques.
      ax, ay: scratch lists of length m (the signed rays).
      enabled: None (every brake), or a list of m booleans: a disabled brake gets no allowed
        sign, so its torque is exactly 0 (pass `subset_share_matrix(C, enabled)` as `share`).
      tau_max: τ̄, the brake torque limit the split keeps to where it can (m > 2).

    Returns:
      (region, fcx, fcy).
    """
    m = len(rx)
    for i in range(m):
        tau_out[i] = 0.0
    if fdx == 0.0 and fdy == 0.0:
        return REGION_NONE, 0.0, 0.0
    hypot = math.hypot
    rtol = _PARALLEL_RTOL
    nz = []  # the brakes with a non-zero signed ray, in order
    nr = [0.0] * m  # |a_i|, computed once (the tolerances below reuse them)
    for i in range(m):
        wi = w[i]
        if enabled is not None and not enabled[i]:
            s = 0.0
        elif wi > threshold or wi < -threshold:
            s = -1.0 if wi > 0.0 else 1.0
        else:
            p = share[i]
            th = p[0] * tqx + p[1] * tqy
            s = -1.0 if th > 0.0 else (1.0 if th < 0.0 else 0.0)
        xi = ax[i] = s * rx[i]
        yi = ay[i] = s * ry[i]
        if s != 0.0 and (xi != 0.0 or yi != 0.0):
            nz.append(i)
            nr[i] = hypot(xi, yi)
    if not nz:
        return REGION_ACTIVE, 0.0, 0.0
    # extreme rays: lo has every other ray counter-clockwise of it (or parallel), hi clockwise
    lo = hi = -1
    for i in nz:
        xi, yi = ax[i], ay[i]
        ti = rtol * nr[i]
        ok_lo = ok_hi = True
        for j in nz:
            if j == i:
                continue
            c = xi * ay[j] - yi * ax[j]
            tol = ti * nr[j]
            if c < -tol:
                ok_lo = False
                if not ok_hi:
                    break
            if c > tol:
                ok_hi = False
                if not ok_lo:
                    break
        if ok_lo and (lo < 0 or _longer_same(ax, ay, i, lo)):
            lo = i
        if ok_hi and (hi < 0 or _longer_same(ax, ay, i, hi)):
            hi = i
    if lo >= 0 and hi >= 0:
        a_x, a_y, b_x, b_y = ax[lo], ay[lo], ax[hi], ay[hi]
        den = a_x * b_y - a_y * b_x
        if lo != hi and abs(den) > rtol * nr[lo] * nr[hi]:
            alpha = (fdx * b_y - fdy * b_x) / den
            beta = (a_x * fdy - a_y * fdx) / den
            if alpha > 0.0 and beta > 0.0:
                return _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry, tau_max)
            if alpha > 0.0:
                cand = lo
            elif beta > 0.0:
                cand = hi
            else:
                return REGION_ACTIVE, 0.0, 0.0
        else:
            # single direction or half-plane: the general reference handles these rare cases
            region, fc, tau, _ = _fallback(fdx, fdy, rx, ry, ax, ay, tau_max)
            for i in range(m):
                tau_out[i] = tau[i]
            return region, fc[0], fc[1]
    else:
        return _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry, tau_max)  # the cone is the plane
    along = ax[cand] * fdx + ay[cand] * fdy
    if along <= 0.0:
        return REGION_ACTIVE, 0.0, 0.0
    scale = (fdx * fdx + fdy * fdy) / along
    # signed torque: the ray is s R+, so τ = s · scale; s = ray·R+ / |R+|² (±1)
    s = 1.0 if ax[cand] * rx[cand] + ay[cand] * ry[cand] > 0.0 else -1.0
    tau_out[cand] = s * scale
    return REGION_II, ax[cand] * scale, ay[cand] * scale


def _longer_same(ax, ay, i, j) -> bool:
    """Ray i replaces candidate j: same direction and longer."""
    return (
        ax[i] * ax[j] + ay[i] * ay[j] > 0.0 and ax[i] * ax[i] + ay[i] * ay[i] > ax[j] * ax[j] + ay[j] * ay[j]
    )


def _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry, tau_max):
    """Region I by `torque_split.exact_split`, or active where rounding at the cone's edge
    leaves no exact split."""
    if exact_split(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry, tau_max):
        return REGION_I, fdx, fdy
    return REGION_ACTIVE, 0.0, 0.0


def _fallback(fdx, fdy, rx, ry, ax, ay, tau_max):
    """The rare degenerate cones, through the numpy reference (rays already signed)."""
    R = np.column_stack([rx, ry])
    signs = np.array(
        [
            0.0 if (x == 0.0 and y == 0.0) else (1.0 if x * r1 + y * r2 > 0 else -1.0)
            for x, y, r1, r2 in zip(ax, ay, rx, ry)
        ]
    )
    return approximate_from_signs(np.array([fdx, fdy]), R, signs, tau_max)


def approximate_from_signs(Fd, R, signs, torque_limit_N_m=math.inf) -> Approximation:
    """The cone logic of `approximate` for given reference forces R (m × 2) and signs (m,),
    the split kept within `torque_limit_N_m` where it can be (module docstring)."""
    Fd = np.asarray(Fd, float)
    m = R.shape[0]
    rays = R * signs[:, None]
    idx = [i for i in range(m) if signs[i] != 0.0 and np.any(rays[i])]
    none = Approximation(REGION_ACTIVE, np.zeros(2), np.zeros(m), signs)
    if not Fd.any():
        return Approximation(REGION_NONE, np.zeros(2), np.zeros(m), signs)
    if not idx:
        return none

    def exact():
        t, _ = least_torque_solution(Fd, rays, idx)
        if t is None:  # rounding at the cone's edge: nothing exact
            return none
        if t.max() > torque_limit_N_m and len(idx) > 2:
            peak, x = least_peak_split_reference(
                float(Fd[0]), float(Fd[1]), list(rays[:, 0]), list(rays[:, 1]), idx
            )
            if x is not None and peak <= torque_limit_N_m:
                t = np.asarray(x)
        return Approximation(REGION_I, Fd.copy(), t * signs, signs)

    ext = _extreme_rays(rays, idx)
    if ext is None:
        return exact()
    lo, hi = ext
    a, b = rays[lo], rays[hi]
    den = _cross(a, b)
    if lo == hi or abs(den) <= _PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(b):
        if lo != hi and a @ b < 0:
            if _cross(a, Fd) > 0:
                t, _ = least_torque_solution(Fd, rays, idx)
                if t is not None:
                    return exact()
            cand = lo if a @ Fd >= b @ Fd else hi
        else:
            cand = lo
    else:
        alpha, beta = _cross(Fd, b) / den, _cross(a, Fd) / den
        if alpha > 0.0 and beta > 0.0:
            return exact()
        if alpha > 0.0:
            cand = lo
        elif beta > 0.0:
            cand = hi
        else:
            return none
    ray = rays[cand]
    along = float(ray @ Fd)
    if along <= 0.0:
        return none
    scale = float(Fd @ Fd) / along
    tau = np.zeros(m)
    tau[cand] = signs[cand] * scale
    return Approximation(REGION_II, ray * scale, tau, signs)


# Vectorized FME geometry of a two-brake device (traces, figures): the one source of the quadrants.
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
