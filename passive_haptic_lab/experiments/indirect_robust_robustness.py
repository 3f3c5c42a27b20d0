"""Robustness of `indirect_robust` on a grid fixed before tuning, with a held-out part.

The grid (written down before the law was revised, issue 10 §3 criteria):

    wall rotation  −12, −8, −5, −3, 0, +3, +5, +8, +12°  (about the surface point under the start)
    update rate    50 Hz (plain_wall_50hz), 20 Hz (plain_wall_20hz)
    speed          0.02, 0.03, 0.05 m/s   (run long enough for the same path length)
    max_force      2, 3, 4 N
    seeds          0–5
    = 9 × 2 × 3 × 3 × 6 = 972 runs per controller.

Tuning part (the only part looked at while revising the law): rotations −12, −8, −5, 0, +5,
+12; speed × force on the cross through the nominal point, (0.03, 3), (0.02, 3), (0.05, 3),
(0.03, 2), (0.03, 4); seeds 0–2: 6 × 2 × 5 × 3 = 180 runs. Held out: the other 792 (every run at
−3, +3, +8°; the off-cross speed × force pairs; seeds 3–5).

Criteria per run against `none` on the same scenario, variant and seed (controller_goals.py):
contacts ≤ 2; passivity_min_J ≥ 0; brake-2 stick fraction < 0.2; no jam (distance ≥ 0.9 ×
none's); steady depth ≤ none's max; max depth ≤ 1.1 × none's + 0.1 mm.

    python -m passive_haptic_lab.experiments.indirect_robust_robustness --label after \
        [--part tune|heldout|all] [--cache benchmarks/indirect_robust_robustness.json]

`--set key=value` runs a variant with [controller] overrides. `--label` names the law's version in the cache (results of `none` and of earlier labels are
reused, so "before" is measured once, from the law as it was, and compared with "after").
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import itertools
import json
import math
import os

from passive_haptic_lab.experiments import controller_goals as goals
import passive_haptic as ph
from passive_haptic_lab.reproduction.context import plain_wall_overrides

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")
ROTATIONS_DEG = (-12.0, -8.0, -5.0, -3.0, 0.0, 3.0, 5.0, 8.0, 12.0)
SPEEDS = (0.02, 0.03, 0.05)
FORCES = (2.0, 3.0, 4.0)
SEEDS = range(6)
TUNE_ROTATIONS = (-12.0, -8.0, -5.0, 0.0, 5.0, 12.0)
TUNE_CROSS = ((0.03, 3.0), (0.02, 3.0), (0.05, 3.0), (0.03, 2.0), (0.03, 4.0))
TUNE_SEEDS = (0, 1, 2)


def cases() -> list[tuple[str, float, float, float, int, bool]]:
    """(scenario, rotation, speed, force, seed, in_tuning_part) for the whole grid."""
    out = []
    for scen, rot, v, f, seed in itertools.product(SCENARIOS, ROTATIONS_DEG, SPEEDS, FORCES, SEEDS):
        tune = rot in TUNE_ROTATIONS and (v, f) in TUNE_CROSS and seed in TUNE_SEEDS
        out.append((scen, rot, v, f, seed, tune))
    return out


def key(case) -> str:
    scen, rot, v, f, seed, _ = case
    return f"{scen}|{rot:+g}|{v:g}|{f:g}|{seed}"


def overrides(case) -> dict:
    scen, rot, v, f, seed, _ = case
    base = ph.load_scenario(f"scenarios/{scen}.toml")
    ov = plain_wall_overrides(speed_m_per_s=v, max_force_N=f, wall_rotation_deg=rot, base=base)
    ov["seed"] = seed
    return ov


def _run(job):
    case, controller, extra = job
    try:
        return goals._metrics((case[0], {**overrides(case), **extra}, controller))
    except ph.SimulationError as exc:  # counted as failing every criterion, and listed
        return {"error": str(exc)}


def _margins(m: dict, ref: dict) -> dict:
    if "error" in m:
        return {c: -math.inf for c in goals.CRITERIA}
    return goals.margins(m, ref)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--label", required=True, help="name of this version of indirect_robust")
    ap.add_argument("--part", choices=("tune", "heldout", "all"), default="tune")
    ap.add_argument("--cache", default="/tmp/indirect_robust_robustness.json")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--compare", default="", help="earlier label to print beside this one")
    ap.add_argument("--fails", action="store_true", help="list failing cases")
    ap.add_argument("--set", action="append", default=[], help="controller key=value (a variant)")
    args = ap.parse_args()
    cache = json.load(open(args.cache)) if os.path.exists(args.cache) else {}
    sel = [c for c in cases() if args.part == "all" or c[5] == (args.part == "tune")]
    extra = {}
    for kv in args.set:
        k, v = kv.split("=", 1)
        extra[f"controller.{k}"] = json.loads(v)
    jobs = []
    for c in sel:
        if key(c) not in cache.get("none", {}):
            jobs.append((c, "none", {}))
        if key(c) not in cache.get(args.label, {}):
            jobs.append((c, "indirect_robust", extra))
    if jobs:
        with cf.ProcessPoolExecutor(args.workers) as pool:
            results = list(pool.map(_run, jobs, chunksize=4))
        for (c, k, _), m in zip(jobs, results, strict=True):
            cache.setdefault("none" if k == "none" else args.label, {})[key(c)] = m
        with open(args.cache + ".tmp", "w") as fh:
            json.dump(cache, fh)
        os.replace(args.cache + ".tmp", args.cache)
    labels = [lab for lab in (args.compare, args.label) if lab]
    print(f"part {args.part}: {len(sel)} runs per law")
    for lab in labels:
        rows = [(c, _margins(cache[lab][key(c)], cache["none"][key(c)])) for c in sel]
        print(f"\n== indirect_robust [{lab}]")
        print(f"{'criterion':22s} {'pass':>9s}  worst margin  worst case")
        for crit in goals.CRITERIA:
            ok = sum(mg[crit] >= 0 for _, mg in rows)
            c, mg = min(rows, key=lambda t: t[1][crit])
            unit = {"contacts<=2": "", "passive": " J", "stick2<0.2": ""}.get(crit, " mm")
            val = mg[crit] * (1e3 if unit == " mm" else 1)
            print(f"{crit:22s} {ok:4d}/{len(rows):<4d}  {val:+10.3g}{unit:3s} {key(c)}")
        for c in sel:
            if "error" in cache[lab][key(c)]:
                print(f"  simulation error: {key(c)}: {cache[lab][key(c)]['error'][:120]}")
        every = sum(all(v >= 0 for v in mg.values()) for _, mg in rows)
        print(f"all criteria: {every}/{len(rows)}")
        if args.fails:
            by_rot: dict = {}
            for c, mg in rows:
                bad = [k for k, v in mg.items() if v < 0]
                for b in bad:
                    by_rot.setdefault((c[0], c[1]), {}).setdefault(b, 0)
                    by_rot[(c[0], c[1])][b] += 1
            for (scen, rot), d in sorted(by_rot.items()):
                print(f"  fails {scen} {rot:+g}°: " + ", ".join(f"{k} {n}" for k, n in sorted(d.items())))


if __name__ == "__main__":
    main()
