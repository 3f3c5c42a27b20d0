"""Every shipped scenario × built-in law, every metric: dump them, or compare two dumps.

    python benchmarks/metrics_dump.py --out after.json
    python benchmarks/metrics_dump.py --compare before.json after.json

How a rewrite of the tick is checked against the code before it (issue 17: "every shipped
scenario's metrics are unchanged by the rewrite, or the difference is explained"): dump at the
old commit (a clone checked out there), dump at the new one, compare. The comparison prints how
many cases are identical to the last bit, per device and law how many differ, and every case
whose contact count or max penetration moves by more than 1 µm.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import subprocess

os.environ.setdefault("MUJOCO_GL", "disabled")

import passive_haptic as ph  # noqa: E402
from passive_haptic import resources  # noqa: E402
from passive_haptic.control.controllers import BUILTIN  # noqa: E402


def dump() -> dict:
    out: dict = {}
    for name, path in sorted(resources.shipped_scenarios().items()):
        scenario = ph.load_scenario(path)
        for kind in BUILTIN:
            try:
                m = ph.run_scenario(scenario, controller=kind).metrics
            except ph.SimulationError as err:
                out[f"{name}|{kind}"] = str(err)
                continue
            out[f"{name}|{kind}"] = {k: v for k, v in m.items() if k != "wall_time_s"}
    return out


def _difference(a, b) -> float:
    if isinstance(a, list):
        return max(abs(x - y) for x, y in zip(a, b))
    if a is None or b is None or isinstance(a, bool):
        return 0.0 if a == b else 1.0
    if math.isnan(a) and math.isnan(b):
        return 0.0
    return abs(a - b)


def compare(before: dict, after: dict) -> None:
    same, differ, moved = 0, collections.Counter(), []
    before = {k: v for k, v in before.items() if not k.startswith("_")}
    for key, ma in before.items():
        mb = after.get(key)
        if isinstance(ma, str) or isinstance(mb, str) or mb is None:
            print(f"  {key}: {ma if isinstance(ma, str) else ''} → {mb if isinstance(mb, str) else mb}")
            continue
        common = set(ma) & set(mb)
        if max(_difference(ma[n], mb[n]) for n in common) == 0.0:
            same += 1
            continue
        device = "five_bar_pter" if "pter" in key else "five_bar" if "five_bar" in key else "arm"
        differ[(device, key.split("|")[1])] += 1
        if (
            ma["contact_count"] != mb["contact_count"]
            or abs(ma["max_penetration_m"] - mb["max_penetration_m"]) > 1e-6
        ):
            moved.append(
                f"  {key}: contacts {ma['contact_count']} → {mb['contact_count']}, max penetration "
                f"{ma['max_penetration_m'] * 1e3:.4f} → {mb['max_penetration_m'] * 1e3:.4f} mm"
            )
    print(f"identical to the last bit (common metrics): {same} of {len(before)}")
    for (device, kind), n in sorted(differ.items()):
        print(f"  differ: {device:14s} {kind:18s} {n}")
    print(f"contacts or max penetration moved by more than 1 µm: {len(moved)}")
    print("\n".join(moved))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out")
    parser.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    args = parser.parse_args()
    if args.compare:
        before, after = (json.load(open(p, encoding="utf-8")) for p in args.compare)
        compare(before, after)
        return 0
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    data = {"_commit": commit, **dump()}
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(data, f, default=float)
    print(f"{len(data) - 1} cases at {commit or 'no commit'}: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
