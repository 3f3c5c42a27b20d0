r"""A plain reference implementation of the control tick, for checking the fast one.

`passive_haptic.sim.core` is written for speed: floats and lists on one object, hoisted lookups,
rows packed straight into the recording's buffer. This module does the same computation the
plain way: small named functions of vectors (lists), one dict per recorded row, every quantity
recomputed where it is used. `tests/test_fastpath.py` runs both on the same scenarios, on the
arm and on the five-bars, and requires the recorded tables to be equal bit for bit, as MuJoCo's
own rollout tests do for `rollout`.

"Same math" is meant literally: floating-point addition is not associative, so every sum here
adds its terms in the order the core does (left to right, starting from 0 where the core uses
`sum`). Both call the same passive constraint and FME (the paper's two-brake form
`control.force_approximation.constrain_two` when two brakes are enabled, `constrain` otherwise, each
tested against its plain numpy form), the same device kinematics and the same MuJoCo functions;
everything around them is written twice. The reference does not detect faults (NaN, divergence, MuJoCo warnings) and has
no callbacks: it is for comparing, not for running experiments.
"""

from __future__ import annotations


import mujoco
import numpy as np
from typing import TYPE_CHECKING

from passive_haptic.control import force_approximation as fme  # the passive FME, any m
from passive_haptic.control.controllers import ControlState, Controller
from passive_haptic.device import kinematics, sensors
from passive_haptic.device.model import brake_tendon_ids, build_physics, only_brake_rows
from passive_haptic.world import hand, walls
from passive_haptic.errors import ScenarioError
from passive_haptic.sim import resolution, setup
from passive_haptic.sim.recording import Recording

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

_FRICTION_TENDON = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON)


def dot(a, b) -> float:
    """Σ a_i b_i, left to right from 0 (as `sum(map(mul, a, b))`)."""
    total = 0
    for ai, bi in zip(a, b):
        total = total + ai * bi
    return total


def quantize(angle: float, quantum: float) -> float:
    """An encoder reading: the angle rounded to whole counts."""
    return round(angle / quantum) * quantum


def cramer_transpose_solve(J, b):
    """F with Jᵀ F = b for a 2×2 J = (j11, j12, j21, j22) (rows: x, y; columns: q1, q2)."""
    j11, j12, j21, j22 = J
    det = j11 * j22 - j12 * j21
    return (j22 * b[0] - j21 * b[1]) / det, (j11 * b[1] - j12 * b[0]) / det


def reference_forces(J, C):
    """R_i+ = J⁻ᵀ c_iᵀ for every brake row c_i of C (none, all zero, at a singular pose)."""
    j11, j12, j21, j22 = J
    det = j11 * j22 - j12 * j21
    if det == 0.0:
        return [0.0] * len(C), [0.0] * len(C)
    return [(j22 * c[0] - j21 * c[1]) / det for c in C], [(j11 * c[1] - j12 * c[0]) / det for c in C]


def true_state(model, data, kin, site, jac):
    """(q1, q2, x, y, vx, vy, Jsite rows) at this tick's state: through the device's kinematics
    when the base joints are its only dofs, else from MuJoCo's site Jacobian over all dofs."""
    q, v = data.qpos.tolist(), data.qvel.tolist()
    if model.nv == 2:
        (ia, ib), (da, db) = kin.qpos_adr, kin.dof_adr
        x, y, j11, j12, j21, j22 = kin.forward_jacobian(q[ia], q[ib])
        jx, jy = [0.0, 0.0], [0.0, 0.0]
        jx[da], jx[db], jy[da], jy[db] = j11, j12, j21, j22
        return q[ia], q[ib], x, y, j11 * v[da] + j12 * v[db], j21 * v[da] + j22 * v[db], jx, jy
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_jacSite(model, data, jac, None, site)
    x, y, _ = data.site_xpos[site].tolist()
    jx, jy, _ = jac.tolist()
    return q[kin.qpos_adr[0]], q[kin.qpos_adr[1]], x, y, dot(jx, v), dot(jy, v), jx, jy


def add_substep_brake_work(model, data, C, brake_of, only_brakes, da, db, energy):
    """(energy plus the brakes' work Σ τ·θ̇B h of one physics step, their base-joint torques or
    None, their friction-row forces or None)."""
    h = model.opt.timestep
    u = data.qvel.tolist()
    if only_brakes:
        f = data.qfrc_constraint.tolist()
        return energy + dot(f, u) * h, (f[da], f[db]), None
    forces = [0.0] * len(C)
    for r in range(data.nefc):
        if int(data.efc_type[r]) == _FRICTION_TENDON and int(data.efc_id[r]) in brake_of:
            i = brake_of[int(data.efc_id[r])]
            f = float(data.efc_force[r])
            energy = energy + f * (C[i][0] * u[da] + C[i][1] * u[db]) * h
            forces[i] = forces[i] + f
    return energy, None, forces


def run_reference(scenario: Scenario, controller: str | None = None) -> Recording:
    """Runs the scenario with the plain loop and returns its recording.

    Args:
      scenario: a validated scenario.
      controller: a controller name overriding `[controller] kind`.
    """
    scenario = setup.with_controller(resolution.resolve(scenario), controller)
    ctrl = setup.make_controller(scenario)
    if getattr(ctrl, "privileged", False):
        raise ScenarioError(
            f"controller '{ctrl.name}' is a privileged reference whose planner drives the tick "
            "(sim/oracle.py); the plain reference loop cannot run it"
        )
    physics = build_physics(scenario)
    model, data = physics.model.ptr, physics.data.ptr
    kin = kinematics.for_model(model)
    m = kin.n_brakes
    ft_noise, vel_noise = setup.sensor_noise(scenario, m)
    wall = walls.make_wall(scenario.wall)
    data.qpos[:] = kin.qpos_at(scenario.operator.start_m)
    data.qvel[:] = 0.0
    model.tendon_frictionloss[:] = 0.0
    mujoco.mj_forward(model, data)
    operator = hand.make(scenario, wall)
    dev, dt, n_ticks = scenario.device, scenario.control_period_s, scenario.n_ticks
    C = kin.coupling.tolist()
    C_plus = (np.linalg.inv(kin.coupling) if m == 2 else np.linalg.pinv(kin.coupling)).tolist()
    quantum = sensors.quantum_rad(dev.encoder_counts_per_rev)
    beta = sensors.filter_gain(dev.velocity_filter_hz, dt)
    lag = setup.lag_gain(scenario, model.opt.timestep)
    estimators = setup.rate_estimators(scenario, m)
    tendons = brake_tendon_ids(model)
    brake_of = {t: i for i, t in enumerate(tendons)}
    only_brakes = only_brake_rows(model)  # the model analysis, shared with the tick
    da, db = kin.dof_adr
    site, jac = model.site("handle").id, np.zeros((3, model.nv))
    share = fme.share_matrix(kin.coupling).tolist()
    own_desired = type(ctrl).desired_force is not Controller.desired_force
    own_alpha = type(ctrl).alpha is not Controller.alpha

    state = ControlState(dt, m)  # one state for the run: `brake_enabled` persists by design
    state.coupling[:] = kin.coupling
    state.stick_threshold_rad_per_s = dev.stick_threshold_rad_per_s
    _, n_x, n_y = wall.evaluate(*scenario.operator.start_m)
    state.nd_x, state.nd_y = n_x, n_y
    q1, q2 = (float(data.qpos[a]) for a in kin.qpos_adr)
    encoder_prev = [quantize(c[0] * q1 + c[1] * q2, quantum) for c in C]
    if estimators is not None:
        for est, start in zip(estimators, encoder_prev):
            est.update(start)
    filtered = [0.0] * m
    torque = [0.0] * m
    fd, in_wall = (0.0, 0.0), False
    passivity = observer_force = passivity_displayed = displayed_force_n = energy = 0.0
    rows = []
    for k in range(n_ticks):
        t = k * dt
        q1, q2, x, y, vx, vy, jx, jy = true_state(model, data, kin, site, jac)
        true_rates = [c[0] * float(data.qvel[da]) + c[1] * float(data.qvel[db]) for c in C]
        # Encoders → measured base angles (C⁺) → measured pose, Jacobian, G = J C⁺, R_i+.
        encoder = [quantize(c[0] * q1 + c[1] * q2, quantum) for c in C]
        qm = (dot(C_plus[0], encoder), dot(C_plus[1], encoder))
        xm, ym, *J_meas = kin.forward_jacobian(*qm)
        rates = []
        for i in range(m):
            if estimators is None:
                filtered[i] = filtered[i] + beta * ((encoder[i] - encoder_prev[i]) / dt - filtered[i])
            else:
                filtered[i] = estimators[i].update(encoder[i])
            rates.append(filtered[i] + vel_noise[k][i] if vel_noise is not None else filtered[i])
        encoder_prev = encoder
        a11, a12, a21, a22 = J_meas
        G = [[a11 * C_plus[0][i] + a12 * C_plus[1][i] for i in range(m)],
             [a21 * C_plus[0][i] + a22 * C_plus[1][i] for i in range(m)]]  # fmt: skip
        vex, vey = 0.0, 0.0
        for i in range(m):
            vex += G[0][i] * rates[i]
            vey += G[1][i] * rates[i]
        rx, ry = reference_forces(J_meas, C)
        # The hand and the F/T sensor.
        fh = operator.force(t, x, y, vx, vy)
        fm = (fh[0] + dev.ft_bias_N[0], fh[1] + dev.ft_bias_N[1])
        if ft_noise is not None:
            fm = (fm[0] + ft_noise[k][0], fm[1] + ft_noise[k][1])
        # Virtual environment, sampled at its rate and held.
        if k % scenario.ticks_per_update == 0:
            depth, n_x, n_y = wall.evaluate(xm, ym)
            in_wall = depth > 0.0
            fd = wall.desired_force(xm, ym, vex, vey) if in_wall else (0.0, 0.0)
            state.nd_x, state.nd_y = n_x, n_y
        # Controller: desired force → passive constraint and FME → α → commands.
        state.t_s = t
        state.fd_x, state.fd_y, state.in_wall = fd[0], fd[1], in_wall
        state.v_x, state.v_y, state.fh_x, state.fh_y = vex, vey, fm[0], fm[1]
        state.shaft_rate_rad_per_s[:] = rates
        state.G[:] = G
        state.gap_m = wall.gap(xm, ym)
        state.x_meas_m, state.y_meas_m = xm, ym
        dfx, dfy = ctrl.desired_force(state) if own_desired else fd
        hand_torque = (a11 * fm[0] + a21 * fm[1], a12 * fm[0] + a22 * fm[1])
        tau = [0.0] * m
        enabled = state.brake_enabled.tolist()
        sub_share = share if all(enabled) else fme.subset_share_matrix(kin.coupling, enabled).tolist()
        if a11 * a22 - a12 * a21 == 0.0:  # singular measured pose: the FME releases every brake
            region, fcx, fcy = (
                (fme.REGION_NONE if (dfx, dfy) == (0.0, 0.0) else fme.REGION_ACTIVE),
                0.0,
                0.0,
            )
        elif m == 2 and all(enabled):  # two brakes: the paper's form
            region, fcx, fcy, t1, t2 = fme.constrain_two(
                dfx, dfy, G[0][0], G[0][1], G[1][0], G[1][1], rates[0], rates[1], fm[0], fm[1],
                dev.stick_threshold_rad_per_s,
            )  # fmt: skip
            tau = [t1, t2]
        else:
            region, fcx, fcy = fme.constrain(
                dfx, dfy, rx, ry, rates, sub_share, *hand_torque, dev.stick_threshold_rad_per_s, tau,
                [0.0] * m, [0.0] * m, None if all(enabled) else enabled, dev.brake_max_torque_N_m,
            )  # fmt: skip
        state.fc_x, state.fc_y, state.region = fcx, fcy, region
        alpha = ctrl.alpha(state) if own_alpha else 1.0
        command = [min(abs(alpha * tau[i]), dev.brake_max_torque_N_m) for i in range(m)]
        # Observers: the previous tick's force, this tick's true normal velocity.
        v_n = vx * n_x + vy * n_y
        passivity += observer_force * v_n * dt
        observer_force = -alpha * (fcx * n_x + fcy * n_y)
        passivity_displayed += displayed_force_n * v_n * dt
        # Physics: the hand force held, each brake's lag per step.
        data.qfrc_applied[:] = [jx[r] * fh[0] + jy[r] * fh[1] for r in range(model.nv)]
        joint_torque = [0.0, 0.0]
        brake_force = [0.0] * m
        for _ in range(scenario.substeps):
            for i in range(m):
                torque[i] = torque[i] + (command[i] - torque[i]) * lag
                model.tendon_frictionloss[tendons[i]] = torque[i]
            mujoco.mj_step(model, data)
            energy, base, forces = add_substep_brake_work(
                model, data, C, brake_of, only_brakes, da, db, energy
            )
            if base is not None:
                joint_torque = [joint_torque[0] + base[0], joint_torque[1] + base[1]]
            else:
                brake_force = [brake_force[i] + forces[i] for i in range(m)]
        if not only_brakes:
            for i in range(m):
                joint_torque = [
                    joint_torque[0] + C[i][0] * brake_force[i],
                    joint_torque[1] + C[i][1] * brake_force[i],
                ]
        joint_torque = [joint_torque[0] / scenario.substeps, joint_torque[1] / scenario.substeps]
        _, _, *J_true = kin.forward_jacobian(q1, q2)
        displayed = cramer_transpose_solve(J_true, joint_torque)
        displayed_force_n = -(displayed[0] * n_x + displayed[1] * n_y)
        depth_true = -wall.gap(x, y)
        rows.append(
            {
                "t_s": t,
                "q_rad": (q1, q2),
                "handle_pos_m": (x, y),
                "handle_vel_m_per_s": (vx, vy),
                "handle_pos_meas_m": (xm, ym),
                "handle_vel_est_m_per_s": (vex, vey),
                "shaft_rate_rad_per_s": true_rates,
                "shaft_rate_est_rad_per_s": rates,
                "desired_force_N": fd,
                "controller_desired_force_N": (dfx, dfy),
                "control_force_N": (fcx, fcy),
                "command_force_N": (alpha * fcx, alpha * fcy),
                "hand_force_N": fh,
                "hand_force_meas_N": fm,
                "alpha": alpha,
                "region": region,
                "brake_command_N_m": command,
                "brake_torque_N_m": list(torque),
                "penetration_m": depth_true if depth_true > 0.0 else 0.0,
                "passivity_J": passivity,
                "brake_energy_J": energy,
                "displayed_force_N": displayed,
                "passivity_displayed_J": passivity_displayed,
            }
        )
    rec = Recording(n_ticks, m)
    for k, row in enumerate(rows):
        for name, value in row.items():
            rec.table[k, rec.columns[name]] = value
    rec.n = len(rows)
    return rec
