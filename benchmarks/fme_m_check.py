"""What `control/force_approximation.py` displays, measured in the 1 kHz loop (the README and docs/devices.md
describe it from this): per run, over the ticks with a desired force,

- region II: the displayed force is the boundary ray a next to Fd scaled to Fc = a |Fd|²/(a·Fd),
  i.e. |Fc| = |Fd|/cos γ, the projection of Fd on a (|Fd| cos γ) times 1/cos²γ: its median and
  largest factor;
- active (Fc = 0): how many of those ticks had an allowed ray a with a·Fd > 0, i.e. a non-zero
  nearest available force (the projection of Fd on the cone) that is not displayed;
- region I: how many ticks command a brake torque above the brake's limit (the split keeps to
  the limit where any exact split can: `control/torque_split.py`; on the others the loop clips
  each brake after the split, so the force displayed there is not Fd's direction).

    python -m benchmarks fme_m_check -- [--controller none,direct] [--seed 0]

It wraps `force_approximation.constrain` (the loop looks it up at the start of each run) and reads the
signed rays it leaves in its scratch lists; nothing in the package changes.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.control import force_approximation

SCENES = [
    name
    for device in ("five_bar", "five_bar_pter")
    for name in [f"{device}_plain_wall"]
    + [
        f"suite_{device}/{p.stem}"
        for p in sorted((resources.scenarios_dir() / f"suite_{device}").glob("*.toml"))
    ]
]


def measure(name: str, controller: str, seed: int) -> dict:
    scenario = ph.load_scenario(name).with_overrides({"seed": seed})
    limit = scenario.device.brake_max_torque_N_m
    factors: list[float] = []
    counts = {"ticks": 0, "I": 0, "I_over_limit": 0, "II": 0, "active": 0, "active_with_nearest": 0}
    original = force_approximation.constrain

    def wrapped(
        fdx, fdy, rx, ry, w, share, tqx, tqy, threshold, tau_out, ax, ay, enabled=None, tau_max=math.inf
    ):
        region, fcx, fcy = original(
            fdx, fdy, rx, ry, w, share, tqx, tqy, threshold, tau_out, ax, ay, enabled, tau_max=tau_max
        )
        if fdx != 0.0 or fdy != 0.0:
            counts["ticks"] += 1
            if region == force_approximation.REGION_I:
                counts["I"] += 1
                counts["I_over_limit"] += any(abs(t) > limit for t in tau_out)
            elif region == force_approximation.REGION_II:
                counts["II"] += 1
                f2 = fdx * fdx + fdy * fdy
                c2 = fcx * fcx + fcy * fcy
                along = fcx * fdx + fcy * fdy
                cos2 = along * along / (f2 * c2)
                factors.append(1.0 / cos2)
            elif region == force_approximation.REGION_ACTIVE:
                counts["active"] += 1
                counts["active_with_nearest"] += any(
                    (ax[i] != 0.0 or ay[i] != 0.0) and ax[i] * fdx + ay[i] * fdy > 0.0 for i in range(len(ax))
                )
        return region, fcx, fcy

    force_approximation.constrain = wrapped
    try:
        ph.run_scenario(scenario, controller=controller)
    finally:
        force_approximation.constrain = original
    f = np.asarray(factors)
    return {
        **counts,
        "factor_median": float(np.median(f)) if f.size else float("nan"),
        "factor_max": float(f.max()) if f.size else float("nan"),
        "factors": f,
    }


def random_inputs(C, samples: int = 20000, seed: int = 0) -> dict:
    """`force_approximation.approximate` on random poses (J), shaft rates, hand forces and desired forces:
    how many "active" results (Fc = 0) had an allowed ray with a·Fd > 0 (a non-zero nearest
    force), and the region-II factor 1/cos²γ."""
    rng = np.random.default_rng(seed)
    C = np.asarray(C, float)
    active = nearest = 0
    factors = []
    for _ in range(samples):
        J = rng.normal(size=(2, 2)) * 0.1
        if abs(np.linalg.det(J)) < 1e-3:
            continue
        fd = rng.normal(size=2)
        region, fc, _, signs = force_approximation.approximate(
            fd, J, C, rng.normal(size=len(C)), rng.normal(size=2), 0.05
        )
        if region == force_approximation.REGION_ACTIVE:
            active += 1
            rays = force_approximation.reference_forces(J, C) * signs[:, None]
            nearest += any(np.any(r) and r @ fd > 0.0 for r in rays)
        elif region == force_approximation.REGION_II:
            cos = fc @ fd / (np.linalg.norm(fc) * np.linalg.norm(fd))
            factors.append(1.0 / cos**2)
    f = np.asarray(factors)
    return {
        "active": active,
        "nearest": nearest,
        "median": float(np.median(f)),
        "p95": float(np.percentile(f, 95)),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controller", default="none", help="one or more, comma-separated")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    for controller in args.controller.split(","):
        report(controller, args.seed)
    for label, C in (
        ("two brakes, C = 4 I", 4 * np.eye(2)),
        ("P-TER", 4 * np.array([[1, 0], [0, 1], [1, -1], [1, 1]])),
    ):
        r = random_inputs(C)
        print(
            f"random inputs, {label}: active {r['active']}, of which {r['nearest']} with a non-zero "
            f"nearest force; region II factor 1/cos²γ median {r['median']:.2f}, p95 {r['p95']:.1f}"
        )


def report(controller: str, seed: int) -> None:
    print(
        f"passive_haptic {ph.__version__}: force_approximation in the loop, controller {controller}, seed {seed}"
    )
    print(
        f"{'scene':<40}{'ticks':>7}{'I':>7}{'I>limit':>9}{'II':>7}{'1/cos² med':>12}{'max':>8}"
        f"{'active':>8}{'active, nearest≠0':>19}"
    )
    every = []
    total = {"active": 0, "active_with_nearest": 0, "I": 0, "I_over_limit": 0}
    for name in SCENES:
        m = measure(name, controller, seed)
        every.append(m["factors"])
        for k in total:
            total[k] += m[k]
        print(
            f"{name:<40}{m['ticks']:>7}{m['I']:>7}{m['I_over_limit']:>9}{m['II']:>7}"
            f"{m['factor_median']:>12.3f}{m['factor_max']:>8.2f}{m['active']:>8}{m['active_with_nearest']:>19}",
            flush=True,
        )
    f = np.concatenate(every)
    print()
    print(
        f"all scenes: region II factor 1/cos²γ median {np.median(f):.3f}, p95 {np.percentile(f, 95):.2f}, "
        f"max {f.max():.2f} over {f.size} ticks; active ticks with a non-zero nearest force "
        f"{total['active_with_nearest']} of {total['active']}; region I ticks over a brake limit "
        f"{total['I_over_limit']} of {total['I']}"
    )
    print()


if __name__ == "__main__":
    main()
