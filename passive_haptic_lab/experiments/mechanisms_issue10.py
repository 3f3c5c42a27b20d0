"""Issue 10 §1 mechanism numbers over seeds 0–5 (uses passive_haptic_lab.analysis.mechanisms), on the
shipped instrument (hard brake friction row since the third round).

python -m passive_haptic_lab.experiments.mechanisms_issue10 [--seeds 0-5]
"""

from __future__ import annotations

import argparse


import passive_haptic as ph
from passive_haptic_lab.analysis import mechanisms as mech

SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz")


def run(scenario, controller):
    return ph.run_scenario(scenario, controller=controller)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=6)
    args = ap.parse_args()
    seeds = range(args.seeds)
    for name in SCENARIOS:
        base = ph.load_scenario(f"scenarios/{name}.toml")
        print(f"== {name}")
        # (a) literal reading, no F/T noise: does brake 2 unstick in contact?
        print("(a) direct, literal reading, ft_noise 0: brake 2 stuck on in-wall ticks")
        for seed in seeds:
            r = run(
                base.with_overrides(
                    {"seed": seed, "device.ft_noise_N": 0.0, "controller.direct_reading": "literal"}
                ),
                "direct",
            )
            st = mech.stuck_in_wall(r, brake=1)
            print(
                f"  seed {seed}: ticks {st.ticks}, Fd·v>0 on {st.fd_dot_v_positive:.3f}, "
                f"median v_out {st.median_outward_speed_m_per_s * 1e3:+.2f} mm/s, "
                f"median α {st.median_alpha:.2e} (max {st.max_alpha:.2e}), "
                f"unsticks in wall {st.unstick_events}, stuck episodes {st.episodes} "
                f"(ending in contact {st.episodes_ended_in_contact}), contacts {r.metrics['contact_count']}"
            )
        # (b) direct at the defaults: the ratchet; bias; noise 0.01 N.
        print("(b) direct at the defaults: α up-steps at the absolute rate limit before exits")
        for seed in seeds:
            r = run(base.with_overrides({"seed": seed}), "direct")
            ra = mech.alpha_ratchet(r)
            print(
                f"  seed {seed}: contacts {r.metrics['contact_count']}, median α in wall "
                f"{ra.median_alpha_in_wall:.2e}, step/α {ra.step_over_alpha:.0f}, up-steps "
                f"{ra.up_steps}, exits {ra.exits}, exits after an up-step (50 ms) "
                f"{ra.exits_after_up_steps}, median α peak before exit "
                f"{ra.median_alpha_peak_before_exit:.3g}"
            )
        for bias in (0.01, -0.01):
            r = run(
                base.with_overrides({"device.ft_noise_N": 0.0, "device.ft_bias_N": [0.0, bias]}), "direct"
            )
            print(f"  ft bias (0, {bias:+.2f}) N, no noise: contacts {r.metrics['contact_count']}")
            r = run(
                base.with_overrides({"device.ft_noise_N": 0.0, "device.ft_bias_N": [bias, bias]}), "direct"
            )
            print(f"  ft bias ({bias:+.2f}, {bias:+.2f}) N, no noise: contacts {r.metrics['contact_count']}")
        print(
            "  ft noise 0.01 N, contacts per seed:",
            mech.contacts_per_seed(run, base, "direct", seeds, {"device.ft_noise_N": 0.01}),
        )
        print(
            "  ft noise 0 (no bias), contacts:",
            mech.contacts_per_seed(run, base, "direct", [0], {"device.ft_noise_N": 0.0}),
        )
        # (c) relative rate-limit mode.
        print("(c) contacts per seed, symmetric vs relative rate limit")
        for ctrl in ("direct", "indirect"):
            for mode in ("symmetric", "relative"):
                c = mech.contacts_per_seed(run, base, ctrl, seeds, {"controller.alpha_rate_limit_mode": mode})
                print(f"  {ctrl:8s} {mode:9s}: {c}")


if __name__ == "__main__":
    main()
