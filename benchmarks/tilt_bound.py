"""The reverse-zone bound (`analysis.tilt_limit.hold_bound`) per wall angle, against the margin
no control leaves (its max penetration minus its first contact's settled depth, seed 0).

    PYTHONPATH=$PWD python benchmarks/tilt_bound.py [--rotations -12,-8,-5,-3]
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_haptic as ph
from passive_haptic.analysis import tilt_limit
from passive_haptic.studies.reproduction.context import plain_wall_overrides

SETTLE_TICKS = 100  # first contact settled: 0.1 s after its first tick


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rotations", default="-12,-8,-5,-3")
    args = ap.parse_args()
    print("wall            s0 mm   c1    t* s  forced s  budget s  sink≥ mm  none margin mm")
    for scen in ("plain_wall_50hz", "plain_wall_20hz"):
        base = ph.load_scenario(scen)
        for rot in (float(r) for r in args.rotations.split(",")):
            s = base.with_overrides(plain_wall_overrides(wall_rotation_deg=rot, base=base))
            r = ph.run_scenario(s, controller="none")
            pen, t = r.recording["penetration_m"], r.recording["t_s"]
            c = int(np.argmax(pen > 0.0))
            k = c + SETTLE_TICKS
            along = float(
                (r.recording["handle_pos_m"][k] - np.array(s.operator.start_m))
                @ np.array(s.operator.direction)
            )
            b = tilt_limit.hold_bound(s, float(t[c]), along, float(pen[k]))
            margin = r.metrics["max_penetration_m"] - pen[k]
            print(
                f"{scen[-4:]} {rot:+5.0f}°  {b['s0_m'] * 1e3:7.1f} {b['c1_max']:5.3f} "
                f"{b['t_star_s']:6.2f} {b['forced_s']:8.2f} {b['budget_s']:9.2f} "
                f"{b['sink_min_m'] * 1e3:9.2f} {margin * 1e3:14.2f}"
            )


if __name__ == "__main__":
    main()
