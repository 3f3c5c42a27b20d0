r"""The passive FME and force approximation for m brakes on a planar (n = 2) device.

Conventions (SPEC §4 generalized). Brake shaft rates θ̇B = C q̇ with C an m × n matrix (rows c_i:
one per brake tendon); joint torques τ_q = Cᵀ τB; handle velocity v = J q̇. Brake i alone,
applying a unit torque, gives joint torques c_iᵀ and the handle force

    R_i+ = J⁻ᵀ c_iᵀ,   R_i− = −R_i+                             (reference forces)

(for m = n = 2: R_i± = ±G⁻ᵀ e_i with G = J C⁻¹, today's `passive_haptic.control.fme`). Any brake
torques τB give F = Σ_i τB_i R_i+ = W τB with W = J⁻ᵀ Cᵀ (n × m).

Passive constraint, per brake (Karnopp): each brake may apply only one sign s_i, opposing

- in slip (|θ̇B_i| > threshold): its shaft's rate, s_i = −sign(θ̇B_i);
- in stick: the torque the hand puts on its shaft, s_i = −sign(τh_i), where

      τh = C (CᵀC)⁻¹ Jᵀ Fh                                       (the shafts' share)

  With m > n the brake torques that balance the hand (Cᵀ τ = Jᵀ Fh) are not unique: the stuck
  brakes form a statically indeterminate set. τh is the least-squares share, the one solution
  that lies in range(C), which is exactly how equally compliant brake shafts share a load
  (shaft i deflects by c_i δq, so its torque k c_i δq is in range(C)). For m = n it is the
  unique C⁻ᵀ Jᵀ Fh = Gᵀ Fh of today. A brake whose τh_i is 0 (or whose rate is exactly 0 in
  slip) has no allowed sign and contributes nothing.

Available set: the cone K = {Σ_i t_i a_i : t_i ≥ 0} spanned by the allowed rays a_i = s_i R_i+
(bounded in practice by the torque limits, not modelled here). For a planar device K is the whole
plane (the rays positively span it, e.g. P-TER with all four brakes usable in a good pose), a
half-plane, or a wedge between two extreme rays a_lo (clockwise end) and a_hi.

Regions, for a desired handle force Fd ≠ 0, with the wedge decomposition Fd = α a_lo + β a_hi:

- I (exact display): Fd in the interior of K (α > 0 and β > 0; always, if K is the plane).
  The brake torques are chosen among the many τ ≥ 0 with Σ τ_i a_i = Fd (m > n) as the ones of
  least total torque Σ τ_i: a linear program whose optimum sits at a vertex, i.e. uses at most two
  brakes; found exactly by enumerating the brake pairs (m(m−1)/2 2×2 solves). Least total
  torque leaves the most brakes released, which keeps the most directions free for the hand.
- II (approximation): exactly one of α, β positive: the ray a on that side (the boundary ray
  adjacent to Fd), Fc = a |Fd|² / (a·Fd) while a·Fd > 0 (today's scaling: Fc's component along
  Fd equals |Fd|), made by that ray's brake alone (if several brakes' rays are parallel there, the
  one with the largest |R_i|, i.e. the least torque).
- active: α ≤ 0 and β ≤ 0 (Fd in −K), or a·Fd ≤ 0, or no brake has an allowed sign: Fc = 0.

For m = n = 2 the two rays are the extreme rays and (α, β) = (s_1 τd_1, s_2 τd_2) with
τd = Gᵀ Fd, so the regions, Fc and torques are today's `fme.approximate` (tests/test_fme_m.py).
Note the rule is today's "oblique" choice, not the Euclidean projection onto K: with a wedge wider
than 90°, a force in −K is "active" although a boundary ray may be less than 90° away. One known
difference from today, on a measure-zero set: when exactly one brake has an allowed sign (the
other is in stick with τh exactly 0), today still needs Fd's oblique component on the usable
brake to be positive, where this module uses the single ray whenever a·Fd > 0. And when Fd lies
exactly on one reference ray (one brake's torque 0: the `sdof` controller builds such forces),
the display is exact either way (Fc = Fd) but rounding decides whether today's code or this
module calls it region I or II (tests/test_five_bar_runs.py bounds the difference).

Enabled subset (`ControlState.brake_enabled`, set by a controller such as `sdof`): the FME
over a subset S of the brakes. A brake outside S has no allowed sign (s_i = 0: its torque is
exactly 0), and the stuck brakes' share of the hand torque is taken over S alone,
τh_S = (C_S⁺)ᵀ Jᵀ Fh (`subset_share_matrix`: the released brakes carry nothing). With |S| = 2
that is G_Sᵀ Fh with G_S = J C_S⁻¹, so the FME of two enabled brakes is the 2-brake FME of
the device made of those two brakes.

`approximate` is the numpy reference (analysis, figures, tests); `constrain_m` is the
allocation-free fast path for the 1 kHz loop (plain floats, caller's lists), tested to agree.
"""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.control.fme import REGION_ACTIVE, REGION_I, REGION_II, REGION_NONE  # noqa: F401

_PARALLEL_RTOL = 1e-12  # |a × b| ≤ this · |a||b|: parallel rays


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


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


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


def least_torque_solution(Fd, rays, idx):
    """Non-negative t with Σ t_i a_i = Fd of least Σ t_i, over brake pairs (and single rays).

    Returns:
      (t, cost) with t an array over all m brakes (zeros where unused), or (None, inf).
    """
    Fd = np.asarray(Fd, float)
    best, cost = None, math.inf
    for k, i in enumerate(idx):
        a = rays[i]
        for j in idx[k + 1 :]:
            b = rays[j]
            den = _cross(a, b)
            if abs(den) <= _PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(b):
                continue
            x, y = _cross(Fd, b) / den, _cross(a, Fd) / den
            if x >= 0.0 and y >= 0.0 and x + y < cost:
                best, cost = (i, x, j, y), x + y
        # a single ray parallel to Fd (covers m = 1 and parallel-ray pairs)
        if abs(_cross(a, Fd)) <= _PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(Fd) and a @ Fd > 0:
            x = float(np.linalg.norm(Fd) / np.linalg.norm(a))
            if x < cost:
                best, cost = (i, x, i, 0.0), x
    if best is None:
        return None, math.inf
    t = np.zeros(len(rays))
    t[best[0]] += best[1]
    t[best[2]] += best[3]
    return t, cost


def approximate(Fd, J, C, shaft_rate, hand_force, stick_threshold, enabled=None):
    """Passive constraint and force approximation for m brakes (module docstring).

    Args:
      Fd: desired handle force (2,), N.
      J: handle Jacobian (2 × 2) at the present pose.
      C: coupling (m × 2).
      shaft_rate: brake shaft rates θ̇B = C q̇ (m,), rad/s.
      hand_force: the hand's force on the handle (2,), N.
      stick_threshold: |θ̇B_i| at or below which brake i is in stick, rad/s.
      enabled: (m,) booleans, the brakes the FME may use (default: all; module docstring).

    Returns:
      (region, Fc, tau, signs): region code, displayable force Fc (2,), the brake torques τB
      (m,) with Σ τB_i R_i+ = Fc, and the allowed signs s (m,).
    """
    R = reference_forces(J, C)
    if enabled is None:
        tau_hand = hand_shaft_torques(J, C, hand_force)
    else:
        P = subset_share_matrix(C, enabled)
        tau_hand = P @ (np.asarray(J, float).T @ np.asarray(hand_force, float))
    signs = allowed_signs(shaft_rate, tau_hand, stick_threshold)
    if enabled is not None:
        signs = np.where(np.asarray(enabled, bool), signs, 0.0)
    return approximate_from_signs(Fd, R, signs)


def constrain_m(fdx, fdy, rx, ry, w, share, tqx, tqy, threshold, tau_out, ax, ay, enabled=None):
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
                return _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry)
            if alpha > 0.0:
                cand = lo
            elif beta > 0.0:
                cand = hi
            else:
                return REGION_ACTIVE, 0.0, 0.0
        else:
            # single direction or half-plane: the general reference handles these rare cases
            region, fc, tau, _ = _fallback(fdx, fdy, rx, ry, ax, ay)
            for i in range(m):
                tau_out[i] = tau[i]
            return region, fc[0], fc[1]
    else:
        return _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry)  # the cone is the plane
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


def _exact(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry):
    """Least total torque over the pairs (and single rays) of the non-zero rays `nz` (|a|: nr)."""
    best = -1
    cost = math.inf
    bx = by = 0.0
    bj = -1
    nf = math.hypot(fdx, fdy)
    rtol = _PARALLEL_RTOL
    n = len(nz)
    for k in range(n):
        i = nz[k]
        a_x, a_y = ax[i], ay[i]
        ta = rtol * nr[i]
        cross_a = a_x * fdy - a_y * fdx
        for kk in range(k + 1, n):
            j = nz[kk]
            b_x, b_y = ax[j], ay[j]
            den = a_x * b_y - a_y * b_x
            if abs(den) <= ta * nr[j]:
                continue
            x = (fdx * b_y - fdy * b_x) / den
            if x < 0.0:
                continue
            y = cross_a / den
            if y >= 0.0 and x + y < cost:
                cost, best, bj, bx, by = x + y, i, j, x, y
        if abs(cross_a) <= ta * nf and a_x * fdx + a_y * fdy > 0.0:
            x = nf / nr[i]
            if x < cost:
                cost, best, bj, bx, by = x, i, -1, x, 0.0
    if best < 0:  # rounding at the cone's edge: nothing exact
        return REGION_ACTIVE, 0.0, 0.0
    tau_out[best] = bx if ax[best] * rx[best] + ay[best] * ry[best] > 0.0 else -bx
    if bj >= 0:
        tau_out[bj] = by if ax[bj] * rx[bj] + ay[bj] * ry[bj] > 0.0 else -by
    return REGION_I, fdx, fdy


def _fallback(fdx, fdy, rx, ry, ax, ay):
    """The rare degenerate cones, through the numpy reference (rays already signed)."""
    R = np.column_stack([rx, ry])
    signs = np.array(
        [
            0.0 if (x == 0.0 and y == 0.0) else (1.0 if x * r1 + y * r2 > 0 else -1.0)
            for x, y, r1, r2 in zip(ax, ay, rx, ry)
        ]
    )
    return approximate_from_signs(np.array([fdx, fdy]), R, signs)


def approximate_from_signs(Fd, R, signs):
    """The cone logic of `approximate` for given reference forces R (m × 2) and signs (m,)."""
    Fd = np.asarray(Fd, float)
    m = R.shape[0]
    rays = R * signs[:, None]
    idx = [i for i in range(m) if signs[i] != 0.0 and np.any(rays[i])]
    none = (REGION_ACTIVE, np.zeros(2), np.zeros(m), signs)
    if not Fd.any():
        return REGION_NONE, np.zeros(2), np.zeros(m), signs
    if not idx:
        return none
    ext = _extreme_rays(rays, idx)
    if ext is None:
        t, _ = least_torque_solution(Fd, rays, idx)
        return REGION_I, Fd.copy(), t * signs, signs
    lo, hi = ext
    a, b = rays[lo], rays[hi]
    den = _cross(a, b)
    if lo == hi or abs(den) <= _PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(b):
        if lo != hi and a @ b < 0:
            if _cross(a, Fd) > 0:
                t, _ = least_torque_solution(Fd, rays, idx)
                if t is not None:
                    return REGION_I, Fd.copy(), t * signs, signs
            cand = lo if a @ Fd >= b @ Fd else hi
        else:
            cand = lo
    else:
        alpha, beta = _cross(Fd, b) / den, _cross(a, Fd) / den
        if alpha > 0.0 and beta > 0.0:
            t, _ = least_torque_solution(Fd, rays, idx)
            return REGION_I, Fd.copy(), t * signs, signs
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
    return REGION_II, ray * scale, tau, signs
