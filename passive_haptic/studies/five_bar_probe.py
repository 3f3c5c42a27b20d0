"""Redundancy probe: the approximation angle along the plain wall on the five-bar, 2 vs 4 brakes.

Static: at sampled handle poses on the wall y = 0.225 m, x from 0.055 to 0.175 m (the plain-wall
run's path), the handle slides +x at the operator's 0.03 m/s (shaft rates θ̇B = C J⁻¹ v), the
hand presses into the wall (+y, 3 N) and along the motion, and the desired force is the wall's
normal force Fd = (0, −1) N. γ is the angle between Fd and the region-II force of
`passive_haptic.control.force_approximation.approximate` (0 in region I, nan when active).

Run: `PYTHONPATH=$PWD python -m passive_haptic.studies.five_bar_probe`.
"""

from __future__ import annotations

import pathlib
import time

import mujoco
import numpy as np

from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r

from passive_haptic.device.five_bar import FiveBarGeometry

MODELS = pathlib.Path(__file__).resolve().parents[2] / "models" / "five_bar"


def probe(scene: str, xs, y_m=0.225, speed_m_per_s=0.03, threshold=0.01, hand_N=(1.0, 3.0), fd_N=(0.0, -1.0)):
    """Rows (x, region, γ°, brakes used) along the wall for one scene."""
    model = mujoco.MjModel.from_xml_path(str(MODELS / scene))
    geo = FiveBarGeometry.from_model(model)
    rows = []
    for x in xs:
        q = geo.inverse((x, y_m))
        J = geo.jacobian(q)
        w = geo.coupling @ np.linalg.solve(J, np.array([speed_m_per_s, 0.0]))
        region, fc, tau, _ = force_approximation.approximate(
            np.array(fd_N), J, geo.coupling, w, np.array(hand_N), threshold
        )
        gamma = (
            float(force_approximation.approximation_angle_deg(fd_N, fc)) if region in (1, 2) else float("nan")
        )
        rows.append((x, region, gamma, tuple(int(i) + 1 for i in np.flatnonzero(tau))))
    return rows


def time_fast_path(m_brakes: int, n=20000) -> float:
    """µs per `constrain_m` call on random inputs."""
    rng = np.random.default_rng(0)
    C = 4.0 * np.array([[1.0, 0.0], [0.0, 1.0], [1.0, -1.0], [1.0, 1.0]])[:m_brakes]
    J = arm_2r.jacobian((0.9, -1.1), 0.23, 0.16)
    R = force_approximation.reference_forces(J, C)
    rx, ry = list(R[:, 0]), list(R[:, 1])
    share = [tuple(p) for p in force_approximation.share_matrix(C)]
    cases = [
        (float(a), float(b), [float(v) for v in rng.normal(size=m_brakes) * 0.3], float(c), float(d))
        for a, b, c, d in rng.normal(size=(n, 4))
    ]
    tau, ax, ay = [0.0] * m_brakes, [0.0] * m_brakes, [0.0] * m_brakes
    start = time.perf_counter()
    for fdx, fdy, w, tqx, tqy in cases:
        force_approximation.constrain(fdx, fdy, rx, ry, w, share, tqx, tqy, 0.1, tau, ax, ay)
    return (time.perf_counter() - start) / n * 1e6


def main():
    xs = np.round(np.arange(0.055, 0.1751, 0.01), 3)
    for scene in ("scene.xml", "scene_pter.xml"):
        rows = probe(scene, xs)
        g = np.array([r[2] for r in rows])
        print(f"{scene}: γ along the wall (x m: region, γ°, brakes used)")
        for x, region, gamma, used in rows:
            print(f"  {x:.3f}: {force_approximation.REGION_NAMES[region]:>6} {gamma:6.1f}  {used}")
        print(
            f"  γ min {np.nanmin(g):.1f}°, max {np.nanmax(g):.1f}°, mean {np.nanmean(g):.1f}°; "
            f"active at {int(np.isnan(g).sum())} of {len(g)} poses"
        )
    for m_brakes in (2, 4):
        print(f"constrain_m, m = {m_brakes}: {time_fast_path(m_brakes):.2f} µs per call")
    J = arm_2r.jacobian((0.9, -1.1), 0.23, 0.16)
    G = J @ np.linalg.inv(np.array([[4.0, 0.0], [4.0, 4.0]]))
    g = G.ravel().tolist()
    n, rng = 20000, np.random.default_rng(0)
    cases = rng.normal(size=(n, 6)).tolist()
    start = time.perf_counter()
    for a, b, c, d, e, f in cases:
        force_approximation.constrain_two(a, b, g[0], g[1], g[2], g[3], 0.3 * c, 0.3 * d, e, f, 0.1)
    print(
        f"today's force_approximation.constrain_two (m = 2): {(time.perf_counter() - start) / n * 1e6:.2f} µs per call"
    )


if __name__ == "__main__":
    main()
