"""A controller of your own through the Python API: define, register, run, compare.

    python examples/my_controller.py [--duration 4.0]

`soft_exit` keeps the full wall force while the handle moves in (v·n_d ≤ 0), and fades α out as
the handle moves outward, α = v0 / (v0 + v_out), with v0 a [controller] key (`fade_speed_m_per_s`,
default 5 mm/s): the faster the hand withdraws, the less the brakes hold it back.
"""

from __future__ import annotations

import argparse

import passive_haptic as ph
from passive_haptic.config.schema import Key


class SoftExit(ph.Controller):
    """α = 1 moving in; α = v0 / (v0 + v_out) moving out (v_out = v·n_d > 0)."""

    name = "soft_exit"
    PARAMETERS = (
        Key("fade_speed_m_per_s", "float", 0.005, "outward speed at which α = 1/2", low=0.0, low_open=True),
    )

    def alpha(self, s: ph.ControlState) -> float:
        v_out = s.v_x * s.nd_x + s.v_y * s.nd_y
        if not s.in_wall or v_out <= 0.0:
            return 1.0
        v0 = self.params.fade_speed_m_per_s
        return v0 / (v0 + v_out)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="seconds to simulate")
    args = parser.parse_args(argv)
    ph.register(SoftExit)
    scenario = ph.load_scenario("plain_wall_50hz").with_overrides(
        {"duration_s": args.duration, "controller.fade_speed_m_per_s": 0.002}
    )
    metrics = {}
    for kind in ("none", "soft_exit", "direct"):
        result = ph.run_scenario(scenario, controller=kind)
        metrics[kind] = result.metrics
        m = result.metrics
        print(
            f"{kind:<10} contacts {m['contact_count']:>3}  max penetration "
            f"{m['max_penetration_m'] * 1e3:6.3f} mm  passivity min {m['passivity_min_J']:9.3g} J"
            f"  alpha mean {m['alpha_mean']:.3g}"
        )
    return metrics


if __name__ == "__main__":
    main()
