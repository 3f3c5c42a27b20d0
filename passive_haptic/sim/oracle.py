r"""The `oracle`'s planner: predictive sampling over brake commands on a rollout copy of the run.

Privileged reference, not a deployable law (`passive_haptic.control.controllers.oracle`). The
planner reads the run's `Core` at a tick boundary: the true state, the scripted operator (its
future is part of the snapshot), the wall and the pre-drawn sensor noise, and searches the
brake commands the way MuJoCo MPC's predictive sampling does (Howell et al., 2022):

1. **Plan**: per brake i a piecewise-linear sequence of levels ℓ_i over the horizon of H
   ticks, K knots at t_j = j (H − 1) / (K − 1) (K = 1: constant), ℓ_i(k) = Σ_j B_kj ℓ_i(t_j)
   with B the linear interpolation matrix, and a flag per brake "held full". The command of
   tick k is cmd_i = τ_max for a brake held full, else min(ℓ_i(k) |τ*_i(k)|, τ_max), where τ*
   are the FME's torques (passive constraint and force approximation, `force_approximation.constrain`, on
   the TRUE state) for the privileged force F* that balances the hand at the surface
   (`Balance`): the displayable commands of the FME, brake by brake, closed-loop inside the
   rollout. ℓ = 0 releases the brake, ℓ = 1 displays F*, ℓ > 1 brakes harder (≤ `MAX_LEVEL`).
2. **Candidates** every R ticks: the nominal (the last best plan shifted by R ticks, its last
   knot held), every brake released (ℓ = 0), every brake at ℓ = 1, every brake full, each brake
   alone released, at ℓ = 1 or full (the others nominal): 4 + 3m structured ones; then N random ones,
   ℓ + σ ε clipped to [0, `MAX_LEVEL`], ε ~ N(0, 1) per knot, σ alternating between
   `oracle_noise_share` and a tenth of it (coarse and fine steps).
3. **Rollout**: each candidate from the same snapshot (`Core.snapshot` / `restore` on a second
   `Core` of the same scenario) for min(H, ticks left) ticks, with the same tick
   (`Core.begin_tick`, `Core.end_tick(commands=...)`); a rollout that faults (divergence, a
   MuJoCo warning) costs +∞.
4. **Keep the best** (lowest cost J; the first candidate on ties, so the nominal wins a tie);
   apply its first R ticks. When the nominal's cost is exactly 0 nothing can beat it (every
   term is ≥ 0) and the search stops there: in free space far from the wall, one rollout.

**Cost** J of a rollout: the leaderboard's criteria (`analysis/criteria.py`), each term scaled by
its threshold so that 1 is "at the bound", with the weights of `WEIGHTS`. With s the surface
tolerance, e = −g the signed surface error (> 0 inside), P the ticks where the hand presses
(−F_h·n ≥ 0.1 F), P' those after the first contact, C contact (δ > 0), S the settled part of P' (0.3 s
after the first contact), c = v/10 the chatter bound, v_s = v/5 the stall speed, v_t, v_n the
handle's speeds along and normal to the surface, f_t the hand's force along it, μ f_n the wall's
friction drag, h the ticks rolled out:

    J = w_s/h [Σ_P' (e/s)² + Σ_¬P' (e⁺/s)²]                        surface error
      + w_x/h [Σ (e⁺/s − 1)⁺² + Σ_P' (e⁻/s − 1)⁺²]                  beyond the tolerance s
      + w_e · re-entries                                            entries after the first
      + w_c/h Σ_S (v_n/c)²                                           chatter
      + w_t/h Σ_S (1 − v_t/v_s)⁺                                     stall (with a path)
      + w_w Σ (−ΔW_disp)⁺ / (F s)                                    displayed energy
      + w_d/h Σ_{P∪C} (f_t − μ f_n)⁺ / (F/2)                         drag

Defaults (`oracle_*` keys): H = 30 ticks (30 ms, 1.5 × the brake's 20 ms response), R = 4,
N = 10, K = 3, σ = 0.3: 20 rollouts of 30 ticks per search for two brakes, 26 for four.
Measured on this machine (2 cores shared, one core's CPU time; wall time grew 3–4× under the
shared load): `time passive-haptic run plain_wall_50hz --controller oracle` 35.1 s real,
35.0 s user on a quiet machine (43.7 s user under a load of 7) for the 4 s run (1000 searches,
≈ 19 000 rollouts), every criterion met; plain_wall_20hz the same
metrics (the oracle reads the wall, not the virtual environment's held samples);
suite_five_bar/plane_50hz ≈ 18 s per simulated second, suite_five_bar_pter/plane_50hz ≈ 27 s
per simulated second (closed chain, four brakes: over the 60 s budget for a 4 s run; lower
`oracle_samples` or raise `oracle_replan_ticks` there).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from passive_haptic.analysis import criteria, masks, metrics
from passive_haptic.control import force_approximation as fme
from passive_haptic.analysis.metric_registry import CONTACT_HYSTERESIS_M, PRESS_SHARE, STALL_SHARE
from passive_haptic.errors import SimulationError

MAX_LEVEL = 3.0  # the largest level ℓ a sample may take (× the balancing torques |τ*|)
# The cost's weights (each term is 1 at its criterion's bound; see the module docstring).
WEIGHTS = {
    "surface": 1.0,  # w_s: (e/s)² while pressing, penetration always
    "surface_excess": 10.0,  # w_x: beyond the tolerance s
    "entries": 5.0,  # w_e: per new entry into the wall (smooth: ≤ 2 entries)
    "chatter": 1.0,  # w_c: (v_n / (v/10))²
    "stall": 5.0,  # w_t: crawl below v/5 in the steady window (5: a jam outlasts the horizon)
    "energy": 1.0,  # w_w: displayed-force observer drop, per F·s
    "drag": 1.0,  # w_d: tangential hand force above the wall's friction, per F/2
}


@dataclasses.dataclass
class History:
    """What the cost needs from the run before the rollout (updated from the run's rows).

    Attributes:
      scanned: rows of the run already read.
      first_contact_t_s: time of the first tick in contact (δ > 0), None before it.
      armed: the entry counter is armed (the handle was last beyond the hysteresis outside).
      entries: the run's entries so far (`metrics.contact_entries`).
    """

    scanned: int = 0
    first_contact_t_s: float | None = None
    armed: bool = True
    entries: int = 0


class Cost:
    """The rollout cost J of a scenario (module docstring), evaluated on recorded rows.

    Args:
      scenario: the task (its operator, wall and thresholds).
      wall: its wall (`world.walls.make_wall`).
      n_brakes: m, for the recording's layout.
      weights: the weights (default `WEIGHTS`).
    """

    def __init__(self, scenario, wall, columns: dict, weights: dict | None = None):
        self.wall = wall
        self.weights = dict(WEIGHTS if weights is None else weights)
        op = scenario.operator
        self.max_force_N = op.max_force_N
        v = _reference_speed(scenario, wall)
        self.v = v
        th = criteria.thresholds(scenario, v)
        self.surface_m = th["surface_m"]
        self.chatter_m_per_s = th["chatter_m_per_s"]
        self.stall_m_per_s = STALL_SHARE * v if v else None
        self.drag_N = th["drag_N"]
        self.passive_J = th["passive_J"]
        self.mu = scenario.wall.friction_coefficient
        self.press_N = PRESS_SHARE * op.max_force_N
        self.plane_tangent = (
            metrics._travel_tangent(scenario) if scenario.wall.kind == "plane" else None  # noqa: SLF001
        )
        self.sense = -1.0 if op.kind == "contour" and getattr(op, "sense", "ccw") == "cw" else 1.0
        c = columns
        self.cols = {name: c[name] for name in ("t_s", "handle_pos_m", "handle_vel_m_per_s")}
        self.cols |= {name: c[name] for name in ("hand_force_N", "penetration_m", "passivity_displayed_J")}

    def __call__(self, rows: np.ndarray, history: History, w_before_J: float) -> float:
        """J of the rollout's rows (h, width), after the run's `history`, with the displayed
        observer at `w_before_J` before the first row."""
        terms = self.terms(rows, history, w_before_J)
        return sum(self.weights[k] * v for k, v in terms.items())

    def terms(self, rows: np.ndarray, history: History, w_before_J: float) -> dict[str, float]:
        """The unweighted terms of J (the keys of `WEIGHTS`)."""
        c = self.cols
        h = len(rows)
        t = rows[:, c["t_s"]]
        pos, vel, fh = (
            rows[:, c["handle_pos_m"]],
            rows[:, c["handle_vel_m_per_s"]],
            rows[:, c["hand_force_N"]],
        )
        pen = rows[:, c["penetration_m"]]
        gap, normal = self.wall._field(pos)  # noqa: SLF001 (the vectorized signed gap and normal)
        if self.plane_tangent is not None:
            tangent = np.broadcast_to(self.plane_tangent, pos.shape)
        else:
            tangent = self.sense * np.column_stack((-normal[:, 1], normal[:, 0])) * self.wall._ccw_sign  # noqa: SLF001
        inward = -np.sum(fh * normal, axis=1)
        contact = pen > 0.0
        first = history.first_contact_t_s
        if first is None and contact.any():
            first = float(t[int(np.argmax(contact))])
        touched = np.zeros(h, dtype=bool) if first is None else t >= first
        pressing = inward >= self.press_N
        window = pressing & touched
        settled = window & masks.settled_after(t, first)
        s = self.surface_m
        e = -gap / s
        e_in = np.maximum(e, 0.0)
        e_out = np.maximum(-e, 0.0)
        surface = float(np.sum(np.where(window, e * e, e_in * e_in))) / h
        over_in = np.maximum(e_in - 1.0, 0.0)
        over_out = np.where(window, np.maximum(e_out - 1.0, 0.0), 0.0)
        excess = float(np.sum(over_in * over_in + over_out * over_out)) / h
        entries, armed = history.entries, history.armed
        for g in (-gap).tolist():  # signed penetration, hysteresis as `metrics.contact_entries`
            if armed and g > CONTACT_HYSTERESIS_M:
                entries, armed = entries + 1, False
            elif not armed and -g > CONTACT_HYSTERESIS_M:
                armed = True
        reentries = entries - max(history.entries, 1) if entries > 1 else 0
        vn = np.sum(vel * normal, axis=1) / self.chatter_m_per_s
        chatter = float(np.sum(np.where(settled, vn * vn, 0.0))) / h
        stall = 0.0
        if self.stall_m_per_s:
            vt = np.sum(vel * tangent, axis=1) / self.stall_m_per_s
            stall = float(np.sum(np.where(settled, np.maximum(1.0 - vt, 0.0), 0.0))) / h
        w = np.concatenate(([w_before_J], rows[:, c["passivity_displayed_J"]]))
        energy = float(np.sum(np.maximum(-np.diff(w), 0.0))) / self.passive_J
        ft = np.sum(fh * tangent, axis=1) - self.mu * inward
        drag = float(np.sum(np.where(pressing | contact, np.maximum(ft, 0.0), 0.0))) / (self.drag_N * h)
        return {
            "surface": surface,
            "surface_excess": excess,
            "entries": float(reentries),
            "chatter": chatter,
            "stall": stall,
            "energy": energy,
            "drag": drag,
        }


def _reference_speed(scenario, wall) -> float | None:
    """v: the operator reference's mean speed along the surface over the run (as the metrics
    compute it), None without a path along the surface."""
    t = np.arange(scenario.n_ticks) * scenario.control_period_s
    distance = metrics.reference_distance_m({"t_s": t}, scenario, wall)
    if distance is None or abs(distance) < metrics.MIN_REFERENCE_TRAVEL_M:
        return None
    return abs(distance) / max(float(t[-1] - t[0]), scenario.control_period_s)


def interpolation(horizon_ticks: int, knots: int) -> np.ndarray:
    """B (H, K): cmd(k) = Σ_j B_kj u_j, linear between knots at t_j = j (H − 1) / (K − 1)."""
    if knots == 1:
        return np.ones((horizon_ticks, 1))
    at = np.arange(horizon_ticks, dtype=float) * (knots - 1) / max(horizon_ticks - 1, 1)
    B = np.zeros((horizon_ticks, knots))
    for k, a in enumerate(at):
        j = min(int(a), knots - 2)
        f = a - j
        B[k, j], B[k, j + 1] = 1.0 - f, f
    return B


def shift(horizon_ticks: int, knots: int, ticks: int) -> np.ndarray:
    """S (K, K): the knots of a plan `ticks` later, u' = S u (the last knot held)."""
    if knots == 1:
        return np.ones((1, 1))
    at = np.arange(knots, dtype=float) * (horizon_ticks - 1) / (knots - 1) + ticks
    at = np.minimum(at, horizon_ticks - 1) * (knots - 1) / max(horizon_ticks - 1, 1)
    S = np.zeros((knots, knots))
    for i, a in enumerate(at):
        j = min(int(a), knots - 2)
        f = a - j
        S[i, j], S[i, j + 1] = 1.0 - f, f
    return S


class Candidate(NamedTuple):
    """A candidate plan: per brake level knots ℓ (K, m) and which brakes are held full (m,)."""

    levels: np.ndarray
    full: np.ndarray


def candidates(nominal: Candidate, samples: int, noise_share: float, rng) -> list[Candidate]:
    """Every candidate of a search, nominal first (module docstring, step 2)."""
    levels, full = nominal
    K, m = levels.shape
    none = np.zeros(m, dtype=bool)
    out = [nominal, Candidate(np.zeros_like(levels), none), Candidate(np.ones_like(levels), none)]
    out.append(Candidate(levels, np.ones(m, dtype=bool)))
    for i in range(m):
        for level in (0.0, 1.0):  # brake i alone released, or at the balancing level
            u = levels.copy()
            u[:, i] = level
            out.append(Candidate(u, _with(full, i, False)))
        out.append(Candidate(levels, _with(full, i, True)))
    for n in range(samples):
        sigma = noise_share * (1.0 if n % 2 == 0 else 0.1)
        out.append(Candidate(np.clip(levels + sigma * rng.standard_normal((K, m)), 0.0, MAX_LEVEL), full))
    return out


def _with(mask: np.ndarray, i: int, value: bool) -> np.ndarray:
    out = mask.copy()
    out[i] = value
    return out


class Balance:
    """|τ*|: the FME's brake torques (`force_approximation.constrain`, the passive constraint and force
    approximation with the TRUE state: base-joint Jacobian, shaft rates, hand force) for the
    privileged desired force

        F* = n (f_in⁺ + k* δ + b* v_in⁺),   k* = 4 F / s,   b* = F / (10 c),

    along the outward wall normal n at the true handle position: the hand's inward push f_in =
    −F_h·n, the true penetration δ and inward speed v_in = −v·n (c the chatter bound, F the
    hand's force bound, s the surface tolerance). A level ℓ = 1 displays what balances the hand
    and pulls the handle back to the surface (k* δ = F at δ = s/4); the search scales it.
    """

    def __init__(self, core, cost: Cost):
        self.core = core
        self.wall = core.wall
        self.stiffness_N_per_m = 4.0 * cost.max_force_N / cost.surface_m
        self.damping_N_s_per_m = cost.max_force_N / (10.0 * cost.chatter_m_per_s)
        m = core.nb
        self.tau, self.ax, self.ay = [0.0] * m, [0.0] * m, [0.0] * m
        self.threshold = core.scenario.device.stick_threshold_rad_per_s

    def __call__(self) -> list[float]:
        """|τ*_i| for the tick `core.begin_tick` just sensed (`core.tick_context`)."""
        core = self.core
        c = core.tick_context
        b11, b12, b21, b22 = core._J_base  # noqa: SLF001 (the true base-joint Jacobian)
        det = b11 * b22 - b12 * b21
        if det == 0.0:
            return [0.0] * core.nb
        delta, nx, ny = self.wall.evaluate(c.x, c.y)
        f_in = -(c.fhx * nx + c.fhy * ny)
        v_in = -(c.vx * nx + c.vy * ny)
        mag = max(f_in, 0.0) + self.stiffness_N_per_m * delta + self.damping_N_s_per_m * max(v_in, 0.0)
        pairs = core._c  # noqa: SLF001 (the coupling rows c_i)
        rx = [(b22 * c1 - b21 * c2) / det for c1, c2 in pairs]
        ry = [(b11 * c2 - b12 * c1) / det for c1, c2 in pairs]
        tqx, tqy = b11 * c.fhx + b21 * c.fhy, b12 * c.fhx + b22 * c.fhy
        tau = self.tau
        fme.constrain(
            mag * nx, mag * ny, rx, ry, c.true_rates, core._share, tqx, tqy,  # noqa: SLF001
            self.threshold, tau, self.ax, self.ay, tau_max=core._tau_max,  # noqa: SLF001
        )  # fmt: skip
        return [abs(t) for t in tau]


def apply(core, balance: Balance, levels_row, full, tau_max: float) -> None:
    """The second half of a tick with a candidate's commands: cmd_i = τ_max if brake i is held
    full, else min(ℓ_i |τ*_i|, τ_max) (after `core.begin_tick`)."""
    star = balance()
    core.end_tick(
        commands=[tau_max if f else min(lv * t, tau_max) for lv, t, f in zip(levels_row, star, full)]
    )


class Planner:
    """The search for one run (`Core` builds it for a controller with `privileged = True`).

    Args:
      core: the run's `Core`; its controller holds the search state (`Oracle`).
    """

    def __init__(self, core):
        self.core = core
        scenario = core.scenario
        # The same scenario, controller and pre-drawn noise; built from the run's own class, so
        # this module needs no import of `sim.core` (which imports it: one way).
        self.rollout = type(core)(scenario)
        self.tau_max = core._tau_max  # noqa: SLF001
        self.nb = core.nb
        self.n_ticks = scenario.n_ticks
        self.columns = core.recording.columns
        self.cost = Cost(scenario, core.wall, self.columns)
        self.balance = Balance(core, self.cost)
        self.rollout_balance = Balance(self.rollout, self.cost)
        ctrl = core.controller
        self.H, self.R, self.K = ctrl.horizon_ticks, ctrl.replan_ticks, ctrl.knots
        self.B = interpolation(self.H, self.K)
        self.S = shift(self.H, self.K, self.R)
        self.rollouts = 0  # rollouts run (for the budget's measurements)
        self.searches = 0
        self.best_cost = math.nan  # the last search's best J

    def prepare(self) -> None:
        """At the tick boundary: searches when the plan is R ticks old (or at the first tick)."""
        ctrl = self.core.controller
        if ctrl.history is None:
            ctrl.history = History()
            ctrl.plan = Candidate(np.zeros((self.K, self.nb)), np.zeros(self.nb, dtype=bool))
        self._update_history(ctrl.history)
        if ctrl.plan_age == 0 or ctrl.plan_age >= self.R:
            nominal = ctrl.plan
            if ctrl.plan_age >= self.R:
                nominal = Candidate(self.S @ nominal.levels, nominal.full)
            # The sampler of this search, from (scenario seed, oracle_seed, tick): no state to
            # carry, so a snapshot restores the search exactly and costs no generator copy.
            rng = np.random.default_rng([self.core.scenario.seed, ctrl.seed, self.core.k])
            ctrl.plan = self.search(nominal, rng, ctrl.history)
            ctrl.plan_age = 0

    def finish_tick(self) -> None:
        """After `core.begin_tick`: the tick's commands from the plan, and its second half."""
        ctrl = self.core.controller
        apply(self.core, self.balance, self.B[ctrl.plan_age] @ ctrl.plan.levels, ctrl.plan.full, self.tau_max)
        ctrl.plan_age += 1

    def search(
        self, nominal: Candidate, rng, history: History, cands: list[Candidate] | None = None
    ) -> Candidate:
        """The best candidate from this tick (module docstring, steps 2–4).

        Args:
          nominal: the nominal plan.
          rng: the sampler (`numpy.random.Generator`).
          history: the run's contact history.
          cands: the candidates to search instead of `candidates(...)` (tests enumerate them).
        """
        self.searches += 1
        snap = self.core.snapshot()
        w_before = self.core.passivity_disp
        ctrl = self.core.controller
        if cands is None:
            cands = candidates(nominal, ctrl.samples, ctrl.noise_share, rng)
        best, best_cost = nominal, math.inf
        for n, cand in enumerate(cands):
            cost = self.evaluate(snap, cand, history, w_before)
            if cost < best_cost:
                best, best_cost = cand, cost
            if n == 0 and cost == 0.0:
                break
        self.best_cost = best_cost
        return best

    def evaluate(self, snap, cand: Candidate, history: History, w_before_J: float) -> float:
        """J of one candidate rolled out from `snap`."""
        core = self.rollout
        core.restore(snap)
        k0 = core.k
        h = min(self.H, self.n_ticks - k0)
        levels = (self.B[:h] @ cand.levels).tolist()
        full, balance, tau_max = cand.full.tolist(), self.rollout_balance, self.tau_max
        self.rollouts += 1
        try:
            for row in levels:
                core.begin_tick()
                apply(core, balance, row, full, tau_max)
        except (SimulationError, ArithmeticError, ValueError):
            return math.inf
        rows = core.recording.table[k0 : k0 + h]
        return self.cost(rows, history, w_before_J)

    def _update_history(self, history: History) -> None:
        """Reads the run's rows recorded since the last call into `history`."""
        k = self.core.k
        if history.scanned >= k:
            return
        rows = self.core.recording.table[history.scanned : k]
        c = self.columns
        pen = rows[:, c["penetration_m"]]
        if history.first_contact_t_s is None and (pen > 0.0).any():
            history.first_contact_t_s = float(rows[int(np.argmax(pen > 0.0)), c["t_s"]])
        gap = self.core.wall.signed_gap(rows[:, c["handle_pos_m"]])
        armed, entries = history.armed, history.entries
        for g in (-gap).tolist():
            if armed and g > CONTACT_HYSTERESIS_M:
                armed, entries = False, entries + 1
            elif not armed and -g > CONTACT_HYSTERESIS_M:
                armed = True
        history.armed, history.entries = armed, entries
        history.scanned = k


def planned_tick(core, k: int) -> None:
    """A privileged controller's tick (`privileged = True`: `oracle`; `Core` installs it): the
    planner searches from the tick boundary, then the tick's second half runs with the plan's
    commands in place of the FME's."""
    if core._planner is None:  # noqa: SLF001 (built at the first tick, kept off the snapshot)
        core._planner = Planner(core)  # noqa: SLF001
    core._planner.prepare()  # noqa: SLF001
    core.begin_tick()
    core._planner.finish_tick()  # noqa: SLF001
