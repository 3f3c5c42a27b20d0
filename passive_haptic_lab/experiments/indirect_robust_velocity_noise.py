"""indirect_robust under velocity noise (issue 10 §3: up to 0.3 rad/s, with F/T noise 0.2 N).

Plain walls 50 Hz, 20 Hz, ±8° (50 Hz); velocity noise 0.1 and 0.3 rad/s; seeds 0–5; the issue's
criteria against `none` on the same run. Prints pass counts of 6 and (contacts, brake-2 stuck)
per seed. Output: passive_haptic_lab/experiments/indirect_robust_robustness.txt (velocity-noise section).

    python -m passive_haptic_lab.experiments.indirect_robust_velocity_noise
"""

import concurrent.futures as cf

import passive_haptic as ph


def run(job):
    scen, seed, vn, ctrl = job
    s = ph.load_scenario(f"scenarios/{scen}.toml").with_overrides(
        {"seed": seed, "device.velocity_noise_rad_per_s": vn, "device.ft_noise_N": 0.2}
    )
    m = ph.run_scenario(s, controller=ctrl).metrics
    return job, m


SCENARIOS = ("plain_wall_50hz", "plain_wall_20hz", "plain_wall_m8_50hz", "plain_wall_p8_50hz")


def main():
    jobs = [
        (sc, sd, vn, c)
        for sc in SCENARIOS
        for vn in (0.1, 0.3)
        for sd in range(6)
        for c in ("none", "indirect_robust")
    ]
    with cf.ProcessPoolExecutor(2) as p:
        res = dict(p.map(run, jobs, chunksize=4))
    for sc in SCENARIOS:
        for vn in (0.1, 0.3):
            ok = {"contacts": 0, "passive": 0, "stuck": 0, "steady": 0, "max": 0, "dist": 0}
            worst = []
            for sd in range(6):
                m = res[(sc, sd, vn, "indirect_robust")]
                n = res[(sc, sd, vn, "none")]
                ok["contacts"] += m["contact_count"] <= 2
                ok["passive"] += m["passivity_min_J"] >= 0
                ok["stuck"] += m["stick_fraction"][1] < 0.2
                ok["steady"] += m["steady_penetration_m"] <= n["max_penetration_m"]
                ok["max"] += m["max_penetration_m"] <= 1.1 * n["max_penetration_m"] + 1e-4
                ok["dist"] += m["tangential_distance_m"] >= 0.9 * n["tangential_distance_m"]
                worst.append((m["contact_count"], round(m["stick_fraction"][1], 2)))
            print(sc, vn, ok, worst)


if __name__ == "__main__":
    main()
