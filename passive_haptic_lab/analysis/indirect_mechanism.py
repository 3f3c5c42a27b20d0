r"""Why the paper's `indirect` law (Eqs. 20–24) chatters: measurements on a recorded run.

Issue 10 §1, second bullet. Each function takes a `RunResult` of a run under `indirect` (or any
controller, for comparison) and returns plain numbers. The law's own W and Wc are re-computed
from the recorded signals with the controller's arithmetic (`controllers/indirect.py`):

    v = v_est·n_d,  fc1 = −Fc·n_d,  W(k) = W(k−1) + α(k−1) fc1(k−1) v(k) Δt,
    Wc(k+1) = W(k) + v(k) fc1(k) Δt,  formula branch: Wc < 0 and v fc1 < 0.

* `formula_branch_share`: share of in-wall ticks (held VE sample inside) on which Eq. 24's
  formula branch is active (the rest give α → 1).
* `still_share`: share of in-wall ticks with the handle still, |v_n| below a speed (true velocity).
* `brake2_saturation_share`: share of in-wall ticks with brake 2's command at the torque limit.
* `energy_after_first_contact_J`: the law's W at the end of the first contact's inward motion.
* `alpha_leaves_one_s`: the first time after the first contact at which α < 1 − 1e-9.
* `first_exit_s`: the first time after the first contact at which the handle is outside.
* `k_over_power_scale`: K against the typical |v fc1 Wc| on formula-branch ticks, the
  denominator of Eq. 24: α = K/(v fc1 Wc) is ≈ 1 unless K is small against it.

`measure(result)` returns all of them as a dict.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from passive_haptic.analysis.metrics import CONTACT_HYSTERESIS_M

if TYPE_CHECKING:
    from passive_haptic.sim.simulation import RunResult

STILL_SPEED_M_PER_S = 1e-4  # "the handle is still": |v_n| < 0.1 mm/s


def _normal(result: RunResult) -> np.ndarray:
    return np.asarray(result.scenario.wall.normal, dtype=float)


def law_energy(result: RunResult) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(W, Wc, v, fc1) per tick, re-computed as `Indirect.alpha` does (W0 from the scenario)."""
    rec = result.recording
    n = _normal(result)
    dt = result.scenario.control_period_s
    v = rec["handle_vel_est_m_per_s"] @ n
    fc1 = -(rec["control_force_N"] @ n)
    alpha = rec["alpha"]
    W = np.empty_like(v)
    Wc = np.empty_like(v)
    w = result.scenario.controller.W0_J
    a_prev = 1.0
    f_prev = 0.0
    for k in range(len(v)):
        w += a_prev * f_prev * v[k] * dt
        W[k] = w
        Wc[k] = w + v[k] * fc1[k] * dt
        a_prev, f_prev = alpha[k], fc1[k]
    return W, Wc, v, fc1


def _in_wall(result) -> np.ndarray:
    return np.any(result.recording["desired_force_N"] != 0.0, axis=1)


def formula_branch_share(result) -> float:
    _, Wc, v, fc1 = law_energy(result)
    inside = _in_wall(result)
    branch = (Wc < 0.0) & (v * fc1 < 0.0)
    return float(branch[inside].mean()) if inside.any() else math.nan


def still_share(result, speed_m_per_s: float = STILL_SPEED_M_PER_S) -> float:
    inside = _in_wall(result)
    vn = result.recording["handle_vel_m_per_s"] @ _normal(result)
    return float((np.abs(vn[inside]) < speed_m_per_s).mean()) if inside.any() else math.nan


def brake2_saturation_share(result: RunResult) -> float:
    inside = _in_wall(result)
    limit = result.scenario.device.brake_max_torque_N_m
    cmd = result.recording["brake_command_N_m"][:, 1]
    return float((cmd[inside] >= limit).mean()) if inside.any() else math.nan


def _first_contact(result: RunResult) -> tuple[int, int, int]:
    """(first in-wall tick, tick of the deepest point before the first exit, first exit tick)."""
    rec = result.recording
    pen = rec["penetration_m"]
    entered = np.flatnonzero(pen > 0.0)
    if not len(entered):
        return -1, -1, -1
    k0 = int(entered[0])
    gap = (rec["handle_pos_m"] - np.asarray(result.scenario.wall.point_m)) @ _normal(result)
    out = np.flatnonzero((gap[k0:] > CONTACT_HYSTERESIS_M))
    k_exit = k0 + int(out[0]) if len(out) else len(pen)
    k_peak = k0 + int(np.argmax(pen[k0:k_exit]))
    return k0, k_peak, k_exit


def energy_after_first_contact_J(result) -> float:
    W, _, _, _ = law_energy(result)
    _, k_peak, _ = _first_contact(result)
    return float(W[k_peak]) if k_peak >= 0 else math.nan


def alpha_leaves_one_s(result) -> float:
    rec = result.recording
    k0, _, _ = _first_contact(result)
    if k0 < 0:
        return math.nan
    below = np.flatnonzero(rec["alpha"][k0:] < 1.0 - 1e-9)
    return float(rec["t_s"][k0 + below[0]]) if len(below) else math.inf


def first_exit_s(result) -> float:
    _, _, k_exit = _first_contact(result)
    rec = result.recording
    return float(rec["t_s"][k_exit]) if 0 <= k_exit < rec.n else math.inf


def k_over_power_scale(result: RunResult) -> float:
    """K / median |v fc1 Wc| over formula-branch ticks (α = K/(v fc1 Wc) before clipping)."""
    _, Wc, v, fc1 = law_energy(result)
    branch = (Wc < 0.0) & (v * fc1 < 0.0) & _in_wall(result)
    if not branch.any():
        return math.nan
    return float(result.scenario.controller.K / np.median(np.abs(v * fc1 * Wc)[branch]))


def fc1_median_N(result) -> float:
    """Median |fc1| (the force after the passive constraint and scaling, along n_d) over in-wall
    ticks with fc1 ≠ 0: the scale K is compared against in Eq. 24."""
    _, _, _, fc1 = law_energy(result)
    sel = _in_wall(result) & (fc1 != 0.0)
    return float(np.median(np.abs(fc1[sel]))) if sel.any() else float("nan")


def measure(result) -> dict:
    return {
        "fc1_median_N": fc1_median_N(result),
        "formula_branch_share": formula_branch_share(result),
        "still_share": still_share(result),
        "brake2_saturation_share": brake2_saturation_share(result),
        "energy_after_first_contact_J": energy_after_first_contact_J(result),
        "alpha_leaves_one_s": alpha_leaves_one_s(result),
        "first_exit_s": first_exit_s(result),
        "k_over_power_scale": k_over_power_scale(result),
        "contact_count": result.metrics["contact_count"],
    }
