"""`direct_impedance` before → after the energy tank, on a grid fixed before tuning (issue 10 §3).

Grid (defined before any tuning; plain_wall_50hz and plain_wall_20hz, seeds 0–5):

    walls turned −12, −8, −4, 0, +4, +8, +12° (about the surface point under the start);
    operator speed 0.02, 0.03, 0.05 m/s; hand reference depth 3 and 8 mm; max hand force 2, 4 N;
    F/T noise 0.2 N (the scenarios' own 0.05 N is the nominal run, "rot +0°");
    constant F/T bias +0.05 and −0.05 N (x and y, on top of the 0.05 N noise).

Parts: *tune* = seeds 0–3 of every variant except the ±12° walls; *held-out* = seeds 4–5 of every
variant and the ±12° walls on all seeds (looked at only at the end). Criteria and margins per run
are `controller_goals.margins` (issue 10 §3, against `none` on the same scenario, variant, seed).

Configurations: `before` = the law as it was (b = 20 N·s/m, no tank), `b60_no_tank` = today's
damping without the tank (the damping's share of the change), `after` = the shipped defaults; `--config NAME:key=value,key=value` adds one ([controller] keys).

    python -m passive_haptic_lab.experiments.direct_impedance_robustness --part all \
        > passive_haptic_lab/experiments/direct_impedance_robustness.txt
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf

from passive_haptic_lab.experiments.controller_goals import CRITERIA, margins

import passive_haptic as ph
from passive_haptic_lab.reproduction.context import plain_wall_overrides

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
ROTATIONS_DEG = (-12.0, -8.0, -4.0, 0.0, 4.0, 8.0, 12.0)
HELD_OUT_ROTATIONS_DEG = (-12.0, 12.0)
HELD_OUT_SEEDS = (4, 5)
SEEDS = range(6)
CONFIGS = {
    "before": {"controller.impedance_energy_tank": False, "controller.normal_damping_N_s_per_m": 20.0},
    "b60_no_tank": {"controller.impedance_energy_tank": False},
    "after": {},
}
KEYS = (
    "contact_count",
    "passivity_min_J",
    "stick_fraction",
    "tangential_distance_m",
    "steady_penetration_m",
    "max_penetration_m",
    "mean_tangential_hand_force_N",
)


def variants(base) -> list[tuple[str, dict, bool]]:
    """(label, overrides, held_out_for_all_seeds) for one base scenario."""
    out = [
        (f"rot {r:+g}°", plain_wall_overrides(wall_rotation_deg=r, base=base), r in HELD_OUT_ROTATIONS_DEG)
        for r in ROTATIONS_DEG
    ]
    for key, ends in (
        ("speed_m_per_s", (0.02, 0.03, 0.05)),
        ("depth_m", (0.003, 0.008)),
        ("max_force_N", (2.0, 4.0)),
    ):
        out += [(f"{key} {e:g}", plain_wall_overrides(**{key: e}, base=base), False) for e in ends]
    out.append(("ft noise 0.2 N", {"device.ft_noise_N": 0.2}, False))
    out += [(f"ft bias {b:+g} N", {"device.ft_bias_N": [b, b]}, False) for b in (0.05, -0.05)]
    return out


def _metrics(job):
    scen, overrides, controller = job
    s = ph.load_scenario(f"scenarios/{scen}.toml").with_overrides(overrides)
    m = ph.run_scenario(s, controller=controller).metrics
    return {k: m[k] for k in KEYS}


def _value(text: str):
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _parse_config(text: str) -> tuple[str, dict]:
    name, _, body = text.partition(":")
    ov = {}
    for item in filter(None, body.split(",")):
        k, _, v = item.partition("=")
        ov[f"controller.{k}"] = _value(v)
    return name, ov


def report(cases, by, config, part_name, idx) -> None:
    print(f"\n== {config} ({part_name}: {len(idx)} runs)")
    print(f"{'criterion':22s} {'pass':>9s}  worst margin  worst case")
    all_m = [(i, margins(by[(i, config)], by[(i, "none")])) for i in idx]
    fails: dict = {}
    for crit in CRITERIA:
        ok = sum(mg[crit] >= 0 for _, mg in all_m)
        i, mg = min(all_m, key=lambda t: t[1][crit])
        scen, label, ov, _ = cases[i]
        unit = {"contacts<=2": "", "passive": " J", "stick2<0.2": ""}.get(crit, " mm")
        val = mg[crit] * (1e3 if unit == " mm" else 1)
        print(f"{crit:22s} {ok:4d}/{len(idx):<4d}  {val:+10.3g}{unit:3s} {scen} {label} seed {ov['seed']}")
        for j, m2 in all_m:
            if m2[crit] < 0:
                fails.setdefault((cases[j][0], cases[j][1]), set()).add(crit)
    every = sum(all(v >= 0 for v in mg.values()) for _, mg in all_m)
    print(f"all criteria: {every}/{len(idx)}")
    ft = [by[(i, config)]["mean_tangential_hand_force_N"] for i in idx]
    ft0 = [by[(i, "none")]["mean_tangential_hand_force_N"] for i in idx]
    stuck = sorted(by[(i, config)]["stick_fraction"][1] for i in idx)
    print(
        f"mean tangential hand force {min(ft):.2f}…{max(ft):.2f} N (none {min(ft0):.2f}…{max(ft0):.2f} N); "
        f"brake 2 stuck median {stuck[len(stuck) // 2]:.3f}, max {stuck[-1]:.3f}"
    )
    for (scen, label), crits in sorted(fails.items()):
        print(f"  fails: {scen} {label}: {', '.join(sorted(crits))}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--part", choices=("tune", "heldout", "all"), default="tune")
    ap.add_argument("--config", action="append", default=[], help="NAME:key=value,...")
    ap.add_argument("--only", default="", help="comma-separated configurations to run (default all)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    configs = dict(CONFIGS)
    if args.only:
        configs = {k: configs[k] for k in args.only.split(",")}
    configs.update(_parse_config(c) for c in args.config)
    cases = []
    for scen in SCENARIOS:
        base = ph.load_scenario(f"scenarios/{scen}.toml")
        for label, ov, held_rot in variants(base):
            for seed in SEEDS:
                held = held_rot or seed in HELD_OUT_SEEDS
                if args.part == "all" or (args.part == "heldout") == held:
                    cases.append((scen, label, {**ov, "seed": seed}, held))
    jobs = [(scen, ov, "none") for scen, _, ov, _ in cases]
    for cov in configs.values():
        jobs += [(scen, {**ov, **cov}, "direct_impedance") for scen, _, ov, _ in cases]
    with cf.ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_metrics, jobs, chunksize=4))
    n = len(cases)
    by = {(i, "none"): results[i] for i in range(n)}
    for j, name in enumerate(configs, start=1):
        by.update({(i, name): results[j * n + i] for i in range(n)})
    print(f"part {args.part}: {n} runs per configuration; configurations {configs}")
    for name in configs:
        report(cases, by, name, args.part, list(range(n)))
        if args.part == "all":
            for pname, held in (("tune", False), ("held-out", True)):
                report(cases, by, name, pname, [i for i in range(n) if cases[i][3] == held])


if __name__ == "__main__":
    main()
