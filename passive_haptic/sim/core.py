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
  5. the **controller**: desired_force → passive constraint and FME (`control.fme_m`, over the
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
import dataclasses
import functools
import math
import struct
from operator import mul
from typing import Any, NamedTuple

import mujoco
import numpy as np

from passive_haptic.control import fme, fme_m
from passive_haptic.control.controllers import ControlState, Controller
from passive_haptic.device import kinematics, sensors
from passive_haptic.device.model import Physics, build_physics
from passive_haptic.environments import hand, walls
from passive_haptic.errors import ScenarioError, SimulationError
from passive_haptic.scenario import Scenario
from passive_haptic.sim import setup
from passive_haptic.sim.commands import given_commands
from passive_haptic.sim.recording import Recording

BAD_STATE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)
DIVERGENCE_SPEED_M_PER_S = 100.0  # a handle faster than this has diverged
_FRICTION_TENDON = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON)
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


class TickContext(NamedTuple):
    """What the first half of a tick computed (`Core.begin_tick`), for its second half and
    for an agent choosing α (the dm_env environment)."""

    t: float
    q1: float
    q2: float
    x: float
    y: float
    vx: float
    vy: float
    jx: list
    jy: list
    true_rates: list
    qm1: float
    qm2: float
    xm: float
    ym: float
    we: list
    vex: float
    vey: float
    rx: list
    ry: list
    fhx: float
    fhy: float
    fmx: float
    fmy: float
    region: float
    fcx: float
    fcy: float
    dfx: float
    dfy: float
    tau_out: list


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """A run's whole state at a tick boundary (`Core.snapshot`)."""

    scalars: dict
    lists: dict
    mujoco_state: np.ndarray
    frictionloss: np.ndarray
    objects: Any  # deep copies of the controller state, estimators, operator, control state


class Core:
    """A prepared run that advances tick by tick.

    Attributes:
      scenario: the scenario as run (controller kind set).
      controller: the controller instance.
      physics: the run's own compiled device (`build_physics`).
      kin: the device's kinematics.
      recording: the signals recorded so far (`recording.n` = ticks done).
      k: the next tick.
    """

    def __init__(self, scenario: Scenario, controller: str | None = None):
        if controller is not None and controller != scenario.controller.kind:
            scenario = scenario.with_overrides({"controller.kind": controller})
        self.scenario = scenario
        self.controller: Controller = setup.make_controller(scenario)
        self.physics: Physics = build_physics(scenario)
        m, d = self.physics.model.ptr, self.physics.data.ptr
        try:
            self.kin = kinematics.for_model(m)
        except ValueError as err:
            raise ScenarioError(f"{scenario.source}: 'device.model': {err}") from None
        setup.check_brake_count(self.controller, self.kin.n_brakes, scenario.source)
        self._ft, self._vel = (
            None if a is None else a.tolist() for a in setup.sensor_noise(scenario, self.kin.n_brakes)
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
        if getattr(self.controller, "privileged", False):  # `oracle`: its planner drives the tick
            from passive_haptic.sim.oracle import planned_tick

            self._planner: Any = None
            self._tick = functools.partial(planned_tick, self)  # type: ignore[method-assign]

    # -- setup -------------------------------------------------------------------------------
    def _constants(self, m) -> None:
        scenario, kin, dev = self.scenario, self.kin, self.scenario.device
        nb = kin.n_brakes
        C = kin.coupling
        self.nb = nb
        self._c = C.tolist()
        cp = (np.linalg.inv(C) if C.shape[0] == 2 else np.linalg.pinv(C)).tolist()  # C⁻¹ for m = 2, else C⁺
        self._cp = cp
        self._col = [(i, ci[0], ci[1], cp[0][i], cp[1][i]) for i, ci in enumerate(self._c)]
        self._share = fme_m.share_matrix(C).tolist()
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
        self._brake_rows_only = (
            m.neq == 0 and not m.dof_frictionloss.any() and not m.jnt_limited.any() and _no_contacts(m)
        )
        self._friction_rows_are_tendons = not m.dof_frictionloss.any()
        self._subset_shares: dict = {}
        # Per-tick constants as plain attributes (the scenario's derived values are properties).
        self._m, self._d = m, self.physics.data.ptr
        self._dt = scenario.control_period_s
        self._substeps = scenario.substeps
        self._inv_substeps = 1.0 / self._substeps
        self._ticks_per_update = scenario.ticks_per_update
        self._tau_max = dev.brake_max_torque_N_m
        self._threshold = dev.stick_threshold_rad_per_s
        self._bias = tuple(dev.ft_bias_N)
        self._h = m.opt.timestep
        self._friction_mv: Any = m.tendon_frictionloss.data
        self._qfa_mv: Any = self.physics.data.ptr.qfrc_applied.data
        self._lag_pairs = list(enumerate(self._tendon))
        self._two_dofs = m.nv == 2
        self._warnings = [self.physics.data.ptr.warning[int(w)] for w in BAD_STATE_WARNINGS]
        width = self.recording.table.shape[1]
        self._pack, self._row_bytes = struct.Struct(f"{width}d").pack_into, 8 * width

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
        m, d = self.physics.model.ptr, self.physics.data.ptr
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
        m, d = self.physics.model.ptr, self.physics.data.ptr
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
        try:
            for k in range(k0, end):
                self._tick(k)
                self.k = k + 1
        except (ArithmeticError, ValueError) as err:
            if isinstance(err, ScenarioError):
                raise
            qpos = self.physics.data.ptr.qpos
            q1, q2 = (float(qpos[a]) for a in self.kin.qpos_adr)
            raise SimulationError(
                f"numerical fault in the control loop ({type(err).__name__}: {err})",
                self.k * self.scenario.control_period_s,
                f"tick {self.k}, q = ({q1:.4f}, {q2:.4f}) rad",
            ) from err
        finally:
            self.recording.n = self.k
        return self.k - k0

    def _tick(self, k: int) -> None:
        self.begin_tick()
        self.end_tick()

    def begin_tick(self) -> None:
        """The tick's first half, up to the passive constraint and FME: sense, estimate, hand,
        F/T, virtual environment, desired force, FME (kept in `self.tick_context`)."""
        m, d, k = self._m, self._d, self.k
        t = k * self._dt
        q1, q2, x, y, vx, vy, jx, jy, true_rates = self._sense(m, d, t)
        qm1, qm2, xm, ym, a11, a12, a21, a22, we, vex, vey, rx, ry = self._estimate(k, q1, q2)
        fhx, fhy = self.operator.force(t, x, y, vx, vy)
        fmx, fmy = self._ft_reading(k, fhx, fhy)
        if k % self._ticks_per_update == 0:
            self._environment(xm, ym, vex, vey)
        region, fcx, fcy, dfx, dfy, tau_out = self._fme(
            t, xm, ym, vex, vey, fmx, fmy, we, a11, a12, a21, a22, rx, ry
        )
        self.tick_context = TickContext(
            t, q1, q2, x, y, vx, vy, jx, jy, true_rates, qm1, qm2, xm, ym, we, vex, vey, rx, ry,
            fhx, fhy, fmx, fmy, region, fcx, fcy, dfx, dfy, tau_out,
        )  # fmt: skip

    def end_tick(self, alphas: list[float] | None = None, commands: list[float] | None = None) -> None:
        """The tick's second half: α (the controller's, or one per brake from `alphas`), the
        commands, the observers, the physics substeps and the recorded row.

        `commands` (one per brake, N·m) replace the FME's torques altogether (a privileged
        planner's, `oracle`; `sim/commands.py::given_commands`)."""
        c = self.tick_context
        tau_max = self._tau_max
        nx, ny = self.nx, self.ny
        if commands is not None:
            cmd, cfx, cfy, alpha = given_commands(commands, c.we, c.rx, c.ry, tau_max)
            observer_force = -(cfx * nx + cfy * ny)
        elif alphas is None or all(a == alphas[0] for a in alphas):
            alpha = self._alpha(c) if alphas is None else alphas[0]
            cmd = [min(abs(alpha * ti), tau_max) for ti in c.tau_out]
            cfx, cfy = alpha * c.fcx, alpha * c.fcy
            observer_force = -alpha * (c.fcx * nx + c.fcy * ny)
        else:  # one α per brake: the force of the scaled torques, Σ α_i τ_i R_i+
            cmd = [min(abs(a * ti), tau_max) for a, ti in zip(alphas, c.tau_out)]
            cfx = sum(a * ti * r for a, ti, r in zip(alphas, c.tau_out, c.rx))
            cfy = sum(a * ti * r for a, ti, r in zip(alphas, c.tau_out, c.ry))
            observer_force = -(cfx * nx + cfy * ny)
            alpha = sum(alphas) / len(alphas)
        m, d = self._m, self._d
        vn = c.vx * nx + c.vy * ny
        dt = self._dt
        self.passivity += self.force_prev * vn * dt
        self.force_prev = observer_force
        self.passivity_disp += self.disp_prev * vn * dt
        dispx, dispy = self._physics(m, d, c.t, c.q1, c.q2, c.jx, c.jy, c.fhx, c.fhy, cmd)
        self.disp_prev = -(dispx * nx + dispy * ny)
        delta_true = -self.wall.gap(c.x, c.y)
        self._pack(
            self.recording.table.data,
            self.k * self._row_bytes,
            c.t, c.q1, c.q2, c.x, c.y, c.vx, c.vy, c.xm, c.ym, c.vex, c.vey,
            *c.true_rates, *c.we,
            self.fdx, self.fdy, c.dfx, c.dfy, c.fcx, c.fcy, cfx, cfy,
            c.fhx, c.fhy, c.fmx, c.fmy, alpha, c.region,
            *cmd, *self.tau,
            delta_true if delta_true > 0.0 else 0.0,
            self.passivity, self.energy, dispx, dispy, self.passivity_disp,
        )  # fmt: skip
        self.k += 1

    def _alpha(self, c: "TickContext") -> float:
        alpha = self.controller.alpha(self.state) if self._own_alpha else 1.0
        if alpha < 0.0 or alpha > 1.0:  # NaN passes here: the row check names it
            raise SimulationError(
                f"controller '{self.scenario.controller.kind}' returned alpha = {alpha!r}, outside [0, 1]",
                c.t,
                f"tick {self.k}, region {c.region}",
            )
        return alpha

    def _sense(self, m, d, t):
        """The true state: base joints, handle position and velocity, shaft rates. A device
        whose only dofs are its two base joints (the arm, a serial device) reads them through
        its kinematics; a closed chain through MuJoCo's site Jacobian over all dofs."""
        kin = self.kin
        qs, vs = d.qpos.tolist(), d.qvel.tolist()
        if not math.isfinite(sum(qs) + sum(vs)) and not all(math.isfinite(v) for v in qs + vs):
            raise SimulationError("non-finite state", t, f"qpos = {qs}, qvel = {vs}")
        ia, ib = kin.qpos_adr
        da, db = kin.dof_adr
        q1, q2, dq1, dq2 = qs[ia], qs[ib], vs[da], vs[db]
        if self._two_dofs:
            x, y, j11, j12, j21, j22 = kin.forward_jacobian(q1, q2)
            self._J_base = (j11, j12, j21, j22)
            jx, jy = [0.0, 0.0], [0.0, 0.0]
            jx[da], jx[db], jy[da], jy[db] = j11, j12, j21, j22
            vx, vy = j11 * dq1 + j12 * dq2, j21 * dq1 + j22 * dq2
        else:
            self._J_base = kin.forward_jacobian(q1, q2)[2:]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jac, None, self._site)
            x, y, _ = d.site_xpos[self._site].tolist()
            jx, jy, _ = self._jac.tolist()
            vx = sum(map(mul, jx, vs))
            vy = sum(map(mul, jy, vs))
        limit = DIVERGENCE_SPEED_M_PER_S
        if vx * vx + vy * vy > limit * limit:
            raise SimulationError(
                f"divergence: handle speed above {limit:g} m/s",
                t,
                f"v = ({vx:.3g}, {vy:.3g}) m/s, q = ({q1:.4f}, {q2:.4f})",
            )
        true_rates = [c1 * dq1 + c2 * dq2 for c1, c2 in self._c]
        return q1, q2, x, y, vx, vy, jx, jy, true_rates

    def _estimate(self, k: int, q1: float, q2: float):
        """Encoders, measured kinematics, shaft-rate estimates, G and the reference forces."""
        quantum, beta, dt = self._quantum, self._beta, self._dt
        meas = [round((c1 * q1 + c2 * q2) / quantum) * quantum for c1, c2 in self._c]
        cp0, cp1 = self._cp
        qm1 = sum(map(mul, cp0, meas))
        qm2 = sum(map(mul, cp1, meas))
        xm, ym, a11, a12, a21, a22 = self.kin.forward_jacobian(qm1, qm2)
        noise = self._vel[k] if self._vel is not None else None
        shaft_rate, G = self._shaft_mv, self._G_mv
        nb = self.nb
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

    def _ft_reading(self, k: int, fhx: float, fhy: float) -> tuple[float, float]:
        bias_x, bias_y = self._bias
        fmx, fmy = fhx + bias_x, fhy + bias_y
        if self._ft is not None:
            e1, e2 = self._ft[k]
            fmx, fmy = fmx + e1, fmy + e2
        return fmx, fmy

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
        st, ctrl = self.state, self.controller
        st.t_s = t
        st.fd_x, st.fd_y, st.in_wall = self.fdx, self.fdy, self.in_wall
        st.v_x, st.v_y, st.fh_x, st.fh_y = vex, vey, fmx, fmy
        st.gap_m = self.wall.gap(xm, ym)
        st.x_meas_m, st.y_meas_m = xm, ym
        dfx, dfy = ctrl.desired_force(st) if self._own_desired else (self.fdx, self.fdy)
        tqx, tqy = a11 * fmx + a21 * fmy, a12 * fmx + a22 * fmy
        nb = self.nb
        tau_out, ax, ay = [0.0] * nb, [0.0] * nb, [0.0] * nb
        threshold = self._threshold
        en = st.brake_enabled.tolist()  # ControlState.brake_enabled: the FME over that subset
        if a11 * a22 - a12 * a21 == 0.0:  # singular measured pose: nothing is displayable
            region, fcx, fcy = (
                (fme_m.REGION_NONE if dfx == 0.0 and dfy == 0.0 else fme_m.REGION_ACTIVE),
                0.0,
                0.0,
            )
        elif nb == 2 and en[0] and en[1]:  # two brakes: the paper's form (control/fme.py)
            G = self._G_mv  # row-major (2, 2): g11, g12, g21, g22
            region, fcx, fcy, t1, t2 = fme.constrain(
                dfx, dfy, G[0], G[1], G[2], G[3], we[0], we[1], fmx, fmy, threshold
            )
            tau_out[0], tau_out[1] = t1, t2
        elif all(en):
            region, fcx, fcy = fme_m.constrain_m(
                dfx, dfy, rx, ry, we, self._share, tqx, tqy, threshold, tau_out, ax, ay
            )
        else:
            key = tuple(en)
            share = self._subset_shares.get(key)
            if share is None:
                share = self._subset_shares[key] = fme_m.subset_share_matrix(self.kin.coupling, en).tolist()
            region, fcx, fcy = fme_m.constrain_m(
                dfx, dfy, rx, ry, we, share, tqx, tqy, threshold, tau_out, ax, ay, en
            )
        st.fc_x, st.fc_y, st.region = fcx, fcy, region
        return region, fcx, fcy, dfx, dfy, tau_out

    def _physics(self, m, d, t, q1, q2, jx, jy, fhx, fhy, cmd):
        """The tick's physics substeps (hand force held, brake lag per step); returns the
        displayed force, J⁻ᵀ Cᵀ τ of the tick's mean brake friction-row forces τ."""
        qfa = self._qfa_mv
        for r, a in enumerate(jx):
            qfa[r] = a * fhx + jy[r] * fhy
        h, gain, tau, friction = self._h, self._gain, self.tau, self._friction_mv
        da, db = self.kin.dof_adr
        substeps = self._substeps
        brake_force = [0.0] * self.nb
        jt1 = jt2 = 0.0
        energy = self.energy
        step, qvel, qfc = mujoco.mj_step, d.qvel, d.qfrc_constraint
        rows_only = self._brake_rows_only
        pairs = self._lag_pairs
        for _ in range(substeps):
            for i, ti in pairs:
                v = tau[i] = tau[i] + (cmd[i] - tau[i]) * gain
                friction[ti] = v
            step(m, d)
            u = qvel.tolist()
            if rows_only:  # the generalized force is the brakes' alone
                f = qfc.tolist()
                energy += sum(map(mul, f, u)) * h
                jt1 += f[da]
                jt2 += f[db]
            else:
                energy = self._scan_brake_rows(d, u, h, energy, brake_force)
        self.energy = energy
        if not rows_only:
            for i, c1, c2, _, _ in self._col:
                jt1 += c1 * brake_force[i]
                jt2 += c2 * brake_force[i]
        jt1, jt2 = jt1 / substeps, jt2 / substeps
        b11, b12, b21, b22 = self._J_base  # the true base-joint Jacobian of this tick (`_sense`)
        det = b11 * b22 - b12 * b21
        for w in self._warnings:
            if w.number:
                raise SimulationError(
                    f"MuJoCo warning {warning_names(d)} (bad state, simulation reset)",
                    t,
                    f"q = ({q1:.4f}, {q2:.4f}) rad, hand force = ({fhx:.3g}, {fhy:.3g}) N, "
                    f"brake commands = ({', '.join(f'{v:.3g}' for v in cmd)}) N·m",
                )
        return (b22 * jt1 - b21 * jt2) / det, (b11 * jt2 - b12 * jt1) / det

    def _scan_brake_rows(self, d, u, h, energy, brake_force):
        """Adds the brakes' work from their friction rows (a closed chain's closure force is
        not a brake's) and accumulates each brake's row force."""
        da, db = self.kin.dof_adr
        u1, u2 = u[da], u[db]
        c, tid_to_brake = self._c, self._tid_to_brake
        if self._friction_rows_are_tendons:
            # rows ne … ne + nf − 1 are the friction rows (MuJoCo orders rows by type)
            ne, nf = d.ne, d.nf
            if nf:
                ids, forces = d.efc_id.tolist(), d.efc_force.tolist()
                for r in range(ne, ne + nf):
                    bi = tid_to_brake.get(ids[r])
                    if bi is not None:
                        c1, c2 = c[bi]
                        energy += forces[r] * (c1 * u1 + c2 * u2) * h
                        brake_force[bi] += forces[r]
            return energy
        for r_type, r_id, r_force in zip(d.efc_type.tolist(), d.efc_id.tolist(), d.efc_force.tolist()):
            if r_type == _FRICTION_TENDON and r_id in tid_to_brake:
                bi = tid_to_brake[r_id]
                energy += r_force * (c[bi][0] * u1 + c[bi][1] * u2) * h
                brake_force[bi] += r_force
        return energy


def _no_contacts(m) -> bool:
    """No geom pair can collide (contype/conaffinity all zero, no explicit pairs)."""
    return m.npair == 0 and not (m.geom_contype.any() and m.geom_conaffinity.any())


def warning_names(d) -> str:
    return ", ".join(mujoco.mjtWarning(i).name for i, w in enumerate(d.warning) if w.number)
