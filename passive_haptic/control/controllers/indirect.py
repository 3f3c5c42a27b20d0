r"""`indirect`: the paper's energy-based α law (§4.2, Eqs. 20–24).

Along n_d, with v = v_handle·n_d (outward positive) and fc1 = −Fc·n_d (the force on the device,
after the passive constraint and region II scaling; SPEC §5 sign convention):

    W(k)    = W(k−1) + α(k−1) fc1(k−1) v(k) Δt      (Eq. 20, applied α)
    Wc(k+1) = W(k) + v(k) fc1(k) Δt                  (Eq. 21)
    α(k)    = K / (v(k) fc1(k) Wc(k+1))  if Wc < 0 and v fc1 < 0, else 1   (Eq. 24)

bounded to 0 < α ≤ 1 and rate-limited (`AlphaLimiter`). K > 0 is in W·J (`[controller] K`;
the paper gives no value). Only the signs of the hand torques (stick mode) come from the F/T
sensor, through the passive constraint; no force magnitude does.

Why it chatters (measured, `passive_haptic_lab/analysis/indirect_mechanism.py`, report "Mechanisms, measured"): not
because "α = 1 whenever v = 0" — the handle is still on well under 1 % of in-wall ticks. The
first contact leaves W > 0 (≈ +5 J on plain_wall_50hz), so Wc > 0 and α = 1 until ≈ 0.47 s;
afterwards the formula branch is active on ≈ 70 % of in-wall ticks, but K is unscaled against
fc1 ≈ 4e3 N and Eq. 24 carries no hand-force information, and the else-branch ticks step α up
by the absolute rate limit: brake 2's command stays saturated on 70–93 % of in-wall ticks for
K = 1e-4 … 1.
"""

from passive_haptic.control.controllers.base import AlphaLimiter, Controller, ControlState


class Indirect(Controller):
    name = "indirect"

    def reset(self) -> None:
        p = self.params
        self.limiter = AlphaLimiter(p, self.dt_s, self.brake_response_s)
        self.K = p.K
        self.W_J = p.W0_J
        self.Wc_J = p.W0_J
        self.fc1_prev_N = 0.0
        self.alpha_prev = 1.0

    def alpha(self, s: ControlState) -> float:
        v = s.v_x * s.nd_x + s.v_y * s.nd_y
        fc1 = -(s.fc_x * s.nd_x + s.fc_y * s.nd_y)
        dt = self.dt_s
        self.W_J += self.alpha_prev * self.fc1_prev_N * v * dt
        Wc = self.W_J + v * fc1 * dt
        self.Wc_J = Wc
        power = v * fc1
        if Wc < 0.0 and power < 0.0:
            # v fc1 Wc > 0 here, but the product of two tiny numbers may underflow to 0.0,
            # where K / (v fc1 Wc) → +∞ (α = 1; measured on disc_convex at k = 1e4 N/m, 50 Hz).
            denominator = power * Wc
            if denominator > 0.0:
                target = min(1.0, self.K / denominator)
            else:
                target = 1.0 if self.K > 0.0 else 0.0
            alpha = self.limiter(target)
        else:
            alpha = self.limiter(1.0, reset=True)
        self.alpha_prev = alpha
        self.fc1_prev_N = fc1
        return alpha
