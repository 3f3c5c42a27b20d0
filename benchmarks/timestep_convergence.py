"""Timestep convergence: which physics timestep the shipped models use, and what it costs.

    python benchmarks/timestep_convergence.py [--timesteps-ms 1,0.5,0.25,0.125,0.0625]
                                              [--seeds 0-5] [--tolerance 0.02]

Two kinds of run, judged differently (SPEC §3: "halving it must not change the metrics beyond
stated tolerances"):

* single contact: the first contact's peak penetration on the paper's plain walls (50 and 20 Hz)
  under `none`, `direct` and `indirect_robust` (every law starts at α = 1, so the first contact
  is the brake lag and the VE hold, one event). A timestep is converged when halving it moves
  every peak by less than `--tolerance` (2 %).
* chattering runs: `none` on the plain walls turned −8°, where stick-slip events are discrete and
  one seed's peak moves by the tick a brake unsticks at. Their distribution over seeds is
  compared instead: entries into the wall and max penetration, median and range per timestep.

Prints the tables, the chosen timestep (the largest converged one) and its cost against the
next larger one (whole-run wall time, same run, medians). Nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "disabled")

import numpy as np  # noqa: E402

import passive_haptic as ph  # noqa: E402

SINGLE = (("plain_wall_50hz", "plain_wall_20hz"), ("none", "direct", "indirect_robust"))
CHATTER = (("plain_wall_m8_50hz", "plain_wall_m8_20hz"), ("none",))


def first_contact_peak_m(result) -> float:
    """The peak penetration of the run's first contact episode (0 if it never touches)."""
    pen = result.recording["penetration_m"]
    inside = pen > 0.0
    if not inside.any():
        return 0.0
    start = int(np.argmax(inside))
    out = ~inside[start:]
    end = start + int(np.argmax(out)) if out.any() else len(pen)
    return float(pen[start:end].max())


def run(name: str, kind: str, timestep_s: float, seed: int = 0):
    """One run of shipped scenario `name` under `kind` at a physics timestep."""
    scenario = ph.load_scenario(name).with_overrides({"device.timestep_s": timestep_s, "seed": seed})
    return ph.run_scenario(scenario, controller=kind)


def single_contact_table(timesteps_s: list[float]) -> dict:
    """{(scenario, controller): [peak at each timestep]} and each run's wall time."""
    peaks: dict = {}
    times: dict = {h: [] for h in timesteps_s}
    names, kinds = SINGLE
    for name in names:
        for kind in kinds:
            row = []
            for h in timesteps_s:
                started = time.perf_counter()
                row.append(first_contact_peak_m(run(name, kind, h)))
                times[h].append(time.perf_counter() - started)
            peaks[(name, kind)] = row
    return {"peaks": peaks, "times": times}


def chatter_distribution(name: str, kind: str, timestep_s: float, seeds: list[int]) -> dict:
    """Entries and max penetration over seeds at one timestep."""
    entries, depth = [], []
    for seed in seeds:
        m = run(name, kind, timestep_s, seed).metrics
        entries.append(int(m["contact_count"]))
        depth.append(float(m["max_penetration_m"]))
    return {"entries": entries, "max_penetration_m": depth}


def chosen_timestep(timesteps_s: list[float], peaks: dict, tolerance: float) -> float | None:
    """The largest timestep whose halving moves every single-contact peak by < tolerance."""
    ordered = sorted(timesteps_s, reverse=True)
    for coarse, fine in zip(ordered, ordered[1:]):
        if not np.isclose(fine, coarse / 2):
            continue
        i, j = timesteps_s.index(coarse), timesteps_s.index(fine)
        worst = max(abs(row[i] - row[j]) / row[j] for row in peaks.values() if row[j] > 0)
        if worst < tolerance:
            return coarse
    return None


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps-ms", default="1,0.5,0.25,0.125,0.0625")
    parser.add_argument("--seeds", default="0-5")
    parser.add_argument("--tolerance", type=float, default=0.02)
    args = parser.parse_args(argv)
    timesteps = [float(v) * 1e-3 for v in args.timesteps_ms.split(",")]
    seeds = _seeds(args.seeds)

    print(f"passive_haptic {ph.__version__}: timestep convergence (brake friction row: hard)\n")
    table = single_contact_table(timesteps)
    head = "".join(f"{h * 1e3:>10.4g}ms" for h in timesteps)
    print(f"single contact: first-contact peak, mm (change on halving the step){head}")
    for (name, kind), row in table["peaks"].items():
        cells = "".join(f"{p * 1e3:>12.4f}" for p in row)
        print(f"  {name:>18s} {kind:<16s}{' ' * 29}{cells}")
        changes = [f"{abs(a - b) / b * 100:>11.2f}%" for a, b in zip(row, row[1:])]
        print(f"  {'':>18s} {'halving':<16s}{' ' * 29}{''.join(changes)}")
    medians = {h: statistics.median(v) for h, v in table["times"].items()}
    print("  median wall time per run, s" + " " * 44 + "".join(f"{medians[h]:>12.3f}" for h in timesteps))

    print("\nchattering runs: distribution over seeds " + ", ".join(map(str, seeds)))
    names, kinds = CHATTER
    for name in names:
        for kind in kinds:
            for h in timesteps:
                dist = chatter_distribution(name, kind, h, seeds)
                depth = np.array(dist["max_penetration_m"]) * 1e3
                entries = dist["entries"]
                print(
                    f"  {name:>18s} {kind:<6s} {h * 1e3:>7.4g} ms: entries median {statistics.median(entries):5.1f} "
                    f"[{min(entries)}, {max(entries)}]; max penetration median {np.median(depth):.3f} mm "
                    f"[{depth.min():.3f}, {depth.max():.3f}]"
                )

    chosen = chosen_timestep(timesteps, table["peaks"], args.tolerance)
    if chosen is None:
        print(f"\nno timestep in the list is converged to {args.tolerance:.0%}")
        return 1
    i = timesteps.index(chosen)
    cost = ""
    if i > 0:
        cost = f"; a run costs {medians[chosen] / medians[timesteps[i - 1]]:.2f}x the run at {timesteps[i - 1] * 1e3:g} ms"
    print(
        f"\nchosen timestep: {chosen * 1e3:g} ms (halving it moves every single-contact peak < {args.tolerance:.0%}){cost}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
