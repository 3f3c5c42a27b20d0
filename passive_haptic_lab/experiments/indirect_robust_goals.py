"""Issue 10 §3 goals for `indirect_robust`, over the whole grid, with a pass table.

Grid: scenarios plain_wall_50hz and plain_wall_20hz; walls turned −8, −3, 0, +3, +8° and the
speed / depth / force ends of `reproduce.ROBUSTNESS_RANGE` (`reproduce.plain_wall_overrides`);
seeds 0–5; noise conditions (velocity noise rad/s, F/T noise N) from NOISE. Every run of
`indirect_robust` is judged against `none` on the same scenario, variant, noise and seed:

    contact_count ≤ 2;  passivity_min_J ≥ 0;  stick_fraction[brake 2] < 0.2;
    tangential_distance_m ≥ 0.9 × none's;  steady_penetration_m ≤ none's max_penetration_m;
    max_penetration_m ≤ 1.1 × none's max_penetration_m + 0.1 mm.

Usage: `python -m passive_haptic_lab.experiments.indirect_robust_goals [--workers 2] [--json OUT]
[--controller indirect_robust] [--quick]` (--quick: seed 0 only). Prints one row per
(scenario, variant, noise) with the worst seed per criterion, then the worst case per criterion.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
from concurrent.futures import ProcessPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
ROTATIONS_DEG = (-8.0, -3.0, 0.0, 3.0, 8.0)
SEEDS = tuple(range(6))
# (velocity noise rad/s, F/T noise N): none, the shipped default F/T, the worst of both, and
# velocity noise alone with a clean F/T sensor.
NOISE = ((0.0, 0.05), (0.0, 0.2), (0.3, 0.0), (0.3, 0.2))
CRITERIA = ("contacts", "passivity", "stick2", "travel", "steady", "max_pen")


def variants(base):
    from passive_haptic_lab.reproduction import context as rp, criteria

    out = []
    for rot in ROTATIONS_DEG:
        label = f"wall {rot:+g}°"
        out.append((label, rp.plain_wall_overrides(wall_rotation_deg=rot, base=base) if rot else {}))
    for key in ("speed_m_per_s", "depth_m", "max_force_N"):
        for end in criteria.ROBUSTNESS_RANGE[key]:
            out.append((f"{key}={end:g}", rp.plain_wall_overrides(**{key: end}, base=base)))
    return out


def _metrics(m):
    return {
        "contact_count": m["contact_count"],
        "passivity_min_J": m["passivity_min_J"],
        "stick2": m["stick_fraction"][1],
        "travel_m": m["tangential_distance_m"],
        "steady_m": m["steady_penetration_m"],
        "max_m": m["max_penetration_m"],
        "fh_t_N": m["mean_tangential_hand_force_N"],
    }


def run_one(job):
    import passive_haptic as ph

    scenario_name, overrides, controller = job
    s = ph.load_scenario(ROOT / "scenarios" / f"{scenario_name}.toml").with_overrides(overrides)
    ours = ph.run_scenario(s, controller=controller).metrics
    none = ph.run_scenario(s, controller="none").metrics
    return _metrics(ours), _metrics(none)


def judge(ours, none) -> dict:
    """Per criterion: (passed, margin) with margin > 0 meaning inside the bound."""
    bound_max = 1.1 * none["max_m"] + 1e-4
    return {
        "contacts": (ours["contact_count"] <= 2, 2 - ours["contact_count"]),
        "passivity": (ours["passivity_min_J"] >= 0.0, ours["passivity_min_J"]),
        "stick2": (ours["stick2"] < 0.2, 0.2 - ours["stick2"]),
        "travel": (ours["travel_m"] >= 0.9 * none["travel_m"], ours["travel_m"] - 0.9 * none["travel_m"]),
        "steady": (ours["steady_m"] <= none["max_m"], none["max_m"] - ours["steady_m"]),
        "max_pen": (ours["max_m"] <= bound_max, bound_max - ours["max_m"]),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", type=pathlib.Path)
    ap.add_argument("--controller", default="indirect_robust")
    ap.add_argument("--quick", action="store_true", help="seed 0 only")
    args = ap.parse_args(argv)

    import passive_haptic as ph

    seeds = (0,) if args.quick else SEEDS
    cells, jobs = [], []
    for name in SCENARIOS:
        base = ph.load_scenario(ROOT / "scenarios" / f"{name}.toml")
        for label, over in variants(base):
            for vel, ft in NOISE:
                cells.append((name, label, vel, ft))
                for seed in seeds:
                    jobs.append(
                        (
                            name,
                            {
                                **over,
                                "seed": seed,
                                "device.velocity_noise_rad_per_s": vel,
                                "device.ft_noise_N": ft,
                            },
                            args.controller,
                        )
                    )
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(run_one, jobs, chunksize=4))

    worst = {c: None for c in CRITERIA}
    records, i = [], 0
    print(
        f"{args.controller} vs none, seeds {seeds[0]}–{seeds[-1]}; a cell shows failures/runs "
        "and the worst margin (> 0 inside the bound)"
    )
    header = f"{'scenario':16} {'variant':22} {'vel,ft':10} " + " ".join(f"{c:>16}" for c in CRITERIA)
    print(header)
    for cell in cells:
        verdicts = []
        for _ in seeds:
            ours, none = results[i]
            job = jobs[i]
            i += 1
            v = judge(ours, none)
            verdicts.append(v)
            records.append(
                {
                    "scenario": cell[0],
                    "variant": cell[1],
                    "velocity_noise": cell[2],
                    "ft_noise": cell[3],
                    "seed": job[1]["seed"],
                    "ours": ours,
                    "none": none,
                    "pass": {c: bool(v[c][0]) for c in CRITERIA},
                }
            )
            for c in CRITERIA:
                if worst[c] is None or v[c][1] < worst[c][0]:
                    worst[c] = (v[c][1], cell, job[1]["seed"], ours, none)
        parts = []
        for c in CRITERIA:
            fails = sum(not v[c][0] for v in verdicts)
            margin = min(v[c][1] for v in verdicts)
            parts.append(f"{fails}/{len(verdicts)} {_fmt(c, margin):>9}")
        print(
            f"{cell[0]:16} {cell[1]:22} {cell[2]:g},{cell[3]:g}".ljust(50)
            + " ".join(f"{p:>16}" for p in parts)
        )
    print("\nworst case per criterion (margin > 0: inside the bound):")
    total_fail = 0
    for c in CRITERIA:
        margin, cell, seed, ours, none = worst[c]
        n_fail = sum(not r["pass"][c] for r in records)
        total_fail += n_fail
        print(
            f"  {c:10} worst margin {_fmt(c, margin):>10}  at {cell[0]}, {cell[1]}, vel {cell[2]:g} "
            f"rad/s, ft {cell[3]:g} N, seed {seed}; failing runs {n_fail}/{len(records)}"
        )
    all_pass = sum(all(r["pass"].values()) for r in records)
    print(f"\nruns passing every criterion: {all_pass}/{len(records)}")
    if args.json:
        args.json.write_text(json.dumps(records, indent=1))
    return 0


def _fmt(criterion, margin):
    if criterion in ("travel", "steady", "max_pen"):
        return f"{margin * 1e3:+.3f}mm"
    if criterion == "contacts":
        return f"{margin:+d}"
    if criterion == "passivity":
        return f"{margin:+.2g}J"
    return f"{margin:+.3f}"


if __name__ == "__main__":
    raise SystemExit(main())
