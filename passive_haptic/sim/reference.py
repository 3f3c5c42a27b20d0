r"""A plain reference implementation of the control loop, for checking the fast runner.

`passive_haptic.sim.runner._loop` is written for speed: scalar locals, hoisted lookups, rows packed
straight into the recording's buffer. This module does the same computation the plain way:
small named functions, 2×2 matrices as tuples of rows, a fresh `ControlState` every tick, one
dict per recorded row. `tests/test_fastpath.py` runs both on the same scenarios and requires the
recorded tables to be equal bit for bit, as MuJoCo's own rollout tests do for `rollout`.

"Same math" is meant literally: floating-point addition is not associative, so every formula here
groups its terms as the runner does (e.g. x = (bx + l1 cos θ1) + l2 cos(θ1 + θ2)), and the brake
torques of region II are the realizable desired torques scaled by the same factor as Fc (equal to
Gᵀ Fc in exact arithmetic, but not in floating point). The tick itself is documented in
`passive_haptic.sim.runner`. The reference does not detect faults (NaN, divergence, MuJoCo warnings)
and has no callbacks: it is for comparing, not for running experiments.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from passive_haptic.control import fme
from passive_haptic.control.controllers import ControlState
from passive_haptic.sim import setup
from passive_haptic.sim.recording import COLUMNS, Recording


def mat_vec(a, v):
    """2×2 matrix (tuple of rows) times a 2-vector."""
    return (a[0][0] * v[0] + a[0][1] * v[1], a[1][0] * v[0] + a[1][1] * v[1])


def mat_t_vec(a, v):
    """Transposed 2×2 matrix times a 2-vector: aᵀ v."""
    return (a[0][0] * v[0] + a[1][0] * v[1], a[0][1] * v[0] + a[1][1] * v[1])


def mat_mul(a, b):
    """Product of two 2×2 matrices."""
    return tuple(tuple(a[i][0] * b[0][j] + a[i][1] * b[1][j] for j in range(2)) for i in range(2))


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


def handle_position(q, geometry):
    """Forward kinematics of the 2R arm: handle (x, y) for joint angles q."""
    bx, by = geometry.base_m
    l1, l2 = geometry.link1_m, geometry.link2_m
    x = bx + l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1])
    y = by + l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1])
    return (x, y)


def handle_jacobian(q, geometry):
    """J = ∂x/∂q as a tuple of rows."""
    l1, l2 = geometry.link1_m, geometry.link2_m
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return ((-l1 * s1 - l2 * s12, -l2 * s12), (l1 * c1 + l2 * c12, l2 * c12))


def quantize(angle, quantum):
    """An encoder reading: the angle rounded to whole counts."""
    return round(angle / quantum) * quantum


def brake_realizable(tau_desired, shaft_rate, tau_hand, threshold):
    """Karnopp's passive constraint for one brake (SPEC §4)."""
    if abs(shaft_rate) > threshold:  # slip: the torque must oppose the motion
        return tau_desired * shaft_rate < 0.0
    return tau_desired * tau_hand < 0.0  # stick: it must oppose the hand's torque


def passive_constraint(fd, G, shaft_rates, hand_force, threshold):
    """Passive constraint and force approximation (SPEC §4), written out.

    Returns:
      (region, Fc, brake torques making Fc).
    """
    zero = (0.0, 0.0)
    if fd[0] == 0.0 and fd[1] == 0.0:
        return fme.REGION_NONE, zero, zero
    tau_d = mat_t_vec(G, fd)
    tau_h = mat_t_vec(G, hand_force)
    ok = [brake_realizable(tau_d[i], shaft_rates[i], tau_h[i], threshold) for i in range(2)]
    if all(ok):
        return fme.REGION_I, fd, tau_d
    if not any(ok):
        return fme.REGION_ACTIVE, zero, zero
    tau = tuple(tau_d[i] if ok[i] else 0.0 for i in range(2))
    # R = G⁻ᵀ τ by Cramer's rule on Gᵀ R = τ.
    (g11, g12), (g21, g22) = G
    det = g11 * g22 - g12 * g21
    if det == 0.0:  # singular pose: nothing to scale, as `fme.constrain`
        return fme.REGION_ACTIVE, zero, zero
    r = ((g22 * tau[0] - g21 * tau[1]) / det, (g11 * tau[1] - g12 * tau[0]) / det)
    along = dot(r, fd)
    if along <= 0.0:
        return fme.REGION_ACTIVE, zero, zero
    scale = dot(fd, fd) / along
    return fme.REGION_II, (r[0] * scale, r[1] * scale), (tau[0] * scale, tau[1] * scale)


def ft_reading(hand, bias, noise):
    """The F/T sensor's reading: the hand force, plus the constant bias, plus this tick's noise."""
    biased = hand if bias[0] == 0.0 and bias[1] == 0.0 else tuple(hand[i] + bias[i] for i in range(2))
    return biased if noise is None else tuple(biased[i] + float(noise[i]) for i in range(2))


def control_state(dt, t, fd, in_wall, n, vel_est, hand_meas, rate_est, G, pos_meas) -> ControlState:
    """A fresh `ControlState` for one tick (what the controller reads)."""
    state = ControlState(dt)
    state.t_s = t
    state.fd_x, state.fd_y, state.in_wall = fd[0], fd[1], in_wall
    state.nd_x, state.nd_y = n
    state.v_x, state.v_y = vel_est
    state.fh_x, state.fh_y = hand_meas
    state.shaft_rate_rad_per_s[:] = rate_est
    state.G[:] = G
    state.x_meas_m, state.y_meas_m = pos_meas
    return state


def physics_substeps(model, data, substeps, command, brake_torque, lag, brake_energy) -> tuple:
    """The tick's physics steps: each moves the brake torques (in place) through their lag
    toward the commands, sets the brakes' frictionloss, steps MuJoCo and adds the brakes' work
    (qfrc_constraint · qvel · h). Returns the brake energy after the tick and the brakes' joint
    torques (qfrc_constraint: the arm has no other constraint) averaged over the tick."""
    h = model.opt.timestep
    total = [0.0, 0.0]
    for _ in range(substeps):
        for i in range(2):
            brake_torque[i] += (command[i] - brake_torque[i]) * lag
            model.tendon_frictionloss[i] = brake_torque[i]
        mujoco.mj_step(model, data)
        brake_energy += (
            float(data.qfrc_constraint[0]) * float(data.qvel[0])
            + float(data.qfrc_constraint[1]) * float(data.qvel[1])
        ) * h
        total = [total[i] + float(data.qfrc_constraint[i]) for i in range(2)]
    return brake_energy, tuple(v * (1.0 / substeps) for v in total)


def displayed_force(J, joint_torque):
    """The handle force F with Jᵀ F = the brakes' joint torques (Cramer's rule on Jᵀ)."""
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0]
    return (
        (J[1][1] * joint_torque[0] - J[1][0] * joint_torque[1]) / det,
        (J[0][0] * joint_torque[1] - J[0][1] * joint_torque[0]) / det,
    )


def recording_of(rows, n_ticks) -> Recording:
    """The recorded rows (dicts of named signals) as a `Recording`."""
    rec = Recording(n_ticks)
    for k, row in enumerate(rows):
        for name, value in row.items():
            rec.table[k, COLUMNS[name]] = value
    rec.n = len(rows)
    return rec


def run_reference(scenario, controller: str | None = None) -> Recording:
    """Runs the scenario with the plain loop and returns its recording.

    Args:
      scenario: a validated scenario.
      controller: a controller name overriding `[controller] kind`.
    """
    run = setup.prepare(scenario, controller)
    scenario, ctrl, geometry, wall = run.scenario, run.controller, run.geometry, run.wall
    dev = scenario.device
    model, data = run.physics.model.ptr, run.physics.data.ptr
    n_ticks, dt = scenario.n_ticks, scenario.control_period_s
    C = tuple(tuple(float(v) for v in row) for row in geometry.coupling)
    C_inv = tuple(tuple(float(v) for v in row) for row in np.linalg.inv(geometry.coupling))
    quantum, beta, lag = run.quantum_rad, run.filter_gain, run.lag_gain
    ft_noise, vel_noise = run.ft_noise_N, run.velocity_noise_rad_per_s
    operator = run.operator
    _, *n = wall.evaluate(*scenario.operator.start_m)

    q = (float(data.qpos[0]), float(data.qpos[1]))
    encoder_prev = tuple(quantize(a, quantum) for a in mat_vec(C, q))
    rate_filtered = (0.0, 0.0)
    estimators = run.rate_estimators  # None: the default filtered difference, inline below
    if estimators is not None:
        for est, start in zip(estimators, encoder_prev):
            est.update(start)
    fd = (0.0, 0.0)
    in_wall = False
    brake_torque = [0.0, 0.0]
    passivity = 0.0
    observer_force_prev = 0.0
    passivity_displayed = displayed_force_prev = 0.0
    brake_energy = 0.0
    rows = []
    for k in range(n_ticks):
        t = k * dt
        q = (float(data.qpos[0]), float(data.qpos[1]))
        dq = (float(data.qvel[0]), float(data.qvel[1]))
        # True kinematics.
        pos = handle_position(q, geometry)
        J = handle_jacobian(q, geometry)
        vel = mat_vec(J, dq)
        # Encoders → measured joint angles → measured kinematics and G = J C⁻¹.
        encoder = tuple(quantize(a, quantum) for a in mat_vec(C, q))
        q_meas = mat_vec(C_inv, encoder)
        pos_meas = handle_position(q_meas, geometry)
        G = mat_mul(handle_jacobian(q_meas, geometry), C_inv)
        # Shaft rates: backward difference, low-pass, noise.
        raw_rate = tuple((encoder[i] - encoder_prev[i]) / dt for i in range(2))
        if estimators is None:
            rate_filtered = tuple(
                rate_filtered[i] + beta * (raw_rate[i] - rate_filtered[i]) for i in range(2)
            )
        else:
            rate_filtered = tuple(est.update(encoder[i]) for i, est in enumerate(estimators))
        encoder_prev = encoder
        rate_est = (
            rate_filtered
            if vel_noise is None
            else tuple(rate_filtered[i] + float(vel_noise[k, i]) for i in range(2))
        )
        vel_est = mat_vec(G, rate_est)
        # The hand and the F/T sensor.
        hand = operator.force(t, pos[0], pos[1], vel[0], vel[1])
        hand_meas = ft_reading(hand, dev.ft_bias_N, None if ft_noise is None else ft_noise[k])
        # Virtual wall, sampled at its update rate and held.
        if k % scenario.ticks_per_update == 0:
            depth, *n = wall.evaluate(pos_meas[0], pos_meas[1])
            in_wall = depth > 0.0
            fd = wall.desired_force(pos_meas[0], pos_meas[1], *vel_est) if in_wall else (0.0, 0.0)
        # Controller: desired force → passive constraint → α.
        state = control_state(dt, t, fd, in_wall, n, vel_est, hand_meas, rate_est, G, pos_meas)
        state.stick_threshold_rad_per_s = dev.stick_threshold_rad_per_s
        state.gap_m = wall.gap(pos_meas[0], pos_meas[1])
        ctrl_fd = ctrl.desired_force(state)
        region, fc, tau_c = passive_constraint(ctrl_fd, G, rate_est, hand_meas, dev.stick_threshold_rad_per_s)
        state.fc_x, state.fc_y, state.region = fc[0], fc[1], region
        alpha = ctrl.alpha(state)
        command = [min(abs(alpha * tau_c[i]), dev.brake_max_torque_N_m) for i in range(2)]
        # Common passivity observer: previous tick's force, this tick's true velocity.
        passivity += observer_force_prev * dot(vel, n) * dt
        observer_force_prev = -alpha * dot(fc, n)
        passivity_displayed += displayed_force_prev * dot(vel, n) * dt
        # Physics: hand force as joint torques Jᵀ Fh, brakes lag toward their commands.
        data.qfrc_applied[:2] = mat_t_vec(J, hand)
        brake_energy, joint_torque = physics_substeps(
            model, data, scenario.substeps, command, brake_torque, lag, brake_energy
        )
        displayed = displayed_force(J, joint_torque)
        displayed_force_prev = -dot(displayed, n)
        depth_true = -wall.gap(pos[0], pos[1])
        rows.append(
            {
                "t_s": t,
                "q_rad": q,
                "handle_pos_m": pos,
                "handle_vel_m_per_s": vel,
                "handle_pos_meas_m": pos_meas,
                "handle_vel_est_m_per_s": vel_est,
                "shaft_rate_rad_per_s": mat_vec(C, dq),
                "shaft_rate_est_rad_per_s": rate_est,
                "desired_force_N": fd,
                "controller_desired_force_N": ctrl_fd,
                "control_force_N": fc,
                "command_force_N": (alpha * fc[0], alpha * fc[1]),
                "hand_force_N": hand,
                "hand_force_meas_N": hand_meas,
                "alpha": alpha,
                "region": region,
                "brake_command_N_m": command,
                "brake_torque_N_m": list(brake_torque),
                "penetration_m": depth_true if depth_true > 0.0 else 0.0,
                "passivity_J": passivity,
                "brake_energy_J": brake_energy,
                "displayed_force_N": displayed,
                "passivity_displayed_J": passivity_displayed,
            }
        )
    return recording_of(rows, n_ticks)
