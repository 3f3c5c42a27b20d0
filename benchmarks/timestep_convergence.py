"""Timestep convergence: which physics timestep the shipped models use, and what it costs.

    python -m benchmarks timestep_convergence -- [--scales 4,2,1,0.5,0.25] [--seeds 0-5]
                                              [--tolerance 0.02]

Timesteps are the scales times each device's shipped timestep (arm 0.25 ms, five-bar 0.125 ms).

Two kinds of run, judged differently (SPEC §3: "halving it must not change the metrics beyond
stated tolerances"):

* single contact: the first contact's peak penetration on the paper's plain walls (50 and 20 Hz)
  and on the five-bars' plain walls, under `none`, `direct` and `indirect_robust` (every law starts at α = 1, so the first contact
  is the brake lag and the VE hold, one event). A timestep is converged when halving it moves
  every peak by less than `--tolerance` (2 %).
* chattering runs: `none` on the plain walls turned −8°, where stick-slip events are discrete and
  one seed's peak moves by the tick a brake unsticks at. Their distribution over seeds is
  compared instead: entries into the wall and max penetration, median and range per timestep.

Prints the tables, the chosen timestep per device (the largest converged one) and its cost
against the next larger one (whole-run wall time, same run, medians). Nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "disabled")

import numpy as np  # noqa: E402

import passive_haptic as ph  # noqa: E402

DEVICES = {
    "coupled_tendon_arm": ("plain_wall_50hz", "plain_wall_20hz"),
    "five_bar": ("five_bar_plain_wall",),
    "five_bar_pter": ("five_bar_pter_plain_wall",),
}
SINGLE_CONTROLLERS = ("none", "direct", "indirect_robust")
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


def run(name: str, kind: str, scale: float, seed: int = 0):
    """One run of shipped scenario `name` under `kind` at `scale` × its shipped timestep."""
    scenario = ph.load_scenario(name)
    scenario = scenario.with_overrides(
        {"device.timestep_s": scenario.device.timestep_s * scale, "seed": seed}
    )
    return ph.run_scenario(scenario, controller=kind)


def single_contact_table(names: tuple[str, ...], scales: list[float]) -> dict:
    """{(scenario, controller): [peak at each timestep scale]} and each run's wall time."""
    peaks: dict = {}
    times: dict = {h: [] for h in scales}
    for name in names:
        for kind in SINGLE_CONTROLLERS:
            row = []
            for h in scales:
                started = time.perf_counter()
                row.append(first_contact_peak_m(run(name, kind, h)))
                times[h].append(time.perf_counter() - started)
            peaks[(name, kind)] = row
    return {"peaks": peaks, "times": times}


def chatter_distribution(name: str, kind: str, scale: float, seeds: list[int]) -> dict:
    """Entries and max penetration over seeds at one timestep scale."""
    entries, depth = [], []
    for seed in seeds:
        m = run(name, kind, scale, seed).metrics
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
    parser.add_argument("--scales", default="4,2,1,0.5,0.25", help="multiples of the shipped timestep")
    parser.add_argument("--seeds", default="0-5")
    parser.add_argument("--tolerance", type=float, default=0.02)
    args = parser.parse_args(argv)
    scales = [float(v) for v in args.scales.split(",")]
    seeds = _seeds(args.seeds)

    print(f"passive_haptic {ph.__version__}: timestep convergence (brake friction row: hard)")
    verdicts = []
    for device, names in DEVICES.items():
        shipped = ph.load_scenario(names[0]).device.timestep_s
        table = single_contact_table(names, scales)
        head = "".join(f"{h * shipped * 1e3:>10.4g}ms" for h in scales)
        print(f"\n{device}: first-contact peak, mm (and its change on halving the step)\n{' ' * 36}{head}")
        for (name, kind), row in table["peaks"].items():
            print(f"  {name:>24s} {kind:<16s}" + "".join(f"{p * 1e3:>12.4f}" for p in row))
            changes = [f"{abs(a - b) / b * 100:>11.2f}%" for a, b in zip(row, row[1:])]
            print(f"  {'':>24s} {'halving':<16s}{' ' * 6}" + "".join(changes))
        medians = {h: statistics.median(v) for h, v in table["times"].items()}
        print(f"  {'median wall time per run, s':<41s}" + "".join(f"{medians[h]:>12.3f}" for h in scales))
        chosen = chosen_timestep(scales, table["peaks"], args.tolerance)
        if chosen is None:
            verdicts.append(f"{device}: no timestep in the list is converged to {args.tolerance:.0%}")
            continue
        i = scales.index(chosen)
        cost = ""
        if i > 0:
            cost = f"; a run costs {medians[chosen] / medians[scales[i - 1]]:.2f}x one at {scales[i - 1] * shipped * 1e3:g} ms"
        verdicts.append(
            f"{device}: {chosen * shipped * 1e3:g} ms (halving it moves every single-contact peak "
            f"< {args.tolerance:.0%}){cost}"
        )

    print("\nchattering runs (the arm): distribution over seeds " + ", ".join(map(str, seeds)))
    names, kinds = CHATTER
    for name in names:
        for kind in kinds:
            for h in scales:
                dist = chatter_distribution(name, kind, h, seeds)
                depth = np.array(dist["max_penetration_m"]) * 1e3
                entries = dist["entries"]
                print(
                    f"  {name:>18s} {kind:<6s} {h:>5g} dt: entries median {statistics.median(entries):5.1f} "
                    f"[{min(entries)}, {max(entries)}]; max penetration median {np.median(depth):.3f} mm "
                    f"[{depth.min():.3f}, {depth.max():.3f}]"
                )
    print("\nchosen timestep:\n  " + "\n  ".join(verdicts))
    return 0 if all("no timestep" not in v for v in verdicts) else 1


if __name__ == "__main__":
    raise SystemExit(main())
