r"""`tdpc`: Hannaford and Ryu's time-domain passivity control as the paper's §3 applies it.

Along n_d (the unit vector of Fd), with v = v_handle·n_d (outward positive):

    fe(k) = −|Fd(k)|                      force on the environment
    W(k)  = W(k−1) + fd(k−1) v(k) Δt      passivity observer (Eq. 6)
    Wc    = W(k) + fe(k) v(k) Δt          predicted energy (Eq. 7)
    α(k)  = −Wc / (v(k)² Δt) if Wc < 0 else 0   (Eq. 8; Δt so α is in N·s/m)
    fd(k) = fe(k) + α(k) v(k)             (Eq. 5)

The displayed force −fd n_d then goes through the passive constraint like any desired force.
Its known weakness (paper §3): when α v > |fe| on pulling out, the displayed force points into
the wall and a brake engages against the operator.
"""

from passive_haptic.control.controllers.base import Controller, ControlState


class TDPC(Controller):
    name = "tdpc"

    def reset(self) -> None:
        self.W_J = self.params.W0_J
        self.fd_prev_N = 0.0
        self.damping_N_s_per_m = 0.0

    def desired_force(self, s: ControlState) -> tuple[float, float]:
        nx, ny = s.nd_x, s.nd_y
        v = s.v_x * nx + s.v_y * ny
        fe = -(s.fd_x * nx + s.fd_y * ny)
        dt = self.dt_s
        self.W_J += self.fd_prev_N * v * dt
        Wc = self.W_J + fe * v * dt
        damping = -Wc / (v * v * dt) if (Wc < 0.0 and v != 0.0) else 0.0
        fd = fe + damping * v
        self.damping_N_s_per_m = damping
        self.fd_prev_N = fd
        return -fd * nx, -fd * ny
