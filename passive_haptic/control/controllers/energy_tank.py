r"""An energy tank on the common passivity observer: the most normal force that keeps W ≥ 0.

The testbed judges every controller by one observer (SPEC §5, README "Sign conventions"):

    W(k) = W(k−1) + f(k−1) v(k) Δt,   f = −α Fc·n_d,   v = v_handle·n_d,

the energy the device port has absorbed (≥ 0 passive). Inside a wall Fc·n_d > 0, so f < 0: the
port absorbs energy while the handle moves in (v < 0) and gives it back while the handle moves
out (v > 0) under an outward command. A law that pushes the handle back out further than it went
in *under its own force* is active by this measure, however passive its intended impedance is:
the energy of the first contact's overshoot, travelled while Fd was still 0 (the VE hold) or
small, was never absorbed, so a spring that returns the handle from there spends energy the port
does not have.

The tank runs the same observer inside the controller, on what the controller can see (its own
command before the torque limit, as the observer uses, and the measured handle position x̂ from
the encoders instead of the true velocity):

    Ŵ(k) = Ŵ(k−1) + f(k−1) n_d·(x̂(k) − x̂(k−1)),

i.e. the work of last tick's force over the displacement it acted on. Booking the estimated
velocity instead, f(k−1) v̂_n(k) Δt, was tried first and does not work: the filtered estimate lags
the true velocity, so over an in/out ripple Σ f v̂ Δt and Σ f v Δt drift apart (measured on
plain_wall_20hz seed 0, soft brake row: Ŵ stayed at the reserve, 1e-4 J, while W fell to
−1.9 mJ). A position difference telescopes: over any interval with f constant the booked work is
f times the measured displacement, off by at most f × one encoder step, never accumulating. (One
count of the handle along n is 6.3 µm on the arm at 40000 counts/rev, so ≈ 9 µJ at the measured
1.5 N push; this docstring said "≈ 3 N × 0.04 mm ≈ 1e-4 J", the shipped hand's force bound and a
count six times too large.)

The tank then bounds the command of this tick, whose energy the observer books with the next tick's
velocity, using v̂_n(k) as the prediction of v_n(k+1). When v̂_n(k) > 0 (moving out) and
Fc·n_d > 0,

    α ≤ α_max = (Ŵ(k) − W_r) / (Fc·n_d · v̂_n(k) · Δt),   (α_max clipped to [0, 1]),

so the predicted Ŵ(k+1) = Ŵ(k) − α Fc·n_d v̂_n(k) Δt stays ≥ W_r. Moving in (v̂_n ≤ 0) or with
nothing displayable along n_d (Fc·n_d ≤ 0) the bound is 1: such a command can only fill the tank.

Choices:

* The reserve W_r ≥ 0 (`reserve_J`; `direct_impedance` sets it every tick to its
  `tank_reserve_counts` × one encoder step × the measured push) absorbs what the booking and the
  prediction miss: the encoder step (above), the one-tick delay between the command and the
  velocity the observer books it with (the handle reversing between ticks) and the estimator's
  error in the prediction v̂_n(k) ≈ v_n(k+1). With W_r = 0 the bound is exact only if both are
  exact.
* What is booked is the law's choice (`commit`): `direct_impedance` books α no larger than the
  α at which a brake reaches its torque limit, since beyond it the brakes display no more.
* The tank never *adds* force: it only lowers α. A law under it keeps α ∈ [0, 1] and its sign
  rules; where the tank binds, the handle moves out freely (α = 0 displays nothing), and the
  hand, which pushes in, brings it back, refilling the tank. That can make the wall softer: a
  law that anchors its spring where the tank can pay (`direct_impedance`'s `tank_anchor`) lets
  the handle rest deeper. (Corrected: this docstring said the tank "cannot make the wall softer
  on the way in". Measured with a 5000 counts/rev encoder on plain_wall_50hz, seed 0, under
  `direct_impedance` before its re-tune: 4.12 mm deep with the tank, 0.93 mm without; after the
  re-tune 0.42 mm both ways: passive_haptic_lab/experiments/retune_extensions.txt.)
* The tank keeps its level across contacts, as the observer does from t = 0.
"""

from __future__ import annotations


class EnergyTank:
    """The controller-side copy of the common passivity observer, and the α bound it implies.

    Args:
      dt_s: control period Δt.
      reserve_J: W_r, the level the bound keeps the predicted Ŵ above.
    """

    def __init__(self, dt_s: float, reserve_J: float):
        self.dt_s = dt_s
        self.reserve_J = reserve_J
        self.level_J = 0.0
        self.force_prev_N = 0.0

    def observe(self, displacement_n_m: float) -> float:
        """Book last tick's force over the normal displacement since then; return Ŵ(k)."""
        self.level_J += self.force_prev_N * displacement_n_m
        return self.level_J

    def alpha_max(self, fc_n_N: float, v_n_m_per_s: float) -> float:
        """The largest α whose predicted booking keeps Ŵ ≥ W_r (1 when it cannot drain)."""
        drain = fc_n_N * v_n_m_per_s * self.dt_s  # energy α = 1 would give back next tick
        if drain <= 0.0:
            return 1.0
        room = self.level_J - self.reserve_J
        if room <= 0.0:
            return 0.0
        return 1.0 if room >= drain else room / drain

    def commit(self, alpha: float, fc_n_N: float) -> None:
        """Remember this tick's force f = −α Fc·n_d for the next booking."""
        self.force_prev_N = -alpha * fc_n_N
