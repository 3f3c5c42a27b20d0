"""Measurements on one RunResult (first contact, γ, pull-out forces, exit drift, ...) and
`summarize`, which the run cache keeps per run; the per-run criteria of the claims.
"""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.analysis import masks, metrics
from passive_haptic.control import force_approximation
from passive_haptic.sim.runner import RunResult
from passive_haptic_lab.reproduction.criteria import (
    ALPHA_NEAR_ZERO,
    CHATTER_MIN_CONTACTS,
    FIRST_CONTACT_WINDOW_S,
    GAMMA_MAX_START_DEG,
    GAMMA_MIN_GROWTH_DEG,
    GAMMA_PAPER_DEG,
    GAMMA_POINTS_X_M,
    GAMMA_TOLERANCE_DEG,
    MIN_TRAVEL_RATIO,
    SMOOTH_MAX_REENTRIES,
    STICK2_MAX_SMOOTH,
    STICK2_MIN_CHATTER,
    X_BAND_M,
)


# --------------------------------------------------------------------------------------------
# Measurements computed from a run's recording


def first_contact(result: RunResult) -> dict:
    """The first contact: its time, the inward speed at entry and its peak penetration."""
    rec = result.recording
    pen = rec["penetration_m"]
    inside = np.nonzero(pen > 0.0)[0]
    if not len(inside):
        return {"t_s": math.nan, "speed_m_per_s": math.nan, "penetration_m": 0.0}
    k = int(inside[0])
    t = rec["t_s"]
    n = np.asarray(result.scenario.wall.normal)
    speed = float(-(rec["handle_vel_m_per_s"][k] @ n))
    window = (t >= t[k]) & (t <= t[k] + FIRST_CONTACT_WINDOW_S)
    return {"t_s": float(t[k]), "speed_m_per_s": speed, "penetration_m": float(pen[window].max())}


def steady_contact_mask(result: RunResult) -> np.ndarray:
    """Ticks in steady contact (`passive_haptic.analysis.masks.steady_contact`)."""
    return masks.steady_contact_of(result.recording)


def gamma_deg(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    """(x_m, γ_deg) over in-contact ticks with Fd and Fc both non-zero."""
    rec = result.recording
    fd, fc = rec["desired_force_N"], rec["control_force_N"]
    ok = (rec["penetration_m"] > 0.0) & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    return rec["handle_pos_m"][ok, 0], force_approximation.approximation_angle_deg(fd[ok], fc[ok])


def gamma_at(result: RunResult, x_m: float, band_m: float = X_BAND_M) -> float:
    """Median approximation angle over in-contact ticks with |x − x_m| ≤ band_m (nan if none)."""
    x, g = gamma_deg(result)
    sel = np.abs(x - x_m) <= band_m
    return float(np.median(g[sel])) if sel.any() else math.nan


GAMMA_BIN_EDGES_DEG = (0.0, 10.0, 20.0, 40.0)


def tangential_force_by_gamma(
    result: RunResult, edges_deg=GAMMA_BIN_EDGES_DEG, predicted: bool = False
) -> list:
    """Mean tangential hand force (along the travel, N) in steady contact per γ bin.

    γ is the angle between Fd and Fc on the tick, i.e. the geometric approximation angle at the
    handle's position. With `predicted`, the mean of (hand's normal push) · tan γ instead: the
    tangential force of a brake force along Fc whose normal part just balances the hand's push
    (what a stuck brake's reaction, or direct's α Fc with Frn = 0, gives alike).
    """
    rec = result.recording
    tangent = metrics._travel_tangent(result.scenario)
    n = np.asarray(result.scenario.wall.normal)
    fh = rec["hand_force_N"]
    fd, fc = rec["desired_force_N"], rec["control_force_N"]
    mask = steady_contact_mask(result) & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    gam = np.full(len(fh), np.nan)
    gam[mask] = force_approximation.approximation_angle_deg(fd[mask], fc[mask])
    value = (-(fh @ n)) * np.tan(np.radians(gam)) if predicted else fh @ tangent
    out = []
    for lo, hi in zip(edges_deg[:-1], edges_deg[1:]):
        sel = mask & (gam >= lo) & (gam < hi)
        out.append(float(value[sel].mean()) if sel.sum() > 20 else math.nan)
    return out


def alpha_in_contact(result: RunResult) -> float:
    """Median α over steady in-contact ticks (nan if none)."""
    sel = steady_contact_mask(result)
    return float(np.median(result.recording["alpha"][sel])) if sel.any() else math.nan


def alpha_share_above(result: RunResult, level: float = ALPHA_NEAR_ZERO) -> float:
    """Share of steady in-contact ticks with α ≥ `level` (nan if none)."""
    sel = steady_contact_mask(result)
    return float((result.recording["alpha"][sel] >= level).mean()) if sel.any() else math.nan


def desired_force_in_contact(result: RunResult) -> float:
    """Median |Fd| over steady in-contact ticks with Fd ≠ 0."""
    fd = np.linalg.norm(result.recording["desired_force_N"], axis=1)
    sel = steady_contact_mask(result) & (fd > 0)
    return float(np.median(fd[sel])) if sel.any() else math.nan


def passivity_trend(result: RunResult) -> dict:
    """The common observer W at the end of the first contact's settling, at mid-run and at the end.

    Settled ticks are `masks.settled` (t > t_first contact + SETTLE_S, the rule `metrics` and
    `exit_drift` use); a run whose first contact comes later than SETTLE_S before its end
    falls back to the ticks from the first contact on.
    `growth_J` = W(end) − W(first settled tick); `spread_J` = max − min of W over the settled
    ticks.
    """
    rec = result.recording
    W, t = rec["passivity_J"], rec["t_s"]
    fc = first_contact(result)
    if math.isnan(fc["t_s"]):
        return {"settled_J": math.nan, "final_J": float(W[-1]), "growth_J": math.nan, "spread_J": math.nan}
    late = masks.settled(t, rec["penetration_m"])
    if not late.any():
        late = t >= fc["t_s"]
    Wl = W[late]
    return {
        "settled_J": float(Wl[0]),
        "final_J": float(W[-1]),
        "growth_J": float(W[-1] - Wl[0]),
        "spread_J": float(Wl.max() - Wl.min()),
    }


def pullout_figures(result: RunResult) -> dict:
    """The force felt while withdrawing from the wall (claim 2), from the recording.

    The withdrawal window runs from the end of the press (`press_duration_s`) until the handle
    is out of the wall and the held virtual-environment sample is zero. In that window:
      peak_pull_N        the largest hand force along the outward normal n (the pull needed);
      pull_impulse_N_s   ∫ max(0, Fh·n) dt (the effort of pulling out);
      brake_work_J       the brakes' physical work (≤ 0; its magnitude: energy taken from the hand);
      flipped_ticks      ticks where the controller's desired force points into the wall
                         (TDPC's damper flipping the sign, paper §3) while Fd ≠ 0;
      engaged_ticks      ticks with a brake commanded while the handle moves outward
                         faster than 1 mm/s (a brake engaged against the operator);
      exit_time_s        the window's length;
      alpha_min          the smallest α the controller applied in the window.
    """
    rec = result.recording
    sc = result.scenario
    n = np.asarray(sc.wall.normal)
    t = rec["t_s"]
    fh_n = rec["hand_force_N"] @ n
    v_n = rec["handle_vel_m_per_s"] @ n
    fd = rec["desired_force_N"]
    held = np.any(fd != 0.0, axis=1)
    pen = rec["penetration_m"]
    after = t >= sc.operator.press_duration_s
    if not after.any():
        raise ValueError("the run ends before the withdrawal starts")
    start = int(np.nonzero(after)[0][0])
    out = np.nonzero(after & ~held & (pen <= 0.0))[0]
    end = int(out[0]) if len(out) else len(t) - 1
    win = slice(start, end + 1)
    dt = sc.control_period_s
    flipped = (rec["controller_desired_force_N"][win] @ n < 0.0) & held[win]
    engaged = (rec["brake_command_N_m"][win].max(axis=1) > 1e-3) & (v_n[win] > 1e-3)
    energy = rec["brake_energy_J"]
    return {
        "peak_pull_N": float(fh_n[win].max()),
        "pull_impulse_N_s": float(np.clip(fh_n[win], 0.0, None).sum() * dt),
        "brake_work_J": float(energy[end] - energy[start]),
        "flipped_ticks": int(flipped.sum()),
        "engaged_ticks": int(engaged.sum()),
        "exit_time_s": float(t[end] - t[start]),
        "alpha_min": float(rec["alpha"][win].min()),
    }


def unstick_events(result: RunResult, brake: int = 1) -> dict:
    """Brake `brake`'s stuck-to-slip transitions and what the controller did at each.

    Returns {"count", "released": command 0 at the transition, "outside": the held VE sample
    was zero (the handle had left the wall)}. Stuck as in `passive_haptic.analysis.metrics`.
    """
    rec, sc = result.recording, result.scenario
    stuck = masks.stuck_of(rec, sc.device.stick_threshold_rad_per_s)[:, brake]
    ends = np.nonzero(stuck[:-1] & ~stuck[1:])[0]
    held = np.any(rec["desired_force_N"] != 0.0, axis=1)
    return {
        "count": int(len(ends)),
        "released": int((rec["brake_command_N_m"][ends, brake] == 0.0).sum()),
        "outside": int((~held[ends]).sum()),
    }


def normal_velocity_estimate_error(result: RunResult) -> dict:
    """Std and 99th percentile of |v_est − v_true| along the wall normal over steady contact
    (m/s): how much encoder quantization and filtering blur the controllers' velocity."""
    rec = result.recording
    n = np.asarray(result.scenario.wall.normal)
    err = (rec["handle_vel_est_m_per_s"] - rec["handle_vel_m_per_s"]) @ n
    sel = steady_contact_mask(result)
    if not sel.any():
        return {"std_m_per_s": math.nan, "p99_m_per_s": math.nan}
    return {"std_m_per_s": float(err[sel].std()), "p99_m_per_s": float(np.percentile(np.abs(err[sel]), 99))}


EXIT_LOOKBACK_S = 1.0  # exit_drift: α's rate-limited steps are counted over this before the exit


def exit_drift(result: RunResult) -> dict:
    """What precedes the first exit from the wall after the first contact has settled (claim 4).

    The window runs from the first contact + metrics.SETTLE_S to the first tick with δ ≤ 0 (the
    exit) or to the end of the run. With n the outward wall normal and e = (F/T reading − true
    hand force)·n the F/T noise along n:
      exit_t_s             time of the exit (nan if the handle stays in);
      noise_impulse_min_N_s  the most negative running ∫ e dt over the window (negative: the
                           reading overstates the hand's inward push);
      noise_max_N          the largest |e| of one sample in the window;
      resultant_noise_corr correlation of the commanded normal resultant (Fh + α Fc)·n with e;
      alpha_steps          ticks in the EXIT_LOOKBACK_S before the exit where α rose by the
                           full rate-limit step (0 without an exit);
      step_penetration_max_m  the largest δ at those steps (nan without steps);
      alpha_median         median α over the window;
      start_penetration_m  δ at the window's start;
      exit_speed_m_per_s   mean outward speed over the 100 ms before the exit (nan without).
    """
    rec, sc = result.recording, result.scenario
    n = np.asarray(sc.wall.normal)
    t, pen, alpha = rec["t_s"], rec["penetration_m"], rec["alpha"]
    inside = np.nonzero(pen > 0.0)[0]
    nan = math.nan
    if not len(inside):
        return {
            "exit_t_s": nan,
            "noise_impulse_min_N_s": nan,
            "noise_max_N": nan,
            "resultant_noise_corr": nan,
            "alpha_steps": 0,
            "step_penetration_max_m": nan,
            "alpha_median": nan,
            "start_penetration_m": nan,
            "exit_speed_m_per_s": nan,
        }
    settled = masks.settled(t, pen)
    start = int(np.argmax(settled)) if settled.any() else len(t) - 1
    out = np.nonzero(settled & (pen <= 0.0))[0]
    end = int(out[0]) if len(out) else len(t) - 1
    win = slice(start, end + 1)
    e = (rec["hand_force_meas_N"] - rec["hand_force_N"]) @ n
    resultant = (rec["hand_force_N"] + rec["command_force_N"]) @ n
    impulse = np.cumsum(e[win]) * sc.control_period_s
    corr = float(np.corrcoef(resultant[win], e[win])[0, 1]) if end - start > 2 and e[win].std() > 0 else nan
    steps, speed, step_pen = 0, nan, nan
    if len(out):
        step = sc.controller.alpha_rate_limit
        look = (t > t[end] - EXIT_LOOKBACK_S) & (t <= t[end])
        rise = np.diff(alpha, prepend=alpha[0])
        at_step = look & (rise >= step * (1 - 1e-9))
        steps = int(at_step.sum())
        if steps:
            step_pen = float(pen[at_step].max())
        last = (t > t[end] - 0.1) & (t <= t[end])
        speed = float((rec["handle_vel_m_per_s"][last] @ n).mean())
    return {
        "exit_t_s": float(t[end]) if len(out) else nan,
        "noise_impulse_min_N_s": float(impulse.min()),
        "noise_max_N": float(np.abs(e[win]).max()),
        "resultant_noise_corr": corr,
        "alpha_steps": steps,
        "step_penetration_max_m": step_pen,
        "alpha_median": float(np.median(alpha[win])),
        "start_penetration_m": float(pen[start]),
        "exit_speed_m_per_s": speed,
    }


def summarize(result: RunResult) -> dict:
    """A run's metrics plus the derived figures the claims use (no recording kept)."""
    out = dict(result.metrics)
    out["stick2"] = result.metrics["stick_fraction"][1]
    out["reentries"] = max(0, result.metrics["contact_count"] - 1)
    op = result.scenario.operator
    if op.kind == "slide" and op.speed_m_per_s > 0:
        expected = op.speed_m_per_s * result.metrics["sim_time_s"]
        out["travel_ratio"] = result.metrics["tangential_distance_m"] / expected
    if result.scenario.operator.kind == "pullout":
        out.update({f"pullout_{k}": v for k, v in pullout_figures(result).items()})
        return out
    fc = first_contact(result)
    out["first_contact_penetration_m"] = fc["penetration_m"]
    out["contact_speed_m_per_s"] = fc["speed_m_per_s"]
    out["alpha_median_contact"] = alpha_in_contact(result)
    out["alpha_share_above_near_zero"] = alpha_share_above(result)
    out["fd_median_contact_N"] = desired_force_in_contact(result)
    out["gamma_start_deg"] = gamma_at(result, GAMMA_POINTS_X_M[0])
    out["gamma_end_deg"] = gamma_at(result, GAMMA_POINTS_X_M[1])
    out["tangential_force_by_gamma_N"] = tangential_force_by_gamma(result)
    out["push_tan_gamma_by_gamma_N"] = tangential_force_by_gamma(result, predicted=True)
    out.update({f"passivity_{k}": v for k, v in passivity_trend(result).items()})
    out["exit_drift"] = exit_drift(result)
    return out


def is_smooth(s: dict) -> bool:
    """Claim 4's criterion: few re-entries after the first contact, brake 2 rarely stuck, and
    the handle keeps up with the hand (a jammed handle also has few contacts)."""
    return (
        s["reentries"] <= SMOOTH_MAX_REENTRIES
        and s["stick2"] <= STICK2_MAX_SMOOTH
        and s["travel_ratio"] >= MIN_TRAVEL_RATIO
    )


def is_chatter(s: dict) -> bool:
    """Claim 3's criterion: repeated contact/non-contact and brake 2 stuck much of the time."""
    return s["contact_count"] >= CHATTER_MIN_CONTACTS and s["stick2"] >= STICK2_MIN_CHATTER


def gamma_grows(s: dict) -> bool:
    """Claim 7 over the robustness range: γ grows along +x by at least GAMMA_MIN_GROWTH_DEG from
    under GAMMA_MAX_START_DEG (the exact 3° and 33° belong to the paper's wall only: turning the
    wall turns γ with it)."""
    return (
        s["gamma_start_deg"] < GAMMA_MAX_START_DEG
        and s["gamma_end_deg"] - s["gamma_start_deg"] >= GAMMA_MIN_GROWTH_DEG
    )


def gamma_matches(s: dict) -> bool:
    """Claim 7's criterion: γ within GAMMA_TOLERANCE_DEG of the paper's 3° and 33°."""
    return (
        abs(s["gamma_start_deg"] - GAMMA_PAPER_DEG[0]) <= GAMMA_TOLERANCE_DEG
        and abs(s["gamma_end_deg"] - GAMMA_PAPER_DEG[1]) <= GAMMA_TOLERANCE_DEG
    )
