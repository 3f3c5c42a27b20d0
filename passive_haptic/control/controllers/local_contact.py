r"""The wall at the control rate, and the handle's encoder resolution: helpers the extensions share.

**The wall at the control rate.** The virtual environment samples the handle at its own rate
(20 or 50 Hz) and holds Fd in between (SPEC §3): a handle that crosses the surface just after a
sample is inside for up to one VE period (50 ms at 20 Hz) before any law sees Fd ≠ 0, and a
handle that leaves is still braked by the held Fd for as long. The controller runs at 1 kHz and
reads the measured gap `ControlState.gap_m` (encoders, control rate) and the VE's last normal
n_d, so it can place the wall where the encoders say it is, the "intermediate representation" of
haptic rendering (a local model the slow VE updates and the fast loop renders; Adachi et al.
1995, Mark et al. 1996): inside when gap_m < 0, with the VE's held Fd while the VE agrees and
k δ n_d (k the VE's stiffness, δ = −gap_m) while its last sample was still outside; outside
(no force) when gap_m ≥ 0, whatever the VE holds. Measured (`none` + this, seed 0): the first
contact's depth on suite/plane_20hz 1.93 → 0.22 mm; on the 50 Hz plane with a 10 N·s/m hand
(0.24 m/s approach) 3.44 → 0.84 mm.

**One encoder count at the handle.** A count on brake shaft i moves the handle by q G e_i
(q = 2π / counts per revolution, G = J C⁺ at the measured pose); along the normal n, by
q |n·G e_i|. `normal_count_m` is the largest over the brakes: the normal position resolution.
Measured in contact at 40000 counts/rev (passive_haptic_lab/experiments/retune_extensions.txt): 6.1–6.3 µm on the
arm (plane, square corners), 4.3–5.0 µm on the five-bar, 2.7–2.9 µm with P-TER's four brakes.
"""

from __future__ import annotations

from passive_haptic.control.controllers.base import ControlState


def wall_at_control_rate(s: ControlState, stiffness_N_per_m: float) -> tuple[float, float, bool]:
    """(Fd_x, Fd_y, inside): the desired force with the wall placed by the measured gap.

    Inside (gap_m < 0): the VE's held Fd while its sample was inside too, else k δ n_d.
    Outside: (0, 0), even while the VE still holds a sample from inside.
    """
    gap = s.gap_m
    if not gap < 0.0:
        return 0.0, 0.0, False
    if s.in_wall:
        return s.fd_x, s.fd_y, True
    f = -stiffness_N_per_m * gap
    return f * s.nd_x, f * s.nd_y, True


def normal_count_m(s: ControlState, quantum_rad: float) -> float:
    """The handle's normal displacement for one encoder count, max_i q |n_d·G e_i|."""
    g0, g1 = s.G.tolist()  # floats: the arithmetic of G's own float64s
    nx, ny = s.nd_x, s.nd_y
    best = 0.0
    for a, b in zip(g0, g1):
        c = abs(nx * a + ny * b)
        if c > best:
            best = c
    return quantum_rad * best
