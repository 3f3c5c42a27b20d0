"""The reverse-zone bound (`analysis.tilt_limit.hold_bound`) per wall angle, seed and timestep,
against the margin no control leaves (its max penetration minus its first contact's settled
depth), on the shipped instrument.

    python -m passive_haptic_lab.experiments.tilt_bound [--rotations -12,-8,-5,-3] [--seeds 0-5]

What it is: a quasi-static bound *given* no control's first contact (time, place, settled depth:
inputs taken from a `none` run) and the criteria of issue 10 (brake 2 stuck < 20 % of contact,
steady penetration ≤ no control's max). It is not a proof that no passive law meets those goals:
its verdict moves with the first contact it is given (seed, timestep), and its b·u term uses the
hand reference's speed relative to the handle where the scripted hand damps the handle's
absolute velocity. `excluded` means the bound's sinking exceeds the margin for that run only.
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_haptic as ph
from passive_haptic_lab.analysis import tilt_limit
from passive_haptic_lab.reproduction.context import plain_wall_overrides

SETTLE_TICKS = 100  # first contact settled: 0.1 s after its first tick


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = (int(x) for x in text.split("-"))
        return list(range(lo, hi + 1))
    return [int(x) for x in text.split(",")]


def bound_row(scenario) -> dict:
    """The bound and no control's margin for one scenario (runs `none` once)."""
    r = ph.run_scenario(scenario, controller="none")
    pen, t = r.recording["penetration_m"], r.recording["t_s"]
    c = int(np.argmax(pen > 0.0))
    k = min(c + SETTLE_TICKS, len(t) - 1)
    along = float(
        (r.recording["handle_pos_m"][k] - np.array(scenario.operator.start_m))
        @ np.array(scenario.operator.direction)
    )
    b = tilt_limit.hold_bound(scenario, float(t[c]), along, float(pen[k]))
    margin = float(r.metrics["max_penetration_m"] - pen[k])
    return {**b, "margin_m": margin, "excluded": bool(b["sink_min_m"] > margin)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rotations", default="-12,-8,-5,-3")
    ap.add_argument("--seeds", default="0-5")
    args = ap.parse_args()
    seeds = _seeds(args.seeds)
    print(
        f"passive_haptic {ph.__version__}: reverse-zone bound given no control's first contact, "
        f"seeds {args.seeds}, shipped timestep and half of it"
    )
    print("wall       dt      seed  s0 mm   c1    t* s  forced s  budget s  sink≥ mm  margin mm  verdict")
    summary = []
    for scen in ("plain_wall_50hz", "plain_wall_20hz"):
        base = ph.load_scenario(scen)
        for rot in (float(r) for r in args.rotations.split(",")):
            for scale, dt_label in ((1.0, "dt"), (0.5, "dt/2")):
                verdicts = []
                for seed in seeds:
                    s = base.with_overrides(
                        {
                            **plain_wall_overrides(wall_rotation_deg=rot, base=base),
                            "seed": seed,
                            "device.timestep_s": base.device.timestep_s * scale,
                        }
                    )
                    b = bound_row(s)
                    verdicts.append(b["excluded"])
                    print(
                        f"{scen[-4:]} {rot:+4.0f}°  {dt_label:<6} {seed:>4}  {b['s0_m'] * 1e3:5.1f} "
                        f"{b['c1_max']:5.3f} {b['t_star_s']:6.2f} {b['forced_s']:8.2f} {b['budget_s']:9.2f} "
                        f"{b['sink_min_m'] * 1e3:9.2f} {b['margin_m'] * 1e3:10.2f}  "
                        f"{'excluded' if b['excluded'] else 'not excluded'}",
                        flush=True,
                    )
                summary.append((f"{scen[-4:]} {rot:+.0f}° {dt_label}", sum(verdicts), len(verdicts)))
    print()
    print("excluded on (seeds):")
    for label, k, n in summary:
        print(f"  {label:<16} {k} of {n}")


if __name__ == "__main__":
    main()
