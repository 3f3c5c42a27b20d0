r"""The control tick, written once: any device with m ≥ 2 brakes, re-entrant.

One tick k (1 kHz by default), for the arm and the five-bars alike:

  1. **sense**: the true state from MuJoCo (base joints q, the `handle` site's position and its
     velocity v = J_site q̇ over all dofs, from `mj_kinematics`, `mj_comPos`, `mj_jacSite`);
     encoders on every brake shaft θB_i = c_i·q quantized; measured base angles q_m = C⁺ θB_m;
     measured handle P(q_m) and Jacobian J(q_m) (`device.kinematics`);
  2. **estimate**: shaft rates (backward difference + low-pass, or the scenario's estimator),
     plus noise; v_est = G θ̇B with G = J C⁺; reference forces R_i+ = J⁻ᵀ c_iᵀ;
  3. the **hand** force from the true state; the F/T reading adds bias and noise;
  4. the **virtual environment** at its rate: Fd = f(x_m, v_est), held (zero-order hold);
  5. the **controller**: desired_force → passive constraint and FME (`control.force_approximation`, over the
     brakes the controller left enabled) → alpha → commands |α τ_i| clipped to the limit;
  6. the **observers**: the paper's W (command before the limit) and the displayed-force W
     (SPEC §5, §9);
  7. **physics** substeps: each brake's first-order lag, its tendon's frictionloss, mj_step;
     the brake work Σ τ·θ̇B h and the displayed force from MuJoCo's brake friction-row forces;
  8. **record** the row.

The whole run state lives on the `Core` (floats and lists, the MuJoCo state, the controller,
estimators and operator objects), so `snapshot()` / `restore()` copy it and a restored run
continues bit for bit (`passive_haptic.Simulation`). `advance(n)` moves the state into locals,
runs n ticks, and moves it back: the hot loop works on raw `mujoco` calls and Python floats.
"""

from __future__ import annotations

import copy
import functools
import math
import struct
from operator import mul
from typing import Any, Callable

import mujoco
import numpy as np

from passive_haptic.control import force_approximation as fme  # the passive FME, any m
from passive_haptic.control.controllers import ControlState, Controller
from passive_haptic.device import kinematics, sensors
from passive_haptic.device.model import Physics, build_model, named_physics, only_brake_rows
from passive_haptic.world import hand, walls
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.config import Scenario
from passive_haptic.sim import setup
from passive_haptic.sim.commands import given_commands
from passive_haptic.sim import substeps
from passive_haptic.sim.recording import Recording
from passive_haptic.sim.tick_state import Snapshot, TickContext
from passive_haptic.sim.substeps import BAD_STATE_WARNINGS, DIVERGENCE_SPEED_M_PER_S

_STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
# The tick's scalar state, saved and restored by name (lists are copied).
_SCALARS = (
    "k",
    "fdx",
    "fdy",
    "in_wall",
    "nx",
    "ny",
    "passivity",
    "force_prev",
    "passivity_disp",
    "disp_prev",
    "energy",
)
_LISTS = ("prev", "w", "tau")


class Core:
    """A prepared run that advances tick by tick.

    Attributes:
      scenario: the scenario as run (controller kind set).
      controller: the controller instance.
      model, data: the run's own compiled device, raw (`build_model`): what the tick steps.
      physics: the same as a dm_control `Physics` (named access), built on first use.
      kin: the device's kinematics.
      recording: the signals recorded so far (`recording.n` = ticks done).
      k: the next tick.
    """

    # The physics substeps live in their own module (`sim/substeps.py`), bound here as a
    # method of the one tick.
    _physics = substeps.physics

    def __init__(self, scenario: Scenario, controller: str | None = None):
        scenario = setup.with_controller(scenario, controller)
        self.scenario = scenario
        self.controller: Controller = setup.make_controller(scenario)
        self.model, self.data = m, d = build_model(scenario)
        self._named: Physics | None = None
        try:
            self.kin = kinematics.for_model(m)
        except ValueError as err:
            raise ScenarioError(f"{scenario.source}: 'device.model': {err}") from None
        setup.check_brake_count(self.controller, self.kin.n_brakes, scenario.source)
        # The pre-drawn noise as flat float64 memoryviews (row k of ft at 2k, of vel at m·k).
        self._ft, self._vel = (
            None if a is None else a.reshape(-1).data for a in setup.sensor_noise(scenario, self.kin.n_brakes)
        )
        self.wall = walls.make_wall(scenario.wall)
        try:
            d.qpos[:] = self.kin.qpos_at(scenario.operator.start_m)
        except ValueError as err:
            raise ScenarioError(f"{scenario.source}: 'operator.start_m': {err}") from None
        d.qvel[:] = 0.0
        m.tendon_frictionloss[:] = 0.0
        mujoco.mj_forward(m, d)
        self.operator = hand.make(scenario, self.wall)
        self.recording = Recording(scenario.n_ticks, self.kin.n_brakes)
        self._constants(m)
        self._initial_state(d)
        self._planned_tick: Callable[[int], None] | None = None
        if getattr(self.controller, "privileged", False):  # `oracle`: its planner drives the tick
            from passive_haptic.sim.oracle import planned_tick

            self._planner: Any = None
            self._planned_tick = functools.partial(planned_tick, self)

    @property
    def physics(self) -> Physics:
        """`model` and `data` (not copies) with dm_control's named access, built on first use
        (its indexers cost more than the model's copy; a run in a sweep never asks)."""
        if self._named is None:
            self._named = named_physics(self.data)
        return self._named

    # -- setup -------------------------------------------------------------------------------
    def _constants(self, m) -> None:
        scenario, kin, dev = self.scenario, self.kin, self.scenario.device
        d = self.data
        nb = kin.n_brakes
        C = kin.coupling
        self.nb = nb
        self._c = C.tolist()
        cp = (np.linalg.inv(C) if C.shape[0] == 2 else np.linalg.pinv(C)).tolist()  # C⁻¹ for m = 2, else C⁺
        self._cp = cp
        self._col = [(i, ci[0], ci[1], cp[0][i], cp[1][i]) for i, ci in enumerate(self._c)]
        self._share = fme.share_matrix(C).tolist()
        self._tendon = [m.tendon(f"brake{i + 1}").id for i in range(nb)]
        self._tid_to_brake = {t: i for i, t in enumerate(self._tendon)}
        self._site = m.site("handle").id
        self._jac = np.zeros((3, m.nv))
        self._quantum = sensors.quantum_rad(dev.encoder_counts_per_rev)
        self._beta = sensors.filter_gain(dev.velocity_filter_hz, scenario.control_period_s)
        self._gain = setup.lag_gain(scenario, m.opt.timestep)
        self._estimators = setup.rate_estimators(scenario, nb)
        ctrl = self.controller
        self._own_desired = type(ctrl).desired_force is not Controller.desired_force
        self._own_alpha = type(ctrl).alpha is not Controller.alpha
        # Models whose only constraint rows are the brakes' tendon friction (the arm): the
        # brakes' generalized force is qfrc_constraint itself, no row scan per substep.
        self._brake_rows_only = only_brake_rows(m)
        self._friction_rows_are_tendons = not m.dof_frictionloss.any()
        self._subset_shares: dict = {}
        # Per-tick constants as plain attributes (the scenario's derived values are properties).
        self._m, self._d = m, d
        self._dt = scenario.control_period_s
        self._substeps = scenario.substeps
        self._ticks_per_update = scenario.ticks_per_update
        self._tau_max = dev.brake_max_torque_N_m
        self._threshold = dev.stick_threshold_rad_per_s
        self._bias_x, self._bias_y = dev.ft_bias_N
        self._h = m.opt.timestep
        self._fj = kin.forward_jacobian
        self._ia, self._ib = kin.qpos_adr
        self._da, self._db = kin.dof_adr
        # MuJoCo's arrays, bound once (their buffers stay put: `restore` writes into them).
        self._qpos, self._qvel = d.qpos, d.qvel
        self._qvel_mv: Any = d.qvel.data
        self._qfc_mv: Any = d.qfrc_constraint.data
        self._friction_mv: Any = m.tendon_frictionloss.data
        self._qfa_mv: Any = d.qfrc_applied.data
        self._warn_mv: Any = d.warning.number.data  # the warning counters, a view
        w1, w2, w3 = (int(w) for w in BAD_STATE_WARNINGS)  # `physics` reads exactly these three
        self._warn_idx = (w1, w2, w3)
        self._lag_pairs = list(enumerate(self._tendon))
        self._two_dofs = m.nv == 2
        # The arm's layout (dofs 0, 1 the base joints): the handle Jacobian rows are (j11, j12).
        self._base_dofs_first = self._two_dofs and kin.dof_adr == (0, 1)
        self._arm_layout = self._base_dofs_first and m.nq == 2 and kin.qpos_adr == (0, 1)
        self._qpos_mv: Any = d.qpos.data
        self._site_xpos = d.site_xpos[self._site]  # a view of the handle's position
        # Two brakes: the per-brake sums unrolled over C, C⁻¹ (row-major flat).
        self._two_brakes = nb == 2
        if nb == 2:
            self._c4 = (*self._c[0], *self._c[1])
            self._cp4 = (*cp[0], *cp[1])
        # The arm's substeps (`substeps_two_brakes`): two brakes, their rows the only
        # constraints, the two base joints the only dofs.
        self._fast_substeps = nb == 2 and self._brake_rows_only and self._base_dofs_first
        self._substep_loop = substeps.substep_loop(
            self._fast_substeps, self._brake_rows_only, self._friction_rows_are_tendons
        )
        if self._fast_substeps:  # what it reads, bound once (buffers `restore` writes into)
            self._arm_step: tuple[Any, ...] = (
                m, d, mujoco.mj_step, range(self._substeps), self._gain, self._h,
                self._friction_mv, *self._tendon, self._qvel_mv, self._qfc_mv,
            )  # fmt: skip
        width = self.recording.table.shape[1]
        self._table_mv: Any = self.recording.table.data
        self._pack, self._row_bytes = struct.Struct(f"{width}d").pack_into, 8 * width
        self._ctx: tuple = ()  # this tick's `begin_tick` results (`tick_context` names them)
        self._ctx_named: TickContext | None = None
        self._ctx_named_from: tuple | None = None

    def _initial_state(self, d) -> None:
        kin, q = self.kin, d.qpos
        ia, ib = kin.qpos_adr
        q1, q2 = float(q[ia]), float(q[ib])
        quantum = self._quantum
        self.prev = [round((c1 * q1 + c2 * q2) / quantum) * quantum for c1, c2 in self._c]
        if self._estimators is not None:
            for est, start in zip(self._estimators, self.prev):
                est.update(start)
        self.w = [0.0] * self.nb
        self.tau = [0.0] * self.nb
        self.fdx = self.fdy = 0.0
        self.in_wall = False
        _, self.nx, self.ny = self.wall.evaluate(*self.scenario.operator.start_m)
        self.passivity = self.force_prev = self.energy = 0.0
        self.passivity_disp = self.disp_prev = 0.0
        self.k = 0
        st = ControlState(self.scenario.control_period_s, self.nb)
        st.coupling[:] = self.kin.coupling
        st.stick_threshold_rad_per_s = self.scenario.device.stick_threshold_rad_per_s
        st.nd_x, st.nd_y = self.nx, self.ny
        self._bind_state(st)

    def _bind_state(self, st: ControlState) -> None:
        """Uses `st` as the controller's state; float writes go through memoryviews."""
        self.state = st
        self._shaft_mv: Any = st.shaft_rate_rad_per_s.data
        self._G_mv: Any = st.G.reshape(-1).data  # row-major (2, m), flat

    # -- snapshot / restore ------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The whole run state (physics, brakes, sensors and filters, estimator, VE hold,
        controller, observers, operator; the noise is drawn before the run and indexed by k)."""
        m, d = self.model, self.data
        state = np.empty(mujoco.mj_stateSize(m, _STATE_SPEC))
        mujoco.mj_getState(m, d, state, _STATE_SPEC)
        objects = copy.deepcopy((self.controller.__dict__, self._estimators, self.operator, self.state))
        return Snapshot(
            {name: getattr(self, name) for name in _SCALARS},
            {name: list(getattr(self, name)) for name in _LISTS},
            state,
            m.tendon_frictionloss.copy(),
            objects,
        )

    def restore(self, snap: Snapshot) -> None:
        """Puts the run back at the snapshot's tick; what follows repeats bit for bit."""
        m, d = self.model, self.data
        mujoco.mj_setState(m, d, snap.mujoco_state, _STATE_SPEC)
        m.tendon_frictionloss[:] = snap.frictionloss
        for name, value in snap.scalars.items():
            setattr(self, name, value)
        for name, value in snap.lists.items():
            setattr(self, name, list(value))
        ctrl_dict, estimators, operator, state = copy.deepcopy(snap.objects)
        self.controller.__dict__.clear()
        self.controller.__dict__.update(ctrl_dict)
        self._estimators, self.operator = estimators, operator
        self._bind_state(state)
        mujoco.mj_forward(m, d)
        self.recording.n = self.k

    # -- the tick ----------------------------------------------------------------------------
    def advance(self, n_ticks: int) -> int:
        """Runs up to `n_ticks` ticks (fewer at the end of the run); returns the ticks run.

        Raises:
          SimulationError: a non-finite state, a diverged handle, a MuJoCo warning or a
            numerical fault in the controller, with the time and the state.
        """
        k0 = self.k
        end = min(k0 + n_ticks, self.scenario.n_ticks)
        begin_tick, end_tick, planned = self.begin_tick, self.end_tick, self._planned_tick
        try:
            if planned is not None:  # a privileged planner's tick (it calls begin/end_tick)
                for k in range(k0, end):
                    planned(k)
            else:
                for _ in range(k0, end):  # one tick: begin_tick, end_tick (which counts k on)
                    begin_tick()
                    end_tick()
        except (ArithmeticError, ValueError) as err:
            if isinstance(err, ScenarioError):
                raise
            qpos = self.data.qpos
            q1, q2 = (float(qpos[a]) for a in self.kin.qpos_adr)
            raise SimulationError(
                f"numerical fault in the control loop ({type(err).__name__}: {err})",
                self.k * self.scenario.control_period_s,
                f"tick {self.k}, q = ({q1:.4f}, {q2:.4f}) rad",
            ) from err
        finally:
            self.recording.n = self.k
        return self.k - k0

    @property
    def tick_context(self) -> TickContext:
        """What `begin_tick` computed for this tick (the dm_env environment's observation),
        named once per tick on first access (the tick itself keeps a plain tuple)."""
        named = self._ctx_named
        if named is None or self._ctx_named_from is not self._ctx:
            named = self._ctx_named = TickContext._make(self._ctx)
            self._ctx_named_from = self._ctx
        return named

    def begin_tick(self) -> None:
        """The tick's first half, up to the passive constraint and FME: sense, estimate, hand,
        F/T, virtual environment, desired force, FME (kept in `self.tick_context`)."""
        k = self.k
        t = k * self._dt
        q1, q2, x, y, vx, vy, jx, jy, true_rates = self._sense(t)
        est = self._estimate_two(k, q1, q2) if self._two_brakes else self._estimate(k, q1, q2)
        qm1, qm2, xm, ym, a11, a12, a21, a22, we, vex, vey, rx, ry = est
        fhx, fhy = self.operator.force(t, x, y, vx, vy)
        fmx, fmy = fhx + self._bias_x, fhy + self._bias_y  # the F/T reading: bias, then noise
        ft = self._ft
        if ft is not None:
            fmx, fmy = fmx + ft[2 * k], fmy + ft[2 * k + 1]
        if k % self._ticks_per_update == 0:
            self._environment(xm, ym, vex, vey)
        region, fcx, fcy, dfx, dfy, tau_out = self._fme(
            t, xm, ym, vex, vey, fmx, fmy, we, a11, a12, a21, a22, rx, ry
        )
        # A plain tuple in TickContext's field order (`tick_context` names it on demand).
        self._ctx = (
            t, q1, q2, x, y, vx, vy, jx, jy, true_rates, qm1, qm2, xm, ym, we, vex, vey, rx, ry,
            fhx, fhy, fmx, fmy, region, fcx, fcy, dfx, dfy, tau_out,
        )  # fmt: skip

    def end_tick(self, alphas: list[float] | None = None, commands: list[float] | None = None) -> None:
        """The tick's second half: α (the controller's, or one per brake from `alphas`), the
        commands, the observers, the physics substeps and the recorded row.

        `commands` (one per brake, N·m) replace the FME's torques altogether (a privileged
        planner's, `oracle`; `sim/commands.py::given_commands`)."""
        (
            t, q1, q2, x, y, vx, vy, jx, jy, true_rates, qm1, qm2, xm, ym, we, vex, vey, rx, ry,
            fhx, fhy, fmx, fmy, region, fcx, fcy, dfx, dfy, tau_out,
        ) = self._ctx  # fmt: skip
        tau_max = self._tau_max
        nx, ny = self.nx, self.ny
        if commands is not None:
            cmd, cfx, cfy, alpha = given_commands(commands, we, rx, ry, tau_max)
            observer_force = -(cfx * nx + cfy * ny)
        elif alphas is None or all(a == alphas[0] for a in alphas):
            if alphas is not None:
                alpha = alphas[0]
            elif self._own_alpha:
                alpha = self.controller.alpha(self.state)
                if alpha < 0.0 or alpha > 1.0:  # NaN passes here: the row check names it
                    self._alpha_error(alpha, t, region)
            else:
                alpha = 1.0
            if self._two_brakes:  # min(|α τ_i|, τ_max), unrolled (min keeps a NaN)
                c1, c2 = abs(alpha * tau_out[0]), abs(alpha * tau_out[1])
                cmd = [tau_max if tau_max < c1 else c1, tau_max if tau_max < c2 else c2]
            else:
                cmd = [min(abs(alpha * ti), tau_max) for ti in tau_out]
            cfx, cfy = alpha * fcx, alpha * fcy
            observer_force = -alpha * (fcx * nx + fcy * ny)
        else:  # one α per brake: the force of the scaled torques, Σ α_i τ_i R_i+
            cmd = [min(abs(a * ti), tau_max) for a, ti in zip(alphas, tau_out)]
            cfx = sum(a * ti * r for a, ti, r in zip(alphas, tau_out, rx))
            cfy = sum(a * ti * r for a, ti, r in zip(alphas, tau_out, ry))
            observer_force = -(cfx * nx + cfy * ny)
            alpha = sum(alphas) / len(alphas)
        vn = vx * nx + vy * ny
        dt = self._dt
        self.passivity += self.force_prev * vn * dt
        self.force_prev = observer_force
        passivity_disp = self.passivity_disp = self.passivity_disp + self.disp_prev * vn * dt
        dispx, dispy = self._physics(t, q1, q2, jx, jy, fhx, fhy, cmd)
        self.disp_prev = -(dispx * nx + dispy * ny)
        delta_true = -self.wall.gap(x, y)
        k = self.k
        self._pack(
            self._table_mv,
            k * self._row_bytes,
            t, q1, q2, x, y, vx, vy, xm, ym, vex, vey,
            *true_rates, *we,
            self.fdx, self.fdy, dfx, dfy, fcx, fcy, cfx, cfy,
            fhx, fhy, fmx, fmy, alpha, region,
            *cmd, *self.tau,
            delta_true if delta_true > 0.0 else 0.0,
            self.passivity, self.energy, dispx, dispy, passivity_disp,
        )  # fmt: skip
        self.k = k + 1

    def _alpha_error(self, alpha: float, t: float, region: float) -> None:
        raise SimulationError(
            f"controller '{self.scenario.controller.kind}' returned alpha = {alpha!r}, outside [0, 1]",
            t,
            f"tick {self.k}, region {region}",
        )

    def _sense(self, t):
        """The true state: base joints, handle position and velocity, shaft rates. A device
        whose only dofs are its two base joints (the arm, a serial device) reads them through
        its kinematics; a closed chain through MuJoCo's site Jacobian over all dofs."""
        if self._arm_layout:  # qpos = (q1, q2), qvel = (q̇1, q̇2): read in place
            qp, qv = self._qpos_mv, self._qvel_mv
            q1, q2, dq1, dq2 = qp[0], qp[1], qv[0], qv[1]
            if not math.isfinite(q1 + q2 + dq1 + dq2) and not all(map(math.isfinite, (q1, q2, dq1, dq2))):
                raise SimulationError("non-finite state", t, f"qpos = {[q1, q2]}, qvel = {[dq1, dq2]}")
            x, y, j11, j12, j21, j22 = self._fj(q1, q2)
            self._J_base = (j11, j12, j21, j22)
            jx, jy = [j11, j12], [j21, j22]
            vx, vy = j11 * dq1 + j12 * dq2, j21 * dq1 + j22 * dq2
        else:
            q1, q2, dq1, dq2, x, y, vx, vy, jx, jy = self._sense_any(t)
        limit = DIVERGENCE_SPEED_M_PER_S
        if vx * vx + vy * vy > limit * limit:
            raise SimulationError(
                f"divergence: handle speed above {limit:g} m/s",
                t,
                f"v = ({vx:.3g}, {vy:.3g}) m/s, q = ({q1:.4f}, {q2:.4f})",
            )
        if self._two_brakes:
            c11, c12, c21, c22 = self._c4
            true_rates = [c11 * dq1 + c12 * dq2, c21 * dq1 + c22 * dq2]
        else:
            true_rates = [c1 * dq1 + c2 * dq2 for c1, c2 in self._c]
        return q1, q2, x, y, vx, vy, jx, jy, true_rates

    def _sense_any(self, t):
        """`_sense`'s state for any device: all of qpos and qvel (checked finite), the handle
        through the kinematics (two dofs) or MuJoCo's site Jacobian (a closed chain)."""
        qs, vs = self._qpos.tolist(), self._qvel.tolist()
        if not math.isfinite(sum(qs) + sum(vs)) and not all(math.isfinite(v) for v in qs + vs):
            raise SimulationError("non-finite state", t, f"qpos = {qs}, qvel = {vs}")
        da, db = self._da, self._db
        q1, q2, dq1, dq2 = qs[self._ia], qs[self._ib], vs[da], vs[db]
        if self._two_dofs:
            x, y, j11, j12, j21, j22 = self._fj(q1, q2)
            self._J_base = (j11, j12, j21, j22)
            jx, jy = [0.0, 0.0], [0.0, 0.0]
            jx[da], jx[db], jy[da], jy[db] = j11, j12, j21, j22
            vx, vy = j11 * dq1 + j12 * dq2, j21 * dq1 + j22 * dq2
        else:
            m, d = self._m, self._d
            self._J_base = self._fj(q1, q2)[2:]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jac, None, self._site)
            x, y, _ = self._site_xpos.tolist()
            jx, jy, _ = self._jac.tolist()
            vx = sum(map(mul, jx, vs))
            vy = sum(map(mul, jy, vs))
        return q1, q2, dq1, dq2, x, y, vx, vy, jx, jy

    def _estimate(self, k: int, q1: float, q2: float):
        """Encoders, measured kinematics, shaft-rate estimates, G and the reference forces."""
        quantum, beta, dt = self._quantum, self._beta, self._dt
        meas = [round((c1 * q1 + c2 * q2) / quantum) * quantum for c1, c2 in self._c]
        cp0, cp1 = self._cp
        qm1 = sum(map(mul, cp0, meas))
        qm2 = sum(map(mul, cp1, meas))
        xm, ym, a11, a12, a21, a22 = self._fj(qm1, qm2)
        nb = self.nb
        noise = self._vel[nb * k : nb * (k + 1)].tolist() if self._vel is not None else None
        shaft_rate, G = self._shaft_mv, self._G_mv
        w, prev, estimators = self.w, self.prev, self._estimators
        we = [0.0] * nb
        rx, ry = [0.0] * nb, [0.0] * nb
        vex = vey = 0.0
        det = a11 * a22 - a12 * a21
        singular = det == 0.0  # an encoder reading exactly at a singular pose
        if singular:
            det = 1.0  # no reference forces there: the FME releases every brake (`_fme`)
        for i, c1, c2, p1, p2 in self._col:
            if estimators is None:
                wi = w[i] = w[i] + beta * ((meas[i] - prev[i]) / dt - w[i])
            else:
                wi = w[i] = estimators[i].update(meas[i])
            wi = we[i] = wi + noise[i] if noise is not None else wi
            shaft_rate[i] = wi
            g1 = a11 * p1 + a12 * p2
            g2 = a21 * p1 + a22 * p2
            G[i], G[nb + i] = g1, g2
            vex += g1 * wi
            vey += g2 * wi
            rx[i] = 0.0 if singular else (a22 * c1 - a21 * c2) / det
            ry[i] = 0.0 if singular else (a11 * c2 - a12 * c1) / det
        self.prev = meas
        return qm1, qm2, xm, ym, a11, a12, a21, a22, we, vex, vey, rx, ry

    def _estimate_two(self, k: int, q1: float, q2: float):
        """`_estimate` for two brakes, unrolled: the same operations in the same order (a sum
        over brakes `0.0 + a + b`, as `sum` and the loop's `+=` from 0.0 add them)."""
        quantum = self._quantum
        c11, c12, c21, c22 = self._c4
        m1 = round((c11 * q1 + c12 * q2) / quantum) * quantum
        m2 = round((c21 * q1 + c22 * q2) / quantum) * quantum
        p11, p12, p21, p22 = self._cp4  # C⁻¹ = [[p11, p12], [p21, p22]]
        qm1 = 0.0 + p11 * m1 + p12 * m2
        qm2 = 0.0 + p21 * m1 + p22 * m2
        xm, ym, a11, a12, a21, a22 = self._fj(qm1, qm2)
        w, prev, estimators = self.w, self.prev, self._estimators
        if estimators is None:
            beta, dt = self._beta, self._dt
            w1 = w[0] = w[0] + beta * ((m1 - prev[0]) / dt - w[0])
            w2 = w[1] = w[1] + beta * ((m2 - prev[1]) / dt - w[1])
        else:
            w1 = w[0] = estimators[0].update(m1)
            w2 = w[1] = estimators[1].update(m2)
        vel = self._vel
        if vel is not None:
            w1, w2 = w1 + vel[2 * k], w2 + vel[2 * k + 1]
        shaft_rate, G = self._shaft_mv, self._G_mv
        shaft_rate[0], shaft_rate[1] = w1, w2
        g11, g21 = a11 * p11 + a12 * p21, a21 * p11 + a22 * p21  # G's column of brake 1
        g12, g22 = a11 * p12 + a12 * p22, a21 * p12 + a22 * p22  # of brake 2
        G[0], G[1], G[2], G[3] = g11, g12, g21, g22
        vex = 0.0 + g11 * w1 + g12 * w2
        vey = 0.0 + g21 * w1 + g22 * w2
        det = a11 * a22 - a12 * a21
        if det == 0.0:  # an encoder reading exactly at a singular pose: no reference forces
            rx, ry = [0.0, 0.0], [0.0, 0.0]
        else:
            rx = [(a22 * c11 - a21 * c12) / det, (a22 * c21 - a21 * c22) / det]
            ry = [(a11 * c12 - a12 * c11) / det, (a11 * c22 - a12 * c21) / det]
        self.prev = [m1, m2]
        return qm1, qm2, xm, ym, a11, a12, a21, a22, [w1, w2], vex, vey, rx, ry

    def _environment(self, xm: float, ym: float, vex: float, vey: float) -> None:
        """The virtual environment's sample: Fd and its normal, held until the next one."""
        delta, self.nx, self.ny = self.wall.evaluate(xm, ym)
        if delta > 0.0:
            self.fdx, self.fdy = self.wall.desired_force(xm, ym, vex, vey)
            self.in_wall = True
        else:
            self.fdx, self.fdy, self.in_wall = 0.0, 0.0, False
        self.state.nd_x, self.state.nd_y = self.nx, self.ny

    def _fme(self, t, xm, ym, vex, vey, fmx, fmy, we, a11, a12, a21, a22, rx, ry):
        """The controller's desired force through the passive constraint and FME."""
        st = self.state
        fdx, fdy = self.fdx, self.fdy
        st.t_s = t
        st.fd_x, st.fd_y, st.in_wall = fdx, fdy, self.in_wall
        st.v_x, st.v_y, st.fh_x, st.fh_y = vex, vey, fmx, fmy
        st.gap_m = self.wall.gap(xm, ym)
        st.x_meas_m, st.y_meas_m = xm, ym
        if self._own_desired:
            dfx, dfy = self.controller.desired_force(st)
        else:
            dfx, dfy = fdx, fdy
        threshold = self._threshold
        en = st.brake_enabled.tolist()  # ControlState.brake_enabled: the FME over that subset
        if a11 * a22 - a12 * a21 == 0.0:  # singular measured pose: nothing is displayable
            region = fme.REGION_NONE if dfx == 0.0 and dfy == 0.0 else fme.REGION_ACTIVE
            fcx = fcy = 0.0
            tau_out = [0.0] * self.nb
        elif (
            self._two_brakes and en[0] and en[1]
        ):  # two brakes: the paper's form (control/force_approximation.py)
            G = self._G_mv  # row-major (2, 2): g11, g12, g21, g22
            region, fcx, fcy, t1, t2 = fme.constrain_two(
                dfx, dfy, G[0], G[1], G[2], G[3], we[0], we[1], fmx, fmy, threshold
            )
            tau_out = [t1, t2]
        else:
            nb = self.nb
            tau_out, ax, ay = [0.0] * nb, [0.0] * nb, [0.0] * nb
            tqx, tqy = a11 * fmx + a21 * fmy, a12 * fmx + a22 * fmy
            if all(en):
                region, fcx, fcy = fme.constrain(
                    dfx, dfy, rx, ry, we, self._share, tqx, tqy, threshold, tau_out, ax, ay,
                    tau_max=self._tau_max,
                )  # fmt: skip
            else:
                key = tuple(en)
                share = self._subset_shares.get(key)
                if share is None:
                    share = fme.subset_share_matrix(self.kin.coupling, en).tolist()
                    self._subset_shares[key] = share
                region, fcx, fcy = fme.constrain(
                    dfx, dfy, rx, ry, we, share, tqx, tqy, threshold, tau_out, ax, ay, en,
                    tau_max=self._tau_max,
                )  # fmt: skip
        st.fc_x, st.fc_y, st.region = fcx, fcy, region
        return region, fcx, fcy, dfx, dfy, tau_out
