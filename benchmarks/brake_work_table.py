"""The largest per-tick brake work over every suite task × built-in controller, per device
(docs/findings/brake-work.md), for a friction row.

    python -m benchmarks brake_work_table -- [--row hard|soft] [--seed 0]

Per run: the largest increment of the recorded `brake_energy_J` over one control tick (positive:
the brakes returned energy in that tick) and the number of ticks above 1e-12 J. Prints one line
per run, then the worst run per device.
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.control.controllers import BUILTIN

FOLDERS = {"suite": "arm", "suite_five_bar": "five-bar", "suite_five_bar_pter": "P-TER"}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--row", default="hard", choices=("hard", "soft"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    worst: dict[str, tuple[float, str]] = {}
    print(f"brake friction row: {args.row}, seed {args.seed}")
    print(f"{'device':<9}{'task':<34}{'controller':<18}{'max per tick [J]':>18}{'ticks > 1e-12 J':>17}")
    for folder, device in FOLDERS.items():
        for path in sorted((resources.scenarios_dir() / folder).glob("*.toml")):
            sc = ph.load_scenario(path).with_overrides(
                {"seed": args.seed, "device.brake_friction_row": args.row}
            )
            for controller in BUILTIN:
                r = ph.run_scenario(sc, controller=controller)
                per_tick = np.diff(np.concatenate([[0.0], r.recording["brake_energy_J"]]))
                top = float(per_tick.max())
                print(
                    f"{device:<9}{path.stem:<34}{controller:<18}{top:>18.2e}{int((per_tick > 1e-12).sum()):>17}",
                    flush=True,
                )
                if device not in worst or top > worst[device][0]:
                    worst[device] = (top, f"{path.stem}, {controller}")
    print()
    for device, (top, where) in worst.items():
        print(f"worst on the {device}: {top:.2e} J ({where})")


if __name__ == "__main__":
    main()
