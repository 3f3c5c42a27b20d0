r"""The generic runner: any shipped planar device with m ≥ 2 brakes (the five-bar, two or four).

`passive_haptic.sim.runner.run_scenario` hands a scenario here when its model is not the
coupled tendon arm; the arm keeps its own lean loop (bit for bit, tests/test_fastpath.py). The
tick is the arm's, generalized (SPEC §4 for m brakes, `passive_haptic.control.fme_m`):

  1. true state from MuJoCo: base joints q = (j1, j2), handle position from the `handle` site
     and its velocity v = J_site q̇ over all dofs (`mj_kinematics`, `mj_comPos`, `mj_jacSite`
     at this tick's qpos);
  2. encoders on every brake shaft, θB_i = c_i·q quantized; measured base angles
     q_m = C⁺ θB_m (least squares, C⁺ = (CᵀC)⁻¹Cᵀ; C⁻¹ for m = 2); measured handle P(q_m) and
     loop-closed Jacobian J(q_m) (`passive_haptic.device.kinematics`: analytic for the
     five-bar); shaft rates by the arm's backward difference + low-pass (+ noise), one per
     brake; estimated velocity v = G θ̇B with G = J C⁺;
  3. the hand force (the same operator), applied as generalized forces J_siteᵀ F over all dofs
     (held over the tick); the F/T reading adds bias and noise;
  4. Fd at the VE rate (held); controller.desired_force → `fme_m.constrain_m` (reference forces
     R_i+ = J⁻ᵀ c_iᵀ, hand torques Jᵀ F_meas; over the brakes the controller left enabled in
     `ControlState.brake_enabled`, disabled ones get exactly 0) → controller.alpha → commands
     |α τ_i| clipped;
  5. the common passivity observer of SPEC §5, unchanged;
  6. physics substeps: each brake's lag, its tendon's frictionloss, mj_step; the brake energy
     Σ_i f_i (c_i·q̇) h from MuJoCo's tendon-friction constraint forces f_i (the closure's own
     constraint force is left out: it is not a brake's).

Noise: one generator seeded with the scenario's seed draws the F/T noise (n × 2) first, then the
shaft-rate noise (n × m). Same seed, same trace.
"""

from __future__ import annotations

import math
import struct
import time
from operator import mul
from typing import Any

import mujoco
import numpy as np

from passive_haptic.analysis import metrics
from passive_haptic.control import fme_m
from passive_haptic.control.controllers import ControlState, Controller
from passive_haptic.device import kinematics, sensors
from passive_haptic.device.model import build_physics
from passive_haptic.environments import hand, walls
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.scenario import Scenario
from passive_haptic.sim import setup
from passive_haptic.sim.recording import Recording

# The arm's runner imports this module only inside a function, so these are not circular.
from passive_haptic.sim.runner import (
    _BAD_STATE_WARNINGS,
    DIVERGENCE_SPEED_M_PER_S,
    RunResult,
    _check_all_warnings,
    _check_finite,
    _warning_names,
    end_chunk,
)

_FRICTION_TENDON = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON)


def prepare(scenario: Scenario, controller: str | None = None):
    """(scenario, controller, physics, kinematics, wall, operator, ft noise, rate noise)."""
    if controller is not None and controller != scenario.controller.kind:
        scenario = scenario.with_overrides({"controller.kind": controller})
    ctrl = setup.make_controller(scenario)
    physics = build_physics(scenario)
    m, d = physics.model.ptr, physics.data.ptr
    try:
        kin = kinematics.for_model(m)
    except ValueError as err:
        raise ScenarioError(f"{scenario.source}: 'device.model': {err}") from None
    setup.check_brake_count(ctrl, kin.n_brakes, scenario.source)
    ft, vel = setup.sensor_noise(scenario, kin.n_brakes)
    wall = walls.make_wall(scenario.wall)
    try:
        d.qpos[:] = kin.qpos_at(scenario.operator.start_m)
    except ValueError as err:
        raise ScenarioError(f"{scenario.source}: 'operator.start_m': {err}") from None
    d.qvel[:] = 0.0
    m.tendon_frictionloss[:] = 0.0
    mujoco.mj_forward(m, d)
    return scenario, ctrl, physics, kin, wall, hand.make(scenario, wall), ft, vel


def run_scenario(
    scenario: Scenario, controller: str | None = None, progress=None, on_chunk=None, chunk_ticks: int = 250
):
    """As `passive_haptic.sim.runner.run_scenario`, for any device (returns its RunResult)."""

    prepared = prepare(scenario, controller)
    scenario, physics = prepared[0], prepared[2]
    started = time.perf_counter()
    rec, completed = _loop(prepared, progress, on_chunk, chunk_ticks)
    wall_time = time.perf_counter() - started
    values = metrics.compute(rec, scenario)
    values["sim_time_s"] = rec.n * scenario.control_period_s
    values["wall_time_s"] = wall_time
    values["completed"] = completed
    return RunResult(scenario, scenario.controller.kind, values, rec, completed, physics)


def _loop(prepared, progress, on_chunk, chunk_ticks):
    scenario, ctrl, physics, kin, wall, operator, ft_all, vel_all = prepared
    m, d = physics.model.ptr, physics.data.ptr
    dev = scenario.device
    n_ticks, dt, substeps = scenario.n_ticks, scenario.control_period_s, scenario.substeps
    h = m.opt.timestep
    C = kin.coupling
    nb = kin.n_brakes
    rec = Recording(n_ticks, nb)
    width = rec.table.shape[1]
    # Rows go straight into the table's buffer, one struct pack per tick (the arm's way).
    pack_row, row_bytes, buffer = struct.Struct(f"{width}d").pack_into, 8 * width, rec.table.data
    ft_list = ft_all.tolist() if ft_all is not None else None
    vel_list = vel_all.tolist() if vel_all is not None else None
    Cp = np.linalg.pinv(C)  # 2 × m, C⁺
    c = C.tolist()
    cp = Cp.tolist()
    share = fme_m.share_matrix(C).tolist()
    tendon = [m.tendon(f"brake{i + 1}").id for i in range(nb)]
    ia, ib = kin.qpos_adr
    da, db = kin.dof_adr
    fj = kin.forward_jacobian
    site = m.site("handle").id
    jac = np.zeros((3, m.nv))
    quantum = sensors.quantum_rad(dev.encoder_counts_per_rev)
    beta = sensors.filter_gain(dev.velocity_filter_hz, dt)
    gain = setup.lag_gain(scenario, h)
    # A non-default shaft-rate estimator (`device.velocity_estimator`), one per brake.
    estimators = setup.rate_estimators(scenario, nb)
    threshold = dev.stick_threshold_rad_per_s
    tau_max = dev.brake_max_torque_N_m
    bias_x, bias_y = dev.ft_bias_N
    wall_evaluate, wall_force, wall_gap = wall.evaluate, wall.desired_force, wall.gap
    ticks_per_update = scenario.ticks_per_update
    force_of = operator.force
    state = ControlState(dt, nb)
    state.coupling[:] = C
    state.stick_threshold_rad_per_s = threshold
    _, nx, ny = wall_evaluate(*scenario.operator.start_m)
    state.nd_x, state.nd_y = nx, ny
    own_desired = type(ctrl).desired_force is not Controller.desired_force
    own_alpha = type(ctrl).alpha is not Controller.alpha
    shaft_rate: Any = state.shaft_rate_rad_per_s.data  # memoryviews: cheap float writes
    G: Any = state.G.reshape(-1).data  # row-major (2, m), flat
    constrain = fme_m.constrain_m
    enabled = state.brake_enabled
    subset_shares: dict = {}  # enabled subset → its share matrix rows (fme_m.subset_share_matrix)
    qpos, qvel, qfa, friction = d.qpos, d.qvel, d.qfrc_applied, m.tendon_frictionloss
    warnings = [d.warning[int(w)] for w in _BAD_STATE_WARNINGS]
    step, kinematics_of, com_pos, jac_site = (
        mujoco.mj_step,
        mujoco.mj_kinematics,
        mujoco.mj_comPos,
        mujoco.mj_jacSite,
    )
    site_xpos = d.site_xpos[site]
    rng_b = range(nb)
    tid_to_brake = {t: i for i, t in enumerate(tendon)}

    # Per-tick work in plain floats (the arm loop's way): C's rows, C⁺'s rows, memoryviews.
    cp0, cp1 = cp
    col = [(i, ci[0], ci[1], cp0[i], cp1[i]) for i, ci in enumerate(c)]
    fr: Any = friction.data  # memoryview of tendon_frictionloss
    ten_b = [(i, tendon[i]) for i in rng_b]
    isfinite = math.isfinite
    qfa_mv: Any = qfa.data  # memoryview of qfrc_applied
    friction_rows_only_tendons = not m.dof_frictionloss.any()

    q1, q2 = float(qpos[ia]), float(qpos[ib])
    prev = [round((c1 * q1 + c2 * q2) / quantum) * quantum for c1, c2 in c]
    updates = None
    if estimators is not None:
        for est, start in zip(estimators, prev):
            est.update(start)
        updates = [est.update for est in estimators]
    w = [0.0] * nb
    we = [0.0] * nb
    tau = [0.0] * nb
    cmd = [0.0] * nb
    tau_out, ax, ay, rx, ry = ([0.0] * nb for _ in range(5))
    fdx = fdy = 0.0
    in_wall = False
    passivity = force_prev = energy = 0.0
    passivity_disp = disp_prev = 0.0  # the observer on the displayed force, −F(k−1)·n_d
    brake_force = [0.0] * nb  # each brake's friction-row force, summed over the substeps
    inv_substeps = 1.0 / substeps
    completed = True
    k = last_chunk = 0
    try:
        for k in range(n_ticks):
            t = k * dt
            qs, vs = qpos.tolist(), qvel.tolist()
            if not isfinite(sum(qs) + sum(vs)) and not all(isfinite(v) for v in qs + vs):
                raise SimulationError("non-finite state", t, f"qpos = {qs}, qvel = {vs}")
            q1, q2 = qs[ia], qs[ib]
            dq1, dq2 = vs[da], vs[db]
            kinematics_of(m, d)
            com_pos(m, d)
            jac_site(m, d, jac, None, site)
            x, y, _ = site_xpos.tolist()
            jx, jy, _ = jac.tolist()
            vx = sum(map(mul, jx, vs))
            vy = sum(map(mul, jy, vs))
            if vx * vx + vy * vy > DIVERGENCE_SPEED_M_PER_S**2:
                raise SimulationError(
                    f"divergence: handle speed above {DIVERGENCE_SPEED_M_PER_S:g} m/s",
                    t,
                    f"v = ({vx:.3g}, {vy:.3g}) m/s, q = ({q1:.4f}, {q2:.4f})",
                )
            # Encoders, measured kinematics, shaft-rate estimates.
            meas = [round((c1 * q1 + c2 * q2) / quantum) * quantum for c1, c2 in c]
            qm1 = sum(map(mul, cp0, meas))
            qm2 = sum(map(mul, cp1, meas))
            xm, ym, a11, a12, a21, a22 = fj(qm1, qm2)
            noise = vel_list[k] if vel_list is not None else None
            # Shaft rates; G = J C⁺ (2 × m); v_est = G θ̇B; R_i+ = J⁻ᵀ c_iᵀ.
            vex = vey = 0.0
            det = a11 * a22 - a12 * a21
            for i, c1, c2, p1, p2 in col:
                if updates is None:
                    wi = w[i] = w[i] + beta * ((meas[i] - prev[i]) / dt - w[i])
                else:
                    wi = w[i] = updates[i](meas[i])
                wi = we[i] = wi + noise[i] if noise is not None else wi
                shaft_rate[i] = wi
                g1 = a11 * p1 + a12 * p2
                g2 = a21 * p1 + a22 * p2
                G[i], G[nb + i] = g1, g2
                vex += g1 * wi
                vey += g2 * wi
                rx[i] = (a22 * c1 - a21 * c2) / det
                ry[i] = (a11 * c2 - a12 * c1) / det
            prev = meas
            # Hand and F/T sensor.
            fhx, fhy = force_of(t, x, y, vx, vy)
            fmx, fmy = fhx + bias_x, fhy + bias_y
            if ft_list is not None:
                e1, e2 = ft_list[k]
                fmx, fmy = fmx + e1, fmy + e2
            if k % ticks_per_update == 0:
                delta, nx, ny = wall_evaluate(xm, ym)
                if delta > 0.0:
                    fdx, fdy = wall_force(xm, ym, vex, vey)
                    in_wall = True
                else:
                    fdx, fdy, in_wall = 0.0, 0.0, False
                state.nd_x, state.nd_y = nx, ny
            st = state
            st.t_s = t
            st.fd_x, st.fd_y, st.in_wall = fdx, fdy, in_wall
            st.v_x, st.v_y, st.fh_x, st.fh_y = vex, vey, fmx, fmy
            st.gap_m = wall_gap(xm, ym)
            st.x_meas_m, st.y_meas_m = xm, ym
            dfx, dfy = ctrl.desired_force(st) if own_desired else (fdx, fdy)
            tqx, tqy = a11 * fmx + a21 * fmy, a12 * fmx + a22 * fmy
            en = enabled.tolist()  # ControlState.brake_enabled: the FME over that subset
            if all(en):
                region, fcx, fcy = constrain(
                    dfx, dfy, rx, ry, we, share, tqx, tqy, threshold, tau_out, ax, ay
                )
            else:
                key = tuple(en)
                share_s = subset_shares.get(key)
                if share_s is None:
                    share_s = subset_shares[key] = fme_m.subset_share_matrix(C, en).tolist()
                region, fcx, fcy = constrain(
                    dfx, dfy, rx, ry, we, share_s, tqx, tqy, threshold, tau_out, ax, ay, en
                )
            st.fc_x, st.fc_y, st.region = fcx, fcy, region
            alpha = ctrl.alpha(st) if own_alpha else 1.0
            if alpha < 0.0 or alpha > 1.0:  # NaN passes here: the row check names it
                raise SimulationError(
                    f"controller '{scenario.controller.kind}' returned alpha = {alpha!r}, outside [0, 1]",
                    t,
                    f"tick {k}, region {region}",
                )
            for i, ti in enumerate(tau_out):
                v = abs(alpha * ti)
                cmd[i] = tau_max if v > tau_max else v
            vn = vx * nx + vy * ny
            passivity += force_prev * vn * dt
            force_prev = -alpha * (fcx * nx + fcy * ny)
            passivity_disp += disp_prev * vn * dt
            for i in rng_b:
                brake_force[i] = 0.0
            # Physics: the hand force as generalized forces over all dofs, held over the tick.
            for r, a in enumerate(jx):
                qfa_mv[r] = a * fhx + jy[r] * fhy
            for _ in range(substeps):
                for i, ti in ten_b:
                    v = tau[i]
                    v = tau[i] = v + (cmd[i] - v) * gain
                    fr[ti] = v
                step(m, d)
                u = qvel.tolist()
                u1, u2 = u[da], u[db]
                if friction_rows_only_tendons:
                    # rows ne … ne + nf − 1 are the friction rows; with no dof friction in the
                    # model every one is a tendon's (MuJoCo orders rows by type)
                    ne = d.ne
                    nf = d.nf
                    if nf:
                        ids, forces = d.efc_id.tolist(), d.efc_force.tolist()
                        for r in range(ne, ne + nf):
                            bi = tid_to_brake.get(ids[r])
                            if bi is not None:
                                c1, c2 = c[bi]
                                energy += forces[r] * (c1 * u1 + c2 * u2) * h
                                brake_force[bi] += forces[r]
                else:
                    for r_type, r_id, r_force in zip(
                        d.efc_type.tolist(), d.efc_id.tolist(), d.efc_force.tolist()
                    ):
                        if r_type == _FRICTION_TENDON and r_id in tid_to_brake:
                            bi = tid_to_brake[r_id]
                            ci = c[bi]
                            energy += r_force * (ci[0] * u1 + ci[1] * u2) * h
                            brake_force[bi] += r_force
            # The displayed force: the tick's mean brake torques τ as base-joint torques Cᵀ τ,
            # through J⁻ᵀ of the true base-joint Jacobian at the tick's start.
            jt1 = jt2 = 0.0
            for i, c1, c2, _, _ in col:
                jt1 += c1 * brake_force[i]
                jt2 += c2 * brake_force[i]
            jt1, jt2 = jt1 * inv_substeps, jt2 * inv_substeps
            _, _, b11, b12, b21, b22 = fj(q1, q2)
            detb = b11 * b22 - b12 * b21
            dispx, dispy = (b22 * jt1 - b21 * jt2) / detb, (b11 * jt2 - b12 * jt1) / detb
            disp_prev = -(dispx * nx + dispy * ny)
            for wn in warnings:
                if wn.number:
                    raise SimulationError(
                        f"MuJoCo warning {_warning_names(d)} (bad state, simulation reset)",
                        t,
                        f"q = ({q1:.4f}, {q2:.4f}) rad, hand force = ({fhx:.3g}, {fhy:.3g}) N, "
                        f"brake commands = ({', '.join(f'{v:.3g}' for v in cmd)}) N·m",
                    )
            delta_true = -wall_gap(x, y)
            pack_row(
                buffer,
                k * row_bytes,
                t,
                q1,
                q2,
                x,
                y,
                vx,
                vy,
                xm,
                ym,
                vex,
                vey,
                *[ci[0] * dq1 + ci[1] * dq2 for ci in c],
                *we,
                fdx,
                fdy,
                dfx,
                dfy,
                fcx,
                fcy,
                alpha * fcx,
                alpha * fcy,
                fhx,
                fhy,
                fmx,
                fmy,
                alpha,
                region,
                *cmd,
                *tau,
                delta_true if delta_true > 0.0 else 0.0,
                passivity,
                energy,
                dispx,
                dispy,
                passivity_disp,
            )
            if k + 1 - last_chunk >= chunk_ticks:
                last_chunk = end_chunk(rec, last_chunk, k + 1, n_ticks, on_chunk, progress)
        k = n_ticks
    except KeyboardInterrupt:
        completed = False
    except (ArithmeticError, ValueError) as err:
        if isinstance(err, ScenarioError):
            raise
        raise SimulationError(
            f"numerical fault in the control loop ({type(err).__name__}: {err})",
            k * dt,
            f"tick {k}, q = ({q1:.4f}, {q2:.4f}) rad",
        ) from err
    rec.n = k
    _check_all_warnings(d, rec.n * dt)
    _check_finite(rec, last_chunk, rec.n)
    if on_chunk is not None and rec.n > last_chunk:
        on_chunk(rec, last_chunk, rec.n)
    return rec, completed
