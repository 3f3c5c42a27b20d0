r"""`direct`: the paper's direct α-scaling law (§4.1, Eq. 14).

    α = −(Fh·Fd) / (Fc·Fd),  clipped to [0, 1];  α = 0 when Fh·Fd ≥ 0,

so that the resultant normal force on the handle, (Fh + α Fc)·Fd, vanishes. Fh is the F/T
reading (the hand's force on the handle), Fd and Fc are forces displayed on the hand.

When to use Eq. 14 (`direct_reading`):
  * `literal`: when Fd·v > 0 (outward motion), α = 1 otherwise, Fd·v = 0 included;
  * `ours` (default): unless the handle moves inward faster than `inward_threshold_m_per_s`.
    (Corrected after measurement, `passive_haptic_lab/experiments/mechanisms_issue10.py`: the literal reading does
    unstick a stuck brake 2 in contact — with brake 2 stuck and brake 1 released Fd·v = τd1·θ̇1 > 0
    on 99.4 % of stuck in-wall ticks — but Eq. 14 leaves no normal stiffness or damping, so the
    handle drifts; and the α = 1 inward branch with an absolute rate limit of 0.01 per tick, 5–8×
    the α in use at 50 Hz and 40–73× at 20 Hz, ratchets α up and throws the handle out.)
Then |α(k) − α(k−1)| is limited (paper §5.2), see `AlphaLimiter`.
"""

from passive_haptic.control.controllers.base import AlphaLimiter, Controller, ControlState


class Direct(Controller):
    name = "direct"

    def reset(self) -> None:
        p = self.params
        self.limiter = AlphaLimiter(p, self.dt_s, self.brake_response_s)
        self.literal = p.direct_reading == "literal"
        self.inward_threshold = p.inward_threshold_m_per_s

    def alpha(self, s: ControlState) -> float:
        if not s.in_wall:
            return self.limiter(1.0, reset=True)
        v_out = s.v_x * s.nd_x + s.v_y * s.nd_y
        if self.literal:
            use_eq14 = s.fd_x * s.v_x + s.fd_y * s.v_y > 0.0
        else:
            use_eq14 = v_out > -self.inward_threshold
        if not use_eq14:
            return self.limiter(1.0, reset=True)
        fc_fd = s.fc_x * s.fd_x + s.fc_y * s.fd_y
        if fc_fd <= 0.0:  # no displayable force: α has no effect, hold it
            return self.limiter.value
        fh_fd = s.fh_x * s.fd_x + s.fh_y * s.fd_y
        target = 0.0 if fh_fd >= 0.0 else min(1.0, -fh_fd / fc_fd)
        return self.limiter(target)
