r"""A suite task as a `dm_env.Environment`: the agent is the brake controller.

The scripted or replayed hand, the virtual wall, the sensors and the brake lag are part of the
environment; the agent chooses, every control tick, one scale factor per brake,

    α ∈ [0, 1]^m,   brake i's command  τcmd_i = min(|α_i · τc_i|, τmax),

where τc = Gᵀ Fc are the brake torques of the runner's passive constraint and region II scaling
(`passive_haptic.control.fme.constrain`) applied to the virtual environment's held desired force
Fd. With α_1 = … = α_m = α this is exactly the runner's pipeline with a controller whose
`alpha()` returned α and whose `desired_force()` is the default (Fd): `none`, `direct`,
`indirect`, `direct_impedance`, `indirect_robust`. A law that reshapes the force before the
passive constraint (`tdpc`, `sdof`, `band`) cannot be written as an α policy on this Fc.

One `step` is `ticks_per_step` control ticks (default 1, i.e. 1 ms at the shipped 1 kHz), the
action held over them. Each tick follows `passive_haptic.sim.reference` (the plain loop the fast
runner is checked against bit for bit) with the same arithmetic grouping, so a policy that
reproduces a controller's α gives the runner's recorded table bit for bit
(tests/test_suite_env.py).

Observation (dict of float64 arrays, m brakes; measured quantities as a controller sees them):

  ============================  =====  ==================================================
  joint_angles_rad              (2,)   from the quantized encoders, C⁻¹ θB
  shaft_rates_rad_per_s         (m,)   estimated: backward difference, low-pass, noise
  ft_force_N                    (2,)   F/T reading of the hand force (bias, noise)
  desired_force_N               (2,)   Fd, the wall's force, zero-order hold
  desired_force_normal          (2,)   n_d, the unit direction of Fd (the wall normal if Fd = 0)
  control_force_N               (2,)   Fc after the passive constraint (what α scales)
  brake_torques_available_N_m   (m,)   τc = Gᵀ Fc: the command at α_i = 1 before the limit
  handle_pos_m                  (2,)   from the encoders
  handle_vel_m_per_s            (2,)   estimated, G θ̇B
  force_map                     (2, m) G = J C⁻¹ at the measured pose (v = G θ̇B)
  penetration_m                 ()     max(0, −gap) at the measured position, control rate
  gap_m                         ()     signed distance outside the surface (< 0 inside)
  region                        ()     `fme.REGION_*` of Fc
  in_wall                       ()     1.0 if the held VE sample is inside the wall
  time_s                        ()     time of the tick the next action applies to
  ============================  =====  ==================================================

Reward per control tick k (summed over the ticks of a step), all terms ≤ 0:

    r_k = −δ_k / δ_scale − c_entry · e_k − max(0, A_k − A_{k−1}) / W_scale
          − c_drag · max(0, Fh_t,k) / F_scale,        A_k = max(0, −W_k)

with δ_k the true penetration after the tick's physics, e_k = 1 on a wall entry (the metrics'
hysteresis, `analysis.metrics.CONTACT_HYSTERESIS_M`), W the common passivity observer (SPEC §5)
and A its active part (every increase of A costs, a recovery earns nothing back), and Fh_t the
hand force along the direction of travel while in contact (as `mean_tangential_hand_force_N`:
positive when the hand pushes forward against a retarding brake, i.e. drag). Defaults: δ_scale = 1 mm, c_entry = 1, W_scale = 1 mJ,
c_drag = 0.01, F_scale = the operator's `max_force_N`. So it prefers following the surface
shallowly (low δ), without chatter (few entries), passively (no active observer energy) and
freely (little retarding force).

Episodes last the scenario's `duration_s`; the last step is a truncation (discount 1). A MuJoCo
warning, a non-finite state or a diverging handle raise `SimulationError`, as in the runner.
"""

from __future__ import annotations

import math
from typing import Any

import dm_env
import mujoco
import numpy as np
from dm_env import specs

from passive_haptic.analysis import metrics
from passive_haptic.analysis.metrics import CONTACT_HYSTERESIS_M
from passive_haptic.control import fme, fme_m
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.scenario import Scenario
from passive_haptic.sim import setup
from passive_haptic.sim.recording import COLUMNS, Recording
from passive_haptic.sim.reference import displayed_force, handle_jacobian, handle_position, quantize
from passive_haptic.sim.runner import DIVERGENCE_SPEED_M_PER_S

_BAD_STATE = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


def _mat_vec(a, v):
    """Matrix (list of rows) times vector, each row summed left to right as the runner does."""
    out = []
    for row in a:
        acc = row[0] * v[0]
        for j in range(1, len(v)):
            acc = acc + row[j] * v[j]
        out.append(acc)
    return out


def _mat_t_vec(a, v):
    """aᵀ v, summed over rows in order."""
    return _mat_vec([[a[i][j] for i in range(len(a))] for j in range(len(a[0]))], v)


def _mat_mul(a, b):
    return [
        [sum_ordered([a[i][k] * b[k][j] for k in range(len(b))]) for j in range(len(b[0]))]
        for i in range(len(a))
    ]


def sum_ordered(terms):
    """Left-to-right sum without a leading 0.0 (so −0.0 stays −0.0, as in the runner)."""
    acc = terms[0]
    for t in terms[1:]:
        acc = acc + t
    return acc


class BrakeEnv(dm_env.Environment):
    """One scenario as a dm_env environment (module docstring: action, observation, reward).

    Args:
      scenario: a validated scenario (its `[controller]` is not used: the agent controls).
      ticks_per_step: control ticks per environment step (≥ 1), the action held over them.
      penetration_scale_m, entry_cost, energy_scale_J, drag_cost: the reward's constants.
      record: keep a `Recording` of every tick (the runner's columns; m = 2 only).
    """

    def __init__(
        self,
        scenario: Scenario,
        ticks_per_step: int = 1,
        *,
        penetration_scale_m: float = 1e-3,
        entry_cost: float = 1.0,
        energy_scale_J: float = 1e-3,
        drag_cost: float = 0.01,
        record: bool = True,
    ):
        if int(ticks_per_step) != ticks_per_step or ticks_per_step < 1:
            raise ValueError(f"ticks_per_step must be a whole number ≥ 1, got {ticks_per_step}")
        if not setup.is_arm(scenario):
            raise ScenarioError(
                f"{scenario.name}: the dm_env environment drives the coupled tendon arm only "
                f"(device.model = {scenario.device.model!r}); other devices run through "
                "`run_scenario`"
            )
        self.scenario = scenario.with_overrides({"controller.kind": "none"})
        self.ticks_per_step = int(ticks_per_step)
        self.penetration_scale_m = penetration_scale_m
        self.entry_cost = entry_cost
        self.energy_scale_J = energy_scale_J
        self.drag_cost = drag_cost
        self._record = record
        probe = setup.prepare(self.scenario)
        self.n_brakes = int(probe.physics.model.ptr.ntendon)
        self.n_joints = 2
        self.n_ticks = self.scenario.n_ticks
        self.n_steps = -(-self.n_ticks // self.ticks_per_step)
        self._run: Any = None  # the episode's setup.RunSetup, made by reset()
        self._pending_reset = True
        self.recording: Recording | None = None

    # --- specs -------------------------------------------------------------------------------
    def action_spec(self):
        m = self.n_brakes
        return specs.BoundedArray((m,), np.float64, np.zeros(m), np.ones(m), name="alpha")

    def observation_spec(self):
        m = self.n_brakes
        shapes = {
            "joint_angles_rad": (2,),
            "shaft_rates_rad_per_s": (m,),
            "ft_force_N": (2,),
            "desired_force_N": (2,),
            "desired_force_normal": (2,),
            "control_force_N": (2,),
            "brake_torques_available_N_m": (m,),
            "handle_pos_m": (2,),
            "handle_vel_m_per_s": (2,),
            "force_map": (2, m),
            "penetration_m": (),
            "gap_m": (),
            "region": (),
            "in_wall": (),
            "time_s": (),
        }
        return {k: specs.Array(s, np.float64, name=k) for k, s in shapes.items()}

    def reward_spec(self):
        return specs.Array((), np.float64, name="reward")

    # --- episode -----------------------------------------------------------------------------
    def reset(self) -> dm_env.TimeStep:
        run = setup.prepare(self.scenario)
        self._run = run
        self._model, self._data = run.physics.model.ptr, run.physics.data.ptr
        geometry = run.geometry
        self._C = [[float(v) for v in row] for row in geometry.coupling]
        Ci = np.linalg.inv(geometry.coupling) if self.n_brakes == 2 else np.linalg.pinv(geometry.coupling)
        self._C_inv = [[float(v) for v in row] for row in Ci]
        _, *n = run.wall.evaluate(*self.scenario.operator.start_m)
        self._n = tuple(n)
        q = [float(self._data.qpos[0]), float(self._data.qpos[1])]
        self._encoder_prev = [quantize(a, run.quantum_rad) for a in _mat_vec(self._C, q)]
        self._rate_filtered = [0.0] * self.n_brakes
        self._fd = (0.0, 0.0)
        self._in_wall = False
        self._brake_torque = [0.0] * self.n_brakes
        self._passivity = 0.0
        self._observer_force_prev = 0.0
        self._passivity_displayed = 0.0
        self._displayed_force_prev = 0.0
        self._brake_energy = 0.0
        self._armed = True
        self._k = 0
        self.recording = Recording(self.n_ticks) if self._record and self.n_brakes == 2 else None
        self._tangent_sign = self._travel_sign()
        if self.scenario.wall.kind == "plane":
            self._plane_tangent = tuple(float(v) for v in metrics._travel_tangent(self.scenario))
        self._pending_reset = False
        return dm_env.restart(self._sense())

    def step(self, action) -> dm_env.TimeStep:
        if self._pending_reset:
            return self.reset()
        alpha = np.asarray(action, dtype=np.float64).reshape(-1)
        if alpha.shape != (self.n_brakes,):
            raise ValueError(f"action: expected {self.n_brakes} values of α, got shape {np.shape(action)}")
        if not np.all(np.isfinite(alpha)) or alpha.min() < 0.0 or alpha.max() > 1.0:
            raise ValueError(f"action: α must be finite and in [0, 1], got {alpha.tolist()}")
        alpha_list = [float(a) for a in alpha]
        reward = 0.0
        for i in range(self.ticks_per_step):
            reward += self._tick(alpha_list)
            self._k += 1
            if self._k >= self.n_ticks:
                self._pending_reset = True
                return dm_env.truncation(reward, self._observation_after_end())
            self._sense()
        return dm_env.transition(reward, self._obs)

    # --- one tick, as sim/reference.py ---------------------------------------------------------
    def _sense(self):
        run, scenario = self._run, self.scenario
        dev = scenario.device
        data, geometry, wall, m = self._data, run.geometry, run.wall, self.n_brakes
        k, dt = self._k, scenario.control_period_s
        t = k * dt
        q = (float(data.qpos[0]), float(data.qpos[1]))
        dq = (float(data.qvel[0]), float(data.qvel[1]))
        pos = handle_position(q, geometry)
        J = handle_jacobian(q, geometry)
        vel = _mat_vec(J, dq)
        if not all(math.isfinite(v) for v in (*q, *dq)):
            raise SimulationError("non-finite state", t, f"q = {q}, q̇ = {dq}")
        if vel[0] * vel[0] + vel[1] * vel[1] > DIVERGENCE_SPEED_M_PER_S**2:
            raise SimulationError(
                f"divergence: handle speed above {DIVERGENCE_SPEED_M_PER_S:g} m/s",
                t,
                f"v = ({vel[0]:.3g}, {vel[1]:.3g}) m/s",
            )
        encoder = [quantize(a, run.quantum_rad) for a in _mat_vec(self._C, q)]
        q_meas = _mat_vec(self._C_inv, encoder)
        pos_meas = handle_position(q_meas, geometry)
        J_meas = handle_jacobian(q_meas, geometry)
        G = _mat_mul(J_meas, self._C_inv)
        beta = run.filter_gain
        raw = [(encoder[i] - self._encoder_prev[i]) / dt for i in range(m)]
        self._rate_filtered = [
            self._rate_filtered[i] + beta * (raw[i] - self._rate_filtered[i]) for i in range(m)
        ]
        self._encoder_prev = encoder
        noise = run.velocity_noise_rad_per_s
        rate_est = (
            list(self._rate_filtered)
            if noise is None
            else [self._rate_filtered[i] + float(noise[k, i]) for i in range(m)]
        )
        vel_est = _mat_vec(G, rate_est)
        hand = run.operator.force(t, pos[0], pos[1], vel[0], vel[1])
        bias = dev.ft_bias_N
        hand_biased = (
            hand if bias[0] == 0.0 and bias[1] == 0.0 else tuple(hand[i] + bias[i] for i in range(2))
        )
        ft = run.ft_noise_N
        hand_meas = hand_biased if ft is None else tuple(hand_biased[i] + float(ft[k, i]) for i in range(2))
        if k % scenario.ticks_per_update == 0:
            depth, *n = wall.evaluate(pos_meas[0], pos_meas[1])
            self._n = tuple(n)
            self._in_wall = depth > 0.0
            self._fd = wall.desired_force(pos_meas[0], pos_meas[1], *vel_est) if self._in_wall else (0.0, 0.0)
        fd, threshold = self._fd, dev.stick_threshold_rad_per_s
        if m == 2:
            region, fcx, fcy, t1, t2 = fme.constrain(
                fd[0],
                fd[1],
                G[0][0],
                G[0][1],
                G[1][0],
                G[1][1],
                rate_est[0],
                rate_est[1],
                hand_meas[0],
                hand_meas[1],
                threshold,
            )
            fc, tau_c = (fcx, fcy), [t1, t2]
        else:
            Jm = np.array(J_meas)
            region, fc_arr, tau_arr, _ = fme_m.approximate(
                np.array(fd), Jm, np.array(self._C), np.array(rate_est), np.array(hand_meas), threshold
            )
            fc, tau_c = (float(fc_arr[0]), float(fc_arr[1])), [float(v) for v in tau_arr]
        gap = wall.gap(pos_meas[0], pos_meas[1])
        self._tick_state = dict(
            t=t,
            q=q,
            dq=dq,
            pos=pos,
            J=J,
            vel=vel,
            pos_meas=pos_meas,
            G=G,
            rate_est=rate_est,
            vel_est=vel_est,
            hand=hand,
            hand_meas=hand_meas,
            fd=fd,
            fc=fc,
            tau_c=tau_c,
            region=region,
        )
        self._obs = {
            "joint_angles_rad": np.array(q_meas),
            "shaft_rates_rad_per_s": np.array(rate_est),
            "ft_force_N": np.array(hand_meas),
            "desired_force_N": np.array(fd),
            "desired_force_normal": np.array(self._n),
            "control_force_N": np.array(fc),
            "brake_torques_available_N_m": np.array(tau_c),
            "handle_pos_m": np.array(pos_meas),
            "handle_vel_m_per_s": np.array(vel_est),
            "force_map": np.array(G),
            "penetration_m": np.array(-gap if gap < 0.0 else 0.0),
            "gap_m": np.array(gap),
            "region": np.array(float(region)),
            "in_wall": np.array(1.0 if self._in_wall else 0.0),
            "time_s": np.array(t),
        }
        return self._obs

    def _tick(self, alpha) -> float:
        s, run, scenario = self._tick_state, self._run, self.scenario
        dev, m = scenario.device, self.n_brakes
        model, data = self._model, self._data
        dt, h = scenario.control_period_s, model.opt.timestep
        fc, tau_c, n, vel = s["fc"], s["tau_c"], self._n, s["vel"]
        command = [min(abs(alpha[i] * tau_c[i]), dev.brake_max_torque_N_m) for i in range(m)]
        same = all(a == alpha[0] for a in alpha)
        if same:  # the runner's grouping: α Fc and −α (Fc·n)
            a = alpha[0]
            command_force = (a * fc[0], a * fc[1])
            observer_force = -a * (fc[0] * n[0] + fc[1] * n[1])
            alpha_rec = a
        else:
            command_force = self._force_of_torques([alpha[i] * tau_c[i] for i in range(m)], s)
            observer_force = -(command_force[0] * n[0] + command_force[1] * n[1])
            alpha_rec = sum(alpha) / m
        passivity_before = self._passivity
        self._passivity += self._observer_force_prev * (vel[0] * n[0] + vel[1] * n[1]) * dt
        self._observer_force_prev = observer_force
        self._passivity_displayed += self._displayed_force_prev * (vel[0] * n[0] + vel[1] * n[1]) * dt
        hand, J = s["hand"], s["J"]
        data.qfrc_applied[:2] = _mat_t_vec(J, hand)
        lag = run.lag_gain
        total = [0.0, 0.0]
        for _ in range(scenario.substeps):
            for i in range(m):
                self._brake_torque[i] += (command[i] - self._brake_torque[i]) * lag
                model.tendon_frictionloss[i] = self._brake_torque[i]
            mujoco.mj_step(model, data)
            self._brake_energy += (
                float(data.qfrc_constraint[0]) * float(data.qvel[0])
                + float(data.qfrc_constraint[1]) * float(data.qvel[1])
            ) * h
            total = [total[i] + float(data.qfrc_constraint[i]) for i in range(2)]
        displayed = displayed_force(J, tuple(v * (1.0 / scenario.substeps) for v in total))
        self._displayed_force_prev = -(displayed[0] * n[0] + displayed[1] * n[1])
        for w in _BAD_STATE:
            if data.warning[int(w)].number:
                raise SimulationError(
                    f"MuJoCo warning {mujoco.mjtWarning(int(w)).name}",
                    s["t"],
                    f"brake commands = {command} N·m",
                )
        wall, pos = run.wall, s["pos"]
        depth_true = -wall.gap(pos[0], pos[1])
        if self.recording is not None:
            row = {
                "t_s": s["t"],
                "q_rad": s["q"],
                "handle_pos_m": pos,
                "handle_vel_m_per_s": vel,
                "handle_pos_meas_m": s["pos_meas"],
                "handle_vel_est_m_per_s": s["vel_est"],
                "shaft_rate_rad_per_s": _mat_vec(self._C, s["dq"]),
                "shaft_rate_est_rad_per_s": s["rate_est"],
                "desired_force_N": s["fd"],
                "controller_desired_force_N": s["fd"],
                "control_force_N": fc,
                "command_force_N": command_force,
                "hand_force_N": hand,
                "hand_force_meas_N": s["hand_meas"],
                "alpha": alpha_rec,
                "region": s["region"],
                "brake_command_N_m": command,
                "brake_torque_N_m": list(self._brake_torque),
                "penetration_m": depth_true if depth_true > 0.0 else 0.0,
                "passivity_J": self._passivity,
                "brake_energy_J": self._brake_energy,
                "displayed_force_N": displayed,
                "passivity_displayed_J": self._passivity_displayed,
            }
            table = self.recording.table
            for name, value in row.items():
                table[self._k, COLUMNS[name]] = value
            self.recording.n = self._k + 1
        return self._reward(passivity_before, hand)

    def _force_of_torques(self, tau, s):
        """The handle force F with Gᵀ F = τ (m = 2), or Σ τ_i R_i+ (m brakes)."""
        if self.n_brakes == 2:
            (g11, g12), (g21, g22) = s["G"]
            det = g11 * g22 - g12 * g21
            return ((g22 * tau[0] - g21 * tau[1]) / det, (g11 * tau[1] - g12 * tau[0]) / det)
        R = fme_m.reference_forces(np.array(s["J"]), np.array(self._C))
        f = R @ np.array(tau) if R.shape[0] == 2 else np.array(tau) @ R
        return (float(f[0]), float(f[1]))

    # --- reward ------------------------------------------------------------------------------
    def _reward(self, passivity_before, hand) -> float:
        data, wall = self._data, self._run.wall
        pos = handle_position((float(data.qpos[0]), float(data.qpos[1])), self._run.geometry)
        gap = wall.gap(pos[0], pos[1])
        depth = -gap if gap < 0.0 else 0.0
        entry = 0.0
        if self._armed and depth > CONTACT_HYSTERESIS_M:
            entry, self._armed = 1.0, False
        elif not self._armed and gap > CONTACT_HYSTERESIS_M:
            self._armed = True
        active = max(0.0, max(0.0, -self._passivity) - max(0.0, -passivity_before))
        drag = 0.0
        if depth > 0.0:
            tx, ty = self._tangent(pos)
            along = hand[0] * tx + hand[1] * ty
            drag = max(0.0, along)
        scale_f = self.scenario.operator.max_force_N or 1.0
        return -(
            depth / self.penetration_scale_m
            + self.entry_cost * entry
            + active / self.energy_scale_J
            + self.drag_cost * drag / scale_f
        )

    def _travel_sign(self) -> float:
        op = self.scenario.operator
        return -1.0 if getattr(op, "kind", "") == "contour" and op.sense == "cw" else 1.0

    def _tangent(self, pos):
        """The direction of travel along the surface at `pos` (as `analysis.metrics`)."""
        if self.scenario.wall.kind == "plane":
            return self._plane_tangent
        t = np.asarray(self._run.wall.tangent(np.array([pos])), dtype=float).reshape(-1)
        return (self._tangent_sign * float(t[0]), self._tangent_sign * float(t[1]))

    def _observation_after_end(self):
        d = self._data
        for i, w in enumerate(d.warning):
            if w.number:
                raise SimulationError(
                    f"MuJoCo warning {mujoco.mjtWarning(i).name} (x{w.number})",
                    self._k * self.scenario.control_period_s,
                )
        return self._obs

    def close(self) -> None:
        self._run = None
