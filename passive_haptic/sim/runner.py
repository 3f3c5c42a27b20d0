"""The runner: a scenario in, a `RunResult` (metrics and recorded signals) out.

One control tick (1 kHz by default):
  1. read the true state; quantized encoders → joint angles (C⁻¹) → measured handle position;
     backward-difference, low-pass shaft rates (+ noise) → estimated handle velocity G θ̇B;
  2. the operator's hand force from the true state; the F/T reading adds bias, then noise;
  3. at the virtual-environment rate, Fd = k δ n from the measured position, then held;
  4. controller.desired_force → passive constraint and region II scaling (`fme.constrain`)
     → controller.alpha → brake commands |α Gᵀ Fc|, clipped to the brake limit;
  5. the common passivity observer W(k) = W(k−1) + f(k−1) v(k) Δt (SPEC §5);
  6. physics substeps: each moves the brake torques through their lag, writes them into the
     tendons' frictionloss and calls mj_step; the hand force is held over the tick.
The loop works on raw `mujoco` structs and Python floats; all noise is drawn before the loop.
"""

from __future__ import annotations

import dataclasses
import math
import struct
import time
from typing import Any, Callable

import mujoco
import numpy as np

from passive_haptic.analysis import metrics
from passive_haptic.control import fme
from passive_haptic.control.controllers import ControlState, Controller
from passive_haptic.device.model import Physics
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.scenario import Scenario
from passive_haptic.sim import setup
from passive_haptic.sim.recording import WIDTH, Recording
from passive_haptic.sim.setup import initial_joint_angles, make_controller  # noqa: F401

_BAD_STATE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)
_NOISE_BLOCK_TICKS = 4096
DIVERGENCE_SPEED_M_PER_S = 100.0  # a handle faster than this has diverged


@dataclasses.dataclass
class RunResult:
    """What a run gives back.

    Attributes:
      scenario: the scenario that ran (controller kind as run).
      controller: the controller name.
      metrics: SPEC §7 metrics (plus `completed`, `brake_saturation_fraction`).
      recording: the signals, `result.recording["alpha"]` etc.
      completed: False if interrupted (the recording holds what was reached).
      physics: the final physics (for inspection).
    """

    scenario: Scenario
    controller: str
    metrics: dict[str, Any]
    recording: Recording
    completed: bool
    physics: Physics


def run_scenario(
    scenario: Scenario,
    controller: str | None = None,
    progress: Callable[[float], None] | None = None,
    on_chunk: Callable[[Recording, int, int], None] | None = None,
    chunk_ticks: int = 250,
) -> RunResult:
    """Runs one scenario headless.

    Args:
      scenario: a validated scenario (`passive_haptic.scenario.load`).
      controller: a controller name overriding `[controller] kind`.
      progress: called with the fraction done, every `chunk_ticks` ticks.
      on_chunk: called with (recording, first_row, end_row) every `chunk_ticks` ticks and at
        the end (live trace streaming).
      chunk_ticks: ticks between callbacks.

    Returns:
      RunResult. Ctrl-C stops the run cleanly: completed = False, the signals up to then kept.

    Raises:
      ScenarioError: unknown controller.
      SimulationError: NaN, divergence or a MuJoCo warning, with the time and state.
    """
    if not setup.is_arm(scenario):  # any other device: the m-brake runner
        from passive_haptic.sim import runner_m

        return runner_m.run_scenario(scenario, controller, progress, on_chunk, chunk_ticks)
    run = setup.prepare(scenario, controller)
    scenario, physics = run.scenario, run.physics
    started = time.perf_counter()
    rec, completed = _loop(run, progress, on_chunk, chunk_ticks)
    wall_time = time.perf_counter() - started
    values = metrics.compute(rec, scenario)
    values["sim_time_s"] = rec.n * scenario.control_period_s
    values["wall_time_s"] = wall_time
    values["completed"] = completed
    return RunResult(scenario, scenario.controller.kind, values, rec, completed, physics)


def _loop(run: setup.RunSetup, progress, on_chunk, chunk_ticks):
    # Bit for bit equal to the plain `passive_haptic.sim.reference.run_reference`
    # (tests/test_fastpath.py): a change to the arithmetic here goes there too, same grouping.
    scenario, geometry, ctrl = run.scenario, run.geometry, run.controller
    m, d = run.physics.model.ptr, run.physics.data.ptr
    dev = scenario.device
    n_ticks = scenario.n_ticks
    dt = scenario.control_period_s
    substeps = scenario.substeps
    h = m.opt.timestep
    rec = Recording(n_ticks)
    # Rows go straight into the table's buffer: one struct pack per tick, no numpy call.
    pack_row, row_bytes, buffer = struct.Struct(f"{WIDTH}d").pack_into, 8 * WIDTH, rec.table.data

    # Geometry and coupling, from the model.
    bx, by = geometry.base_m
    l1, l2 = geometry.link1_m, geometry.link2_m
    C = geometry.coupling
    c11, c12, c21, c22 = (float(v) for v in C.ravel())
    Ci = np.linalg.inv(C)
    i11, i12, i21, i22 = (float(v) for v in Ci.ravel())

    # Sensors, brakes, wall, observer constants.
    quantum = run.quantum_rad
    beta = run.filter_gain
    threshold = dev.stick_threshold_rad_per_s
    tau_max = dev.brake_max_torque_N_m
    gain = run.lag_gain
    # The noise (drawn in `setup`) goes to the loop as Python lists one block at a time (a list
    # of a whole long run would cost ~80 bytes per value).
    ft_all, vel_all = run.ft_noise_N, run.velocity_noise_rad_per_s
    ft_noise = vel_noise = None
    block_start = block_end = 0
    bias_x, bias_y = dev.ft_bias_N
    has_bias = bias_x != 0.0 or bias_y != 0.0
    # The wall at the VE rate (a method call 50 times a second); its gap at the control rate.
    wall_evaluate, wall_force, wall_gap = run.wall.evaluate, run.wall.desired_force, run.wall.gap
    ticks_per_update = scenario.ticks_per_update
    hand = run.operator.force
    state = ControlState(dt)
    state.coupling[:] = C
    state.stick_threshold_rad_per_s = threshold
    _, nx, ny = wall_evaluate(*scenario.operator.start_m)  # n_d while Fd = 0: the nearest normal
    state.nd_x, state.nd_y = nx, ny
    desired_force, alpha_of = ctrl.desired_force, ctrl.alpha
    # The base class's hooks return Fd and 1.0: skip the calls, same values.
    own_desired = type(ctrl).desired_force is not Controller.desired_force
    own_alpha = type(ctrl).alpha is not Controller.alpha
    constrain = fme.constrain
    fill_arrays = ctrl.reads_device_arrays
    # memoryviews of the arrays' buffers (float items; typed Any: mypy types them as ints)
    shaft_rate: Any = state.shaft_rate_rad_per_s.data
    G: Any = state.G.reshape(-1).data  # G row-major, flat (a view: same memory)

    qpos, qvel, qfa = d.qpos, d.qvel, d.qfrc_applied
    qfc, friction = d.qfrc_constraint, m.tendon_frictionloss
    warnings = [d.warning[int(w)] for w in _BAD_STATE_WARNINGS]
    step = mujoco.mj_step
    sin, cos = math.sin, math.cos

    q1, q2 = qpos.tolist()
    prev1 = round((c11 * q1 + c12 * q2) / quantum) * quantum
    prev2 = round((c21 * q1 + c22 * q2) / quantum) * quantum
    w1 = w2 = 0.0
    # A non-default shaft-rate estimator (`device.velocity_estimator`), primed with the start.
    estimate: Callable[[float, float], tuple[float, float]] | None = None
    if run.rate_estimators is not None:
        est1, est2 = run.rate_estimators
        est1.update(prev1)
        est2.update(prev2)
        update1, update2 = est1.update, est2.update
        estimate = lambda a, b: (update1(a), update2(b))  # noqa: E731
    fdx = fdy = 0.0
    in_wall = False
    tau1 = tau2 = 0.0
    passivity = 0.0
    force_prev = 0.0  # −Fc'(k−1)·n_d
    passivity_disp = disp_prev = 0.0  # the observer on the displayed force, −F(k−1)·n_d
    inv_substeps = 1.0 / substeps
    energy = 0.0
    completed = True
    k = 0
    last_chunk = 0
    try:
        for k in range(n_ticks):
            if k >= block_end:
                block_start, block_end = k, min(k + _NOISE_BLOCK_TICKS, n_ticks)
                if ft_all is not None:
                    ft_noise = ft_all[block_start:block_end].tolist()
                if vel_all is not None:
                    vel_noise = vel_all[block_start:block_end].tolist()
            t = k * dt
            q1, q2 = qpos.tolist()
            dq1, dq2 = qvel.tolist()
            if not (math.isfinite(q1) and math.isfinite(q2) and math.isfinite(dq1) and math.isfinite(dq2)):
                raise SimulationError("non-finite state", t, f"q = ({q1}, {q2}), q̇ = ({dq1}, {dq2})")
            # True kinematics.
            s1, co1, s12, co12 = sin(q1), cos(q1), sin(q1 + q2), cos(q1 + q2)
            x, y = bx + l1 * co1 + l2 * co12, by + l1 * s1 + l2 * s12
            j11, j12, j21, j22 = -l1 * s1 - l2 * s12, -l2 * s12, l1 * co1 + l2 * co12, l2 * co12
            vx, vy = j11 * dq1 + j12 * dq2, j21 * dq1 + j22 * dq2
            if vx * vx + vy * vy > DIVERGENCE_SPEED_M_PER_S**2:
                raise SimulationError(
                    f"divergence: handle speed above {DIVERGENCE_SPEED_M_PER_S:g} m/s",
                    t,
                    f"v = ({vx:.3g}, {vy:.3g}) m/s, q = ({q1:.4f}, {q2:.4f})",
                )
            # Encoders, measured kinematics, shaft-rate estimate.
            m1 = round((c11 * q1 + c12 * q2) / quantum) * quantum
            m2 = round((c21 * q1 + c22 * q2) / quantum) * quantum
            qm1, qm2 = i11 * m1 + i12 * m2, i21 * m1 + i22 * m2
            s1, co1, s12, co12 = sin(qm1), cos(qm1), sin(qm1 + qm2), cos(qm1 + qm2)
            xm, ym = bx + l1 * co1 + l2 * co12, by + l1 * s1 + l2 * s12
            a11, a12, a21, a22 = -l1 * s1 - l2 * s12, -l2 * s12, l1 * co1 + l2 * co12, l2 * co12
            if estimate is None:
                w1 += beta * ((m1 - prev1) / dt - w1)
                w2 += beta * ((m2 - prev2) / dt - w2)
            else:
                w1, w2 = estimate(m1, m2)
            prev1, prev2 = m1, m2
            if vel_noise is not None:
                e1, e2 = vel_noise[k - block_start]
                we1, we2 = w1 + e1, w2 + e2
            else:
                we1, we2 = w1, w2
            g11, g12 = a11 * i11 + a12 * i21, a11 * i12 + a12 * i22
            g21, g22 = a21 * i11 + a22 * i21, a21 * i12 + a22 * i22
            vex, vey = g11 * we1 + g12 * we2, g21 * we1 + g22 * we2
            # Hand and F/T sensor.
            fhx, fhy = hand(t, x, y, vx, vy)
            fmx, fmy = (fhx + bias_x, fhy + bias_y) if has_bias else (fhx, fhy)
            if ft_noise is not None:
                e1, e2 = ft_noise[k - block_start]
                fmx, fmy = fmx + e1, fmy + e2
            # Virtual environment at its own rate, zero-order hold (force and its normal n_d).
            if k % ticks_per_update == 0:
                delta, nx, ny = wall_evaluate(xm, ym)
                if delta > 0.0:
                    fdx, fdy = wall_force(xm, ym, vex, vey)
                    in_wall = True
                else:
                    fdx, fdy, in_wall = 0.0, 0.0, False
                state.nd_x, state.nd_y = nx, ny
            # Controller pipeline.
            st = state
            st.t_s = t
            st.fd_x, st.fd_y, st.in_wall = fdx, fdy, in_wall
            st.v_x, st.v_y, st.fh_x, st.fh_y = vex, vey, fmx, fmy
            if fill_arrays:  # only for a controller that reads them (ControlState)
                shaft_rate[0], shaft_rate[1] = we1, we2  # memoryviews: half numpy's cost
                G[0], G[1], G[2], G[3] = g11, g12, g21, g22
            st.gap_m = wall_gap(xm, ym)
            st.x_meas_m, st.y_meas_m = xm, ym
            dfx, dfy = desired_force(st) if own_desired else (fdx, fdy)
            region, fcx, fcy, t1, t2 = constrain(dfx, dfy, g11, g12, g21, g22, we1, we2, fmx, fmy, threshold)
            st.fc_x, st.fc_y, st.region = fcx, fcy, region
            alpha = alpha_of(st) if own_alpha else 1.0
            if alpha < 0.0 or alpha > 1.0:  # NaN passes here: the row check names it
                raise SimulationError(
                    f"controller '{scenario.controller.kind}' returned alpha = {alpha!r}, outside [0, 1]",
                    t,
                    f"tick {k}, region {region}",
                )
            cmd1, cmd2 = abs(alpha * t1), abs(alpha * t2)
            if cmd1 > tau_max:
                cmd1 = tau_max
            if cmd2 > tau_max:
                cmd2 = tau_max
            # Common passivity observer along n_d, true velocity.
            vn = vx * nx + vy * ny
            passivity += force_prev * vn * dt
            force_prev = -alpha * (fcx * nx + fcy * ny)
            passivity_disp += disp_prev * vn * dt
            # Physics: hand force held, brake lag per physics step.
            qfa[0] = j11 * fhx + j21 * fhy
            qfa[1] = j12 * fhx + j22 * fhy
            g1 = g2 = 0.0  # the brakes' joint torques summed over the substeps
            for _ in range(substeps):
                tau1 += (cmd1 - tau1) * gain
                tau2 += (cmd2 - tau2) * gain
                friction[0] = tau1
                friction[1] = tau2
                step(m, d)
                f1, f2 = qfc.tolist()
                u1, u2 = qvel.tolist()
                energy += (f1 * u1 + f2 * u2) * h
                g1 += f1
                g2 += f2
            # The displayed force: the tick's mean brake joint torque through J⁻ᵀ (tick start).
            g1, g2 = g1 * inv_substeps, g2 * inv_substeps
            det = j11 * j22 - j12 * j21
            dispx, dispy = (j22 * g1 - j21 * g2) / det, (j11 * g2 - j12 * g1) / det
            disp_prev = -(dispx * nx + dispy * ny)
            for w in warnings:
                if w.number:
                    raise SimulationError(
                        f"MuJoCo warning {_warning_names(d)} (bad state, simulation reset)",
                        t,
                        f"q = ({q1:.4f}, {q2:.4f}) rad, hand force = ({fhx:.3g}, {fhy:.3g}) N, "
                        f"brake commands = ({cmd1:.3g}, {cmd2:.3g}) N·m",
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
                c11 * dq1 + c12 * dq2,
                c21 * dq1 + c22 * dq2,
                we1,
                we2,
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
                cmd1,
                cmd2,
                tau1,
                tau2,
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
    except (ArithmeticError, ValueError) as err:  # e.g. a division by zero in a controller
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


def end_chunk(rec: Recording, start: int, end: int, n_ticks: int, on_chunk, progress) -> int:
    """Closes the chunk of ticks [start, end) (every `chunk_ticks`, shared by both loops): checks
    its rows are finite, hands it to `on_chunk`, reports progress. Returns `end`."""
    rec.n = end
    _check_finite(rec, start, end)
    if on_chunk is not None:
        on_chunk(rec, start, end)
    if progress is not None:
        progress(end / n_ticks)
    return end


def _check_finite(rec: Recording, start: int, end: int) -> None:
    """Raises SimulationError at the first recorded tick in [start, end) holding a NaN or inf.

    A NaN brake command or desired force would not stop the physics (MuJoCo ignores a NaN
    frictionloss: the brake silently releases), so the recorded rows are scanned once per
    chunk and the fault is reported with the time of the row it first appears in.
    """
    rows = rec.table[start:end]
    bad = ~np.isfinite(rows)
    if not bad.any():
        return
    i, col = (int(v) for v in np.argwhere(bad)[0])
    columns = rec.columns
    name = next(
        n for n, c in columns.items() if (col == c if isinstance(c, int) else c.start <= col < c.stop)
    )
    row = rows[i]
    q, cmd = row[columns["q_rad"]], row[columns["brake_command_N_m"]]
    rec.n = start + i
    raise SimulationError(
        f"non-finite {name} (NaN or inf)",
        float(row[columns["t_s"]]),
        f"tick {start + i}, q = ({q[0]:.4f}, {q[1]:.4f}) rad, alpha = "
        f"{row[columns['alpha']]:.4g}, brake commands = "
        f"({', '.join(f'{c:.3g}' for c in cmd)}) N·m",
    )


def _warning_names(d) -> str:
    return ", ".join(mujoco.mjtWarning(i).name for i, w in enumerate(d.warning) if w.number)


def _check_all_warnings(d, t):
    for i, w in enumerate(d.warning):
        if w.number:
            name = mujoco.mjtWarning(i).name
            raise SimulationError(f"MuJoCo warning {name} (x{w.number}, last info {w.lastinfo})", t)
