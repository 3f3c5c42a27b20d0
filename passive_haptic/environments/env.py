r"""A suite task as a `dm_env.Environment`: the agent is the brake controller.

The scripted or replayed hand, the virtual wall, the sensors and the brake lag are part of the
environment; the agent chooses, every control tick, one scale factor per brake,

    α ∈ [0, 1]^m,   brake i's command  τcmd_i = min(|α_i · τc_i|, τmax),

where τc are the brake torques of the runner's passive constraint and FME
(`passive_haptic.control.force_approximation`) applied to the virtual environment's held desired force Fd. With α_1 = … = α_m = α this is exactly the runner's pipeline with a controller whose
`alpha()` returned α and whose `desired_force()` is the default (Fd): `none`, `direct`,
`indirect`, `direct_impedance`, `indirect_robust`. A law that reshapes the force before the
passive constraint (`tdpc`, `sdof`, `band`) cannot be written as an α policy on this Fc.

One `step` is `ticks_per_step` control ticks (default 1, i.e. 1 ms at the shipped 1 kHz), the
action held over them. Each tick is the runner's own (`passive_haptic.sim.core`: its first half,
up to the FME, before the observation; its second half with the agent's α), on the arm and on
the five-bars alike, so a policy that reproduces a controller's α gives the runner's recorded
table bit for bit (tests/test_suite_env.py).

Observation (dict of float64 arrays, m brakes; measured quantities as a controller sees them):

  ============================  =====  ==================================================
  joint_angles_rad              (2,)   base joints from the quantized encoders, C⁺ θB
  shaft_rates_rad_per_s         (m,)   estimated: backward difference, low-pass, noise
  ft_force_N                    (2,)   F/T reading of the hand force (bias, noise)
  desired_force_N               (2,)   Fd, the wall's force, zero-order hold
  desired_force_normal          (2,)   n_d, the unit direction of Fd (the wall normal if Fd = 0)
  control_force_N               (2,)   Fc after the passive constraint (what α scales)
  brake_torques_available_N_m   (m,)   τc = Gᵀ Fc: the command at α_i = 1 before the limit
  handle_pos_m                  (2,)   from the encoders
  handle_vel_m_per_s            (2,)   estimated, G θ̇B
  force_map                     (2, m) G = J C⁺ at the measured pose (v = G θ̇B)
  penetration_m                 ()     max(0, −gap) at the measured position, control rate
  gap_m                         ()     signed distance outside the surface (< 0 inside)
  region                        ()     `force_approximation.REGION_*` of Fc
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

from typing import Any

import dm_env
import mujoco
import numpy as np
from dm_env import specs

from passive_haptic.analysis import metrics
from passive_haptic.analysis.metrics import CONTACT_HYSTERESIS_M
from passive_haptic.config import Scenario
from passive_haptic.sim import resolution
from passive_haptic.sim.core import Core
from passive_haptic.sim.recording import Recording


class BrakeEnv(dm_env.Environment):
    """One scenario as a dm_env environment (module docstring: action, observation, reward).

    Args:
      scenario: a validated scenario (its `[controller]` is not used: the agent controls).
      ticks_per_step: control ticks per environment step (≥ 1), the action held over them.
      penetration_scale_m, entry_cost, energy_scale_J, drag_cost: the reward's constants.
      record: expose the `Recording` of every tick (the runner's columns, m brakes).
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
        self.scenario = resolution.resolve(scenario).with_overrides({"controller.kind": "none"})
        self.ticks_per_step = int(ticks_per_step)
        self.penetration_scale_m = penetration_scale_m
        self.entry_cost = entry_cost
        self.energy_scale_J = energy_scale_J
        self.drag_cost = drag_cost
        self._record = record
        self.n_brakes = int(Core(self.scenario).nb)
        self.n_joints = 2
        self.n_ticks = self.scenario.n_ticks
        self.n_steps = -(-self.n_ticks // self.ticks_per_step)
        self._core: Any = None  # the episode's tick, made by reset()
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
        self._core = Core(self.scenario)
        self._armed = True
        self.recording = self._core.recording if self._record else None
        self._tangent_sign = self._travel_sign()
        if self.scenario.wall.kind == "plane":
            self._plane_tangent = tuple(float(v) for v in metrics._travel_tangent(self.scenario))
        self._pending_reset = False
        self._core.begin_tick()
        return dm_env.restart(self._observation())

    def step(self, action) -> dm_env.TimeStep:
        if self._pending_reset:
            return self.reset()
        alpha = np.asarray(action, dtype=np.float64).reshape(-1)
        if alpha.shape != (self.n_brakes,):
            raise ValueError(f"action: expected {self.n_brakes} values of α, got shape {np.shape(action)}")
        if not np.all(np.isfinite(alpha)) or alpha.min() < 0.0 or alpha.max() > 1.0:
            raise ValueError(f"action: α must be finite and in [0, 1], got {alpha.tolist()}")
        alpha_list = [float(a) for a in alpha]
        core = self._core
        reward = 0.0
        for _ in range(self.ticks_per_step):
            passivity_before, hand = core.passivity, (core.tick_context.fhx, core.tick_context.fhy)
            core.end_tick(alpha_list)
            core.recording.n = core.k
            reward += self._reward(passivity_before, hand)
            if core.k >= self.n_ticks:
                self._pending_reset = True
                return dm_env.truncation(reward, self._observation())
            core.begin_tick()
        return dm_env.transition(reward, self._observation())

    def _observation(self) -> dict:
        """The observation of the tick the next action applies to (module docstring)."""
        core = self._core
        c, st = core.tick_context, core.state
        gap = st.gap_m
        return {
            "joint_angles_rad": np.array([c.qm1, c.qm2]),
            "shaft_rates_rad_per_s": np.array(c.we),
            "ft_force_N": np.array([c.fmx, c.fmy]),
            "desired_force_N": np.array([core.fdx, core.fdy]),
            "desired_force_normal": np.array([core.nx, core.ny]),
            "control_force_N": np.array([c.fcx, c.fcy]),
            "brake_torques_available_N_m": np.array(c.tau_out),
            "handle_pos_m": np.array([c.xm, c.ym]),
            "handle_vel_m_per_s": np.array([c.vex, c.vey]),
            "force_map": st.G.copy(),
            "penetration_m": np.array(-gap if gap < 0.0 else 0.0),
            "gap_m": np.array(gap),
            "region": np.array(float(c.region)),
            "in_wall": np.array(1.0 if core.in_wall else 0.0),
            "time_s": np.array(c.t),
        }

    # --- reward ------------------------------------------------------------------------------
    def _reward(self, passivity_before, hand) -> float:
        core = self._core
        m, d = core.model, core.data
        mujoco.mj_kinematics(m, d)  # the handle after the tick's physics
        pos = d.site_xpos[m.site("handle").id][:2].tolist()
        gap = core.wall.gap(pos[0], pos[1])
        depth = -gap if gap < 0.0 else 0.0
        entry = 0.0
        if self._armed and depth > CONTACT_HYSTERESIS_M:
            entry, self._armed = 1.0, False
        elif not self._armed and gap > CONTACT_HYSTERESIS_M:
            self._armed = True
        active = max(0.0, max(0.0, -core.passivity) - max(0.0, -passivity_before))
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

    def _tangent(self, pos: np.ndarray) -> tuple[float, ...]:
        """The direction of travel along the surface at `pos` (as `analysis.metrics`)."""
        if self.scenario.wall.kind == "plane":
            return self._plane_tangent
        t = np.asarray(self._core.wall.tangent(np.array([pos])), dtype=float).reshape(-1)
        return (self._tangent_sign * float(t[0]), self._tangent_sign * float(t[1]))

    def close(self) -> None:
        self._core = None
