"""A small study through the Python API: how F/T noise changes the direct law, over seeds.

    python examples/small_study.py OUT_DIR [--seeds 3] [--duration 2.0]

Runs `plain_wall_50hz` under `direct` for three F/T noise levels × a few seeds, prints a table
and writes OUT_DIR/small_study.png (matplotlib's object API, no pyplot and no pandas).
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import passive_haptic as ph

NOISE_N = (0.0, 0.05, 0.2)


def run_study(seeds: int, duration_s: float) -> dict[float, list[dict]]:
    base = ph.load_scenario("plain_wall_50hz").with_overrides({"duration_s": duration_s})
    results: dict[float, list[dict]] = {}
    for noise in NOISE_N:
        results[noise] = [
            ph.run_scenario(
                base.with_overrides({"seed": seed, "device.ft_noise_N": noise}), controller="direct"
            ).metrics
            for seed in range(seeds)
        ]
    return results


def plot(results: dict[float, list[dict]], path: pathlib.Path) -> None:
    fig = Figure(figsize=(7, 3), layout="constrained")
    FigureCanvasAgg(fig)
    ax_pen, ax_contacts = fig.subplots(1, 2)
    for i, (noise, runs) in enumerate(results.items()):
        pen = [m["max_penetration_m"] * 1e3 for m in runs]
        contacts = [m["contact_count"] for m in runs]
        ax_pen.plot(np.full(len(pen), i), pen, "o", alpha=0.6)
        ax_contacts.plot(np.full(len(contacts), i), contacts, "s", alpha=0.6)
    for ax, label in ((ax_pen, "max penetration [mm]"), (ax_contacts, "wall entries")):
        ax.set_xticks(range(len(results)), [f"{n:g}" for n in results])
        ax.set_xlabel("F/T noise σ [N]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle("direct on plain_wall_50hz, one point per seed")
    fig.savefig(path, dpi=80)


def main(argv=None) -> pathlib.Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=pathlib.Path, help="folder for small_study.png")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=2.0, help="seconds per run")
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    results = run_study(args.seeds, args.duration)
    print(f"{'F/T noise [N]':>14} {'max pen. [mm]':>14} {'contacts':>9} {'passivity min [J]':>18}")
    for noise, runs in results.items():
        print(
            f"{noise:>14g} {np.mean([m['max_penetration_m'] for m in runs]) * 1e3:>14.3f} "
            f"{np.mean([m['contact_count'] for m in runs]):>9.1f} "
            f"{np.mean([m['passivity_min_J'] for m in runs]):>18.3g}"
        )
    path = args.out_dir / "small_study.png"
    plot(results, path)
    print(f"figure: {path}")
    return path


if __name__ == "__main__":
    main()
