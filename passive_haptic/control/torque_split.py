r"""The torque split of an exactly displayable force over m > 2 brakes, with the brake torque
limit in mind (the null-space choice of `passive_haptic.control.force_approximation`).

Notation as there: reference forces R_i+ = J⁻ᵀ c_iᵀ, W = [R_1+ … R_m+] (2 × m), allowed signs
s_i, rays a_i = s_i R_i+.

In region I (Fd inside the cone K of the allowed rays a_i = s_i R_i+) the exact splits are
the polytope

    T(Fd) = {τ : W τ = Fd, s_i τ_i ≥ 0}

of dimension m − 2 (W's null space). The plain pseudo-inverse τ⁺ = W⁺ Fd (the least-norm
split, = Gᵀ Fd with G = J C⁺) ignores both the signs and the limit τ̄ = brake_max_torque_N_m:
it spreads the torque by the rays' lengths, so a brake whose ray is nearly useless for Fd can be
asked for more than τ̄ while others idle, and clipping it at τ̄ displays a different force. Here:

1. the split of least total torque Σ|τ_i| (a linear program whose optimum sits at a vertex of
   T(Fd), i.e. uses at most two brakes: found exactly by enumerating the brake pairs, m(m−1)/2
   2×2 solves). It leaves the most brakes released (the most directions free for the hand);
2. if that split asks some brake for more than τ̄, the split of least peak torque instead:
   with x_i = s_i τ_i ≥ 0,

       t* = min t   s.t.   Σ_i x_i a_i = Fd,   0 ≤ x_i ≤ t.

   An LP in (x, t) with m + 1 unknowns and 2 equations: at a vertex at least m − 1 of the x_i
   sit at a bound (0 or t; not both, since t > 0). So every optimum is found by enumerating the
   brake f left free and the set A of the others at the bound t (the rest 0), and solving the
   2×2 system t Σ_{i∈A} a_i + x_f a_f = Fd for (t, x_f), kept when t > 0 and 0 ≤ x_f ≤ t
   (and t Σ_A a_i = Fd with no brake free): m 2^(m−1) solves (32 for four brakes), on the ticks
   that need it only. Geometrically t* is the gauge of the zonogon Z = {Σ x_i a_i : 0 ≤ x_i ≤ 1}
   at Fd: Fd is displayable within the limit iff Fd ∈ τ̄ Z, i.e. t* ≤ τ̄, and then that split
   is returned: Fd is displayed exactly where the least-total (and the pseudo-inverse) split
   would saturate a brake. If t* > τ̄ no split can display Fd within the limit (a stiff wall's
   Fd in contact, typically): the least-total split is kept and the brake stage clips each
   command at τ̄ (SPEC §4). Spreading the torque over more brakes there only to clip them too
   distorts the displayed force as much and makes more brakes hold against the hand: on the
   shipped P-TER scenarios it raised the penetration and the chatter.

For m = 2, T(Fd) is one point: there is nothing to choose and the limit changes nothing. The
split is checked against τ̄ at α = 1 (the controllers' α ≤ 1 only lowers the torques).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

PARALLEL_RTOL = 1e-12  # |a × b| ≤ this · |a||b|: parallel rays
# `peak_lower_bound` must exceed τ̄ by this share before the vertex enumeration is skipped: a
# vertex's computed t may sit below its exact value by up to ~cond·ε ≈ 1e-4 (the 2×2 systems
# are solved down to |den| = PARALLEL_RTOL |S_A||a_f|), so 1e-3 keeps the skip exact.
PEAK_BOUND_MARGIN = 1e-3


def cross(a, b) -> float:
    """a × b, the z component of the 2-D cross product."""
    return float(a[0] * b[1] - a[1] * b[0])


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
            den = cross(a, b)
            if abs(den) <= PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(b):
                continue
            x, y = cross(Fd, b) / den, cross(a, Fd) / den
            if x >= 0.0 and y >= 0.0 and x + y < cost:
                best, cost = (i, x, j, y), x + y
        # a single ray parallel to Fd (covers m = 1 and parallel-ray pairs)
        if abs(cross(a, Fd)) <= PARALLEL_RTOL * np.linalg.norm(a) * np.linalg.norm(Fd) and a @ Fd > 0:
            x = float(np.linalg.norm(Fd) / np.linalg.norm(a))
            if x < cost:
                best, cost = (i, x, i, 0.0), x
    if best is None:
        return None, math.inf
    t = np.zeros(len(rays))
    t[best[0]] += best[1]
    t[best[2]] += best[3]
    return t, cost


def least_peak_split_reference(fdx, fdy, ax, ay, idx):
    """The exact split of least peak torque (module docstring, step 2), plainly: plain floats.

    The reference `least_peak_split` is checked against bit for bit (tests/test_torque_split.py).

    Minimizes t subject to Σ x_i a_i = Fd, 0 ≤ x_i ≤ t over the rays a_i = (ax[i], ay[i]) of
    the brakes in `idx`, by enumerating the LP's vertices: every brake f left free and every
    set A of the others at the bound t, solving t Σ_A a_i + x_f a_f = Fd (Cramer's rule).

    Returns:
      (t, x): the least peak t* and the magnitudes x (a list over all brakes, 0 outside the
      split), or (inf, None) when no exact split exists (Fd outside the cone).
    """
    best_t, best = math.inf, None
    n = len(idx)
    for f in [-1, *range(n)]:
        others = [idx[k] for k in range(n) if k != f]
        fx, fy = (ax[idx[f]], ay[idx[f]]) if f >= 0 else (0.0, 0.0)
        for r in range(1, len(others) + 1):
            for bound in itertools.combinations(others, r):
                sx = sy = 0.0
                for i in bound:
                    sx += ax[i]
                    sy += ay[i]
                if f < 0:  # no brake free: Fd = t Σ_A a_i
                    ns = math.hypot(sx, sy)
                    if ns == 0.0 or abs(sx * fdy - sy * fdx) > PARALLEL_RTOL * ns * math.hypot(fdx, fdy):
                        continue
                    t = (sx * fdx + sy * fdy) / (ns * ns)
                    xf = 0.0
                else:
                    den = sx * fy - sy * fx
                    if abs(den) <= PARALLEL_RTOL * math.hypot(sx, sy) * math.hypot(fx, fy):
                        continue
                    t = (fdx * fy - fdy * fx) / den
                    xf = (sx * fdy - sy * fdx) / den
                    if xf < 0.0 or xf > t:
                        continue
                if 0.0 < t < best_t:
                    best_t = t
                    best = [0.0] * len(ax)
                    for i in bound:
                        best[i] = t
                    if f >= 0:
                        best[idx[f]] = xf
    return best_t, best


def _vertex_order(n: int) -> tuple[tuple[int, ...], tuple[tuple[int, int], ...]]:
    """The enumeration of `least_peak_split_reference` for n brakes, as positions in `idx`:
    (the subsets as bit masks in the order their sums are built, each mask's sum being its
    mask without its highest bit plus that ray: the reference's left-to-right sum), and the
    (free position f, or −1; bound-set mask) pairs in the reference's order (first best wins
    a tie, so the order is kept)."""
    pairs = []
    for f in [-1, *range(n)]:
        others = [k for k in range(n) if k != f]
        for r in range(1, len(others) + 1):
            for bound in itertools.combinations(others, r):
                pairs.append((f, sum(1 << k for k in bound)))
    return tuple(range(1, 1 << n)), tuple(pairs)


_VERTEX_ORDERS: dict[int, tuple] = {}


def least_peak_split(fdx, fdy, ax, ay, idx):
    """The exact split of least peak torque (module docstring, step 2): plain floats.

    Minimizes t subject to Σ x_i a_i = Fd, 0 ≤ x_i ≤ t over the rays a_i = (ax[i], ay[i]) of
    the brakes in `idx`, by enumerating the LP's vertices: every brake f left free and every
    set A of the others at the bound t, solving t Σ_A a_i + x_f a_f = Fd (Cramer's rule).
    The same enumeration and arithmetic as `least_peak_split_reference` (bit for bit), with
    each subset's sum S_A, |S_A| and S_A × Fd computed once instead of once per free brake.

    Returns:
      (t, x): the least peak t* and the magnitudes x (a list over all brakes, 0 outside the
      split), or (inf, None) when no exact split exists (Fd outside the cone).
    """
    n = len(idx)
    order = _VERTEX_ORDERS.get(n)
    if order is None:
        order = _VERTEX_ORDERS[n] = _vertex_order(n)
    masks, pairs = order
    size = 1 << n
    sx, sy = [0.0] * size, [0.0] * size
    for mask in masks:
        top = mask.bit_length() - 1
        rest = mask ^ (1 << top)
        i = idx[top]
        sx[mask] = sx[rest] + ax[i]  # (0.0 + a) for a single ray, as the reference adds
        sy[mask] = sy[rest] + ay[i]
    hyp = [math.hypot(x, y) for x, y in zip(sx, sy)]
    cs = [x * fdy - y * fdx for x, y in zip(sx, sy)]  # S_A × Fd (the reference's xf numerator)
    fx = [ax[i] for i in idx]
    fy = [ay[i] for i in idx]
    nrm = [math.hypot(x, y) for x, y in zip(fx, fy)]
    num = [fdx * y - fdy * x for x, y in zip(fx, fy)]  # Fd × a_f (the reference's t numerator)
    nf = math.hypot(fdx, fdy)
    rtol = PARALLEL_RTOL
    best_t, best_f, best_mask, best_xf = math.inf, -2, 0, 0.0
    for f, mask in pairs:
        if f < 0:  # no brake free: Fd = t Σ_A a_i
            ns = hyp[mask]
            if ns == 0.0 or abs(cs[mask]) > rtol * ns * nf:
                continue
            t = (sx[mask] * fdx + sy[mask] * fdy) / (ns * ns)
            xf = 0.0
        else:
            a_x, a_y = fx[f], fy[f]
            den = sx[mask] * a_y - sy[mask] * a_x
            if abs(den) <= rtol * hyp[mask] * nrm[f]:
                continue
            t = num[f] / den
            if not 0.0 < t < best_t:
                continue
            xf = cs[mask] / den
            if xf < 0.0 or xf > t:
                continue
        if 0.0 < t < best_t:
            best_t, best_f, best_mask, best_xf = t, f, mask, xf
    if best_f == -2:
        return math.inf, None
    best = [0.0] * len(ax)
    for k in range(n):
        if best_mask >> k & 1:
            best[idx[k]] = best_t
    if best_f >= 0:
        best[idx[best_f]] = best_xf
    return best_t, best


def peak_lower_bound(fdx, fdy, ax, ay, idx, nf) -> float:
    """A lower bound on the least peak torque t* of `least_peak_split`, in O(m).

    With Fd = Σ x_i a_i and 0 ≤ x_i ≤ t,

        |Fd|² = Σ x_i (Fd · a_i) ≤ t Σ_i max(0, Fd · a_i),

    so t* ≥ |Fd|² / Σ_i max(0, Fd · a_i) (inf where no ray has a part along Fd: no split).

    Args:
      nf: |Fd|.
    """
    along = 0.0
    for i in idx:
        p = fdx * ax[i] + fdy * ay[i]
        if p > 0.0:
            along += p
    return nf * nf / along if along > 0.0 else math.inf


def exact_split(fdx, fdy, ax, ay, nz, nr, tau_out, rx, ry, tau_max) -> bool:
    """The exact split of Fd over the signed rays (ax[i], ay[i]) of the brakes `nz` (|a_i|:
    nr[i]): least total torque over the pairs (and single rays), the least peak torque instead
    where only that keeps every brake within `tau_max` (module docstring). Plain floats, for the
    1 kHz loop.

    Writes the signed brake torques into `tau_out` (τ_i = ±x_i, the sign of a_i·R_i+ with
    R_i+ = (rx[i], ry[i])) and returns True; False if rounding at the cone's edge leaves no
    exact split (nothing written).
    """
    best = -1
    cost = math.inf
    bx = by = 0.0
    bj = -1
    nf = math.hypot(fdx, fdy)
    rtol = PARALLEL_RTOL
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
        return False
    if (
        (bx > tau_max or by > tau_max)
        and n > 2
        and peak_lower_bound(fdx, fdy, ax, ay, nz, nf) <= tau_max * (1.0 + PEAK_BOUND_MARGIN)
    ):  # no split within τ̄ where even the bound exceeds it: the enumeration is skipped
        peak, x = least_peak_split(fdx, fdy, ax, ay, nz)
        if x is not None and peak <= tau_max:
            for i in nz:
                tau_out[i] = x[i] if ax[i] * rx[i] + ay[i] * ry[i] > 0.0 else -x[i]
            return True
    tau_out[best] = bx if ax[best] * rx[best] + ay[best] * ry[best] > 0.0 else -bx
    if bj >= 0:
        tau_out[bj] = by if ax[bj] * rx[bj] + ay[bj] * ry[bj] > 0.0 else -by
    return True
