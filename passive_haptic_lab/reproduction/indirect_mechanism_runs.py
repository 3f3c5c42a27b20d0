"""`python -m passive_haptic_lab.reproduction.indirect_mechanism_runs [scenario]`: the
`indirect` law's mechanism measurements (`passive_haptic_lab.analysis.indirect_mechanism.measure`)
over K ∈ {1e-4, 1e-2, 1} and seeds 0–5 of a shipped scenario, one line per run.

The command-line entry of the analysis module, kept here (a study: it loads and runs scenarios)
so that the analysis layer imports nothing above it.
"""

from __future__ import annotations

import sys

import passive_haptic as ph
from passive_haptic_lab.analysis.indirect_mechanism import measure
from passive_haptic_lab.reproduction.context import load_shipped


def main(name: str = "plain_wall_50hz") -> None:
    """Prints `measure` of every K × seed run of the shipped scenario `name`."""
    base = load_shipped(name)
    for K in (1e-4, 1e-2, 1.0):
        for seed in range(6):
            r = ph.run_scenario(base.with_overrides({"seed": seed, "controller.K": K}), controller="indirect")
            row = measure(r)
            print(
                f"K={K:g} seed={seed} "
                + " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items())
            )


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "plain_wall_50hz")
