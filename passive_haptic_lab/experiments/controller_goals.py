"""Issue 10 §3 goals: a pass table per controller over the plain-wall grid.

Grid: plain_wall_50hz and plain_wall_20hz; walls turned −8, −3, 0, +3, +8° (about the surface
point under the start, `reproduce.plain_wall_overrides`) and the other ends of
`reproduce.ROBUSTNESS_RANGE` (speed, depth, force); seeds 0–5; and the sensor variants
F/T noise 0.2 N and F/T bias ±0.05 N (x and y) on the nominal wall. Criteria per run, against
`none` on the same scenario, variant and seed:

    contact_count ≤ 2;  passivity_min_J ≥ 0;  brake 2 stick_fraction < 0.2;
    tangential_distance_m ≥ 0.9 × none's;  steady_penetration_m ≤ none's max_penetration_m;
    max_penetration_m ≤ 1.1 × none's + 0.1 mm.

    python -m passive_haptic_lab.experiments.controller_goals direct_impedance sdof band [--seeds 6]

(Its outputs name two probes, `brake_select` and `brake_hold`, since absorbed by `indirect_robust`
and deleted.) `--rotations -12,-5` adds wall angles beyond the default grid.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf

import passive_haptic as ph
from passive_haptic_lab.reproduction.context import plain_wall_overrides
from passive_haptic_lab.reproduction.criteria import ROBUSTNESS_RANGE

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
ROTATIONS_DEG = (-8.0, -3.0, 0.0, 3.0, 8.0)
CRITERIA = (
    "contacts<=2",
    "passive",
    "stick2<0.2",
    "distance>=0.9none",
    "steady<=none_max",
    "max<=1.1none+0.1mm",
)


def variants(base, rotations=ROTATIONS_DEG) -> list[tuple[str, dict]]:
    out = []
    for rot in rotations:
        out.append((f"rot {rot:+g}°", plain_wall_overrides(wall_rotation_deg=rot, base=base)))
    for key, ends in ROBUSTNESS_RANGE.items():
        if key == "wall_rotation_deg":
            continue
        for end in ends:
            out.append((f"{key} {end:g}", plain_wall_overrides(**{key: end}, base=base)))
    out.append(("ft noise 0.2 N", {"device.ft_noise_N": 0.2}))
    for b in (0.05, -0.05):
        out.append((f"ft bias {b:+g} N", {"device.ft_bias_N": [b, b]}))
    return out


def _metrics(job):
    scen, overrides, controller = job
    s = ph.load_scenario(f"scenarios/{scen}.toml").with_overrides(overrides)
    m = ph.run_scenario(s, controller=controller).metrics
    return {
        k: m[k]
        for k in (
            "contact_count",
            "passivity_min_J",
            "stick_fraction",
            "tangential_distance_m",
            "steady_penetration_m",
            "max_penetration_m",
            "mean_tangential_hand_force_N",
        )
    }


def margins(m: dict, ref: dict) -> dict:
    """Per criterion: the margin (≥ 0 passes) in the criterion's own unit."""
    return {
        "contacts<=2": 2 - m["contact_count"],
        "passive": m["passivity_min_J"],
        "stick2<0.2": 0.2 - m["stick_fraction"][1] - 1e-12,
        "distance>=0.9none": m["tangential_distance_m"] - 0.9 * ref["tangential_distance_m"],
        "steady<=none_max": ref["max_penetration_m"] - m["steady_penetration_m"],
        "max<=1.1none+0.1mm": 1.1 * ref["max_penetration_m"] + 1e-4 - m["max_penetration_m"],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("controllers", nargs="+")
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--rotations",
        default=",".join(f"{r:g}" for r in ROTATIONS_DEG),
        help="wall angles in degrees, comma-separated",
    )
    args = ap.parse_args()
    rotations = tuple(float(r) for r in args.rotations.split(","))
    cases = []
    for scen in SCENARIOS:
        base = ph.load_scenario(f"scenarios/{scen}.toml")
        for label, ov in variants(base, rotations):
            for seed in range(args.seeds):
                cases.append((scen, label, {**ov, "seed": seed}))
    kinds = ["none"] + [c for c in args.controllers if c != "none"]
    jobs = [(scen, ov, k) for scen, _, ov in cases for k in kinds]
    with cf.ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_metrics, jobs, chunksize=4))
    by = {(i, k): results[i * len(kinds) + j] for i in range(len(cases)) for j, k in enumerate(kinds)}
    print(
        f"{len(cases)} runs per controller ({len(SCENARIOS)} scenarios × "
        f"{len(cases) // len(SCENARIOS) // args.seeds} variants × {args.seeds} seeds)"
    )
    for k in kinds[1:]:
        print(f"\n== {k}")
        print(f"{'criterion':22s} {'pass':>9s}  worst margin  worst case")
        fails_by_variant: dict = {}
        all_m = [(i, margins(by[(i, k)], by[(i, "none")])) for i in range(len(cases))]
        for crit in CRITERIA:
            ok = sum(mg[crit] >= 0 for _, mg in all_m)
            i, mg = min(all_m, key=lambda t: t[1][crit])
            scen, label, ov = cases[i]
            unit = {"contacts<=2": "", "passive": " J", "stick2<0.2": ""}.get(crit, " mm")
            val = mg[crit] * (1e3 if unit == " mm" else 1)
            print(
                f"{crit:22s} {ok:4d}/{len(cases):<4d}  {val:+10.3g}{unit:3s} {scen} {label} seed {ov['seed']}"
            )
            for j, m2 in all_m:
                if m2[crit] < 0:
                    fails_by_variant.setdefault((cases[j][0], cases[j][1]), set()).add(crit)
        every = sum(all(v >= 0 for v in mg.values()) for _, mg in all_m)
        print(f"all criteria: {every}/{len(cases)}")
        ft = [by[(i, k)]["mean_tangential_hand_force_N"] for i in range(len(cases))]
        ft0 = [by[(i, "none")]["mean_tangential_hand_force_N"] for i in range(len(cases))]
        print(
            f"mean tangential hand force: {min(ft):.2f}…{max(ft):.2f} N "
            f"(none {min(ft0):.2f}…{max(ft0):.2f} N)"
        )
        for (scen, label), crits in sorted(fails_by_variant.items()):
            print(f"  fails: {scen} {label}: {', '.join(sorted(crits))}")


if __name__ == "__main__":
    main()
