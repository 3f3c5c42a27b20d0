"""The physics half of the one tick (`sim/core.py::Core`): the brake command through its lag
into each brake tendon's friction, the MuJoCo substeps, the brake rows' work and displayed force,
and the checks on MuJoCo's state (bad-state warnings, divergence). A mixin, so the tick calls
them as methods of `Core`."""

from __future__ import annotations

from operator import mul
from typing import TYPE_CHECKING

import mujoco

from passive_haptic.errors import SimulationError

if TYPE_CHECKING:
    from passive_haptic.sim.core import Core

_FRICTION_TENDON = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON)
BAD_STATE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)
DIVERGENCE_SPEED_M_PER_S = 100.0  # a handle faster than this has diverged


def physics(self: Core, t, q1, q2, jx, jy, fhx, fhy, cmd):
    """The tick's physics substeps (hand force held, brake lag per step); returns the
    displayed force, J⁻ᵀ Cᵀ τ of the tick's mean brake friction-row forces τ."""
    qfa = self._qfa_mv
    if self._two_dofs:
        qfa[0], qfa[1] = jx[0] * fhx + jy[0] * fhy, jx[1] * fhx + jy[1] * fhy
    else:
        for r, a in enumerate(jx):
            qfa[r] = a * fhx + jy[r] * fhy
    substeps = self._substeps
    jt1, jt2 = self._substep_loop(self, cmd)  # chosen once per run (`substep_loop`)
    jt1, jt2 = jt1 / substeps, jt2 / substeps
    b11, b12, b21, b22 = self._J_base  # the true base-joint Jacobian of this tick (`_sense`)
    det = b11 * b22 - b12 * b21
    warnings, (w1, w2, w3) = self._warn_mv, self._warn_idx
    if warnings[w1] or warnings[w2] or warnings[w3]:
        raise SimulationError(
            f"MuJoCo warning {warning_names(self._d)} (bad state, simulation reset)",
            t,
            f"q = ({q1:.4f}, {q2:.4f}) rad, hand force = ({fhx:.3g}, {fhy:.3g}) N, "
            f"brake commands = ({', '.join(f'{v:.3g}' for v in cmd)}) N·m",
        )
    return (b22 * jt1 - b21 * jt2) / det, (b11 * jt2 - b12 * jt1) / det


def substeps_two_brakes(self: Core, cmd):
    """The substeps of a device with two brakes whose friction rows are its only
    constraints and whose only dofs are the base joints (the arm): brake i's row force is
    qfrc_constraint[i], the brake work Σ f·q̇ h. Returns Σ over the substeps of the base
    joints' constraint forces (jt1, jt2); updates the brake lag and the brake energy."""
    m, d, step, substeps, gain, h, friction, i1, i2, qvel, qfc = self._arm_step
    c1, c2 = cmd
    tau = self.tau
    t1, t2 = tau
    energy = self.energy
    jt1 = jt2 = 0.0
    for _ in substeps:
        t1 = friction[i1] = t1 + (c1 - t1) * gain
        t2 = friction[i2] = t2 + (c2 - t2) * gain
        step(m, d)
        f1, f2 = qfc[0], qfc[1]
        energy += (f1 * qvel[0] + f2 * qvel[1]) * h  # = sum(...): only a −0.0 could differ, adding nothing
        jt1 += f1
        jt2 += f2
    tau[0], tau[1] = t1, t2
    self.energy = energy
    return jt1, jt2


def substep_loop(fast_two_brakes: bool, brake_rows_only: bool, friction_rows_are_tendons: bool):
    """The substep loop a device runs, chosen once when a run starts: the arm's unrolled
    `substeps_two_brakes`, `substeps_tendon_rows` (friction rows all brake tendons', other rows
    too: a closed chain), or `substeps_any`."""
    if fast_two_brakes:
        return substeps_two_brakes
    if not brake_rows_only and friction_rows_are_tendons:
        return substeps_tendon_rows
    return substeps_any


def brake_lag(tau, cmd, gain, friction, pairs) -> None:
    """One substep of every brake's first-order lag τ ← τ + (c − τ)·gain, written into its
    tendon's frictionloss (`pairs`: brake index, tendon id)."""
    for i, ti in pairs:
        v = tau[i] = tau[i] + (cmd[i] - tau[i]) * gain
        friction[ti] = v


def substeps_any(self: Core, cmd):
    """The substeps of any device (`substeps_two_brakes` is the arm's unrolled case,
    `substeps_tendon_rows` a closed chain's). Returns Σ over the substeps of the base joints'
    brake forces (Cᵀ τ for closed chains)."""
    m, d = self._m, self._d
    h, gain, tau, friction = self._h, self._gain, self.tau, self._friction_mv
    da, db = self._da, self._db
    brake_force = [0.0] * self.nb
    jt1 = jt2 = 0.0
    energy = self.energy
    step, qvel, qfc = mujoco.mj_step, self._qvel, d.qfrc_constraint
    rows_only = self._brake_rows_only
    pairs = self._lag_pairs
    for _ in range(self._substeps):
        brake_lag(tau, cmd, gain, friction, pairs)
        step(m, d)
        u = qvel.tolist()
        if rows_only:  # the generalized force is the brakes' alone
            f = qfc.tolist()
            energy += sum(map(mul, f, u)) * h
            jt1 += f[da]
            jt2 += f[db]
        else:
            energy = scan_brake_rows(self, d, u, h, energy, brake_force)
    self.energy = energy
    if not rows_only:
        for i, c1, c2, _, _ in self._col:
            jt1 += c1 * brake_force[i]
            jt2 += c2 * brake_force[i]
    return jt1, jt2


def substeps_tendon_rows(self: Core, cmd):
    """`substeps_any` for a device whose friction rows are all brake tendons' but which has
    other constraint rows too (a closed chain's loop closure): rows ne … ne + nf − 1 are the
    friction rows (MuJoCo orders rows by type), each brake's row force read from them, its work
    f · (c_i · q̇_base) h."""
    m, d = self._m, self._d
    h, gain, tau, friction = self._h, self._gain, self.tau, self._friction_mv
    qv = self._qvel_mv
    da, db = self._da, self._db
    brake_force = [0.0] * self.nb
    energy = self.energy
    step = mujoco.mj_step
    c, brake_of = self._c, self._tid_to_brake.get
    pairs = self._lag_pairs
    for _ in range(self._substeps):
        brake_lag(tau, cmd, gain, friction, pairs)
        step(m, d)
        nf = d.nf
        if nf:
            u1, u2 = qv[da], qv[db]
            ne = d.ne
            for tid, f in zip(d.efc_id[ne : ne + nf].tolist(), d.efc_force[ne : ne + nf].tolist()):
                bi = brake_of(tid)
                if bi is not None:
                    c1, c2 = c[bi]
                    energy += f * (c1 * u1 + c2 * u2) * h
                    brake_force[bi] += f
    self.energy = energy
    jt1 = jt2 = 0.0
    for i, c1, c2, _, _ in self._col:
        jt1 += c1 * brake_force[i]
        jt2 += c2 * brake_force[i]
    return jt1, jt2


def scan_brake_rows(self: Core, d, u, h, energy, brake_force):
    """Adds the brakes' work from their friction rows and accumulates each brake's row force,
    for a device with dof friction rows too (a brake's rows found by type and tendon id; a
    device whose friction rows are all tendons' takes `substeps_tendon_rows` instead)."""
    da, db = self._da, self._db
    u1, u2 = u[da], u[db]
    c, tid_to_brake = self._c, self._tid_to_brake
    for r_type, r_id, r_force in zip(d.efc_type.tolist(), d.efc_id.tolist(), d.efc_force.tolist()):
        if r_type == _FRICTION_TENDON and r_id in tid_to_brake:
            bi = tid_to_brake[r_id]
            energy += r_force * (c[bi][0] * u1 + c[bi][1] * u2) * h
            brake_force[bi] += r_force
    return energy


def warning_names(d) -> str:
    return ", ".join(mujoco.mjtWarning(i).name for i, w in enumerate(d.warning) if w.number)
