"""The tuning set and the held-out set for re-tuning the extension laws (issue 16, item 5).

Fixed before any tuning (its own commit), so the held-out numbers are of laws chosen without
them. A case is plain data: `(scenario, seed, overrides)`, with `scenario` a shipped name or a
path (`suite/plane_50hz`, `suite_five_bar_pter/disc_convex`, `pullout_50hz`), `seed` the
scenario's seed, and `overrides` the dotted `--set` keys (`Scenario.with_overrides`). Every run
is judged by `passive_haptic.judge` (analysis/criteria.py), whose thresholds follow the
operator of the case (a 3 mm press has a 0.6 mm surface band), so a perturbed hand is judged
by its own task, not the shipped one.

`TUNING` (what a search may look at): the arm's plane at 50 Hz and 20 Hz, the friction wall,
the convex disc, the square corners and the channel on seeds 0-1; the five-bar with two brakes
(plane, hole) and with P-TER's four (plane, corners) on seed 0; and the arm's 50 Hz plane with
one operator, wall or sensor key moved at a time, to *one* value on each side of the shipped
one: hand stiffness 200 / 500 N/m, hand damping 10 / 40 N·s/m, speed 0.02 / 0.05 m/s, press
depth 3 / 8 mm, force bound 2 / 4 N, wall stiffness 1e5 / 1e6 N/m, encoder 20000 / 100000
counts/rev. Seeds 0-3 (the F/T noise differs per seed). No override of the update rate: the
tuning set meets 20 Hz only on the plane, the held-out set on other tasks.

`HELD_OUT` (never looked at while tuning; run once per law for the report): tasks the tuning
set does not have (arm: hole, tilted plane, replayed hand, the ±8° plain walls, the pull-out;
five-bar: channel, disc, friction wall, corners, tilted plane, 20 Hz plane; P-TER: channel,
disc, friction wall, hole, tilted plane, 20 Hz plane), the tuning tasks on other seeds (4-5),
and operators, walls and sensors perturbed to values the tuning set never has, on other tasks
and on both devices: hand stiffness 150 / 800 N/m, damping 5 / 60 N·s/m, speed 0.015 / 0.06
m/s, depth 2 / 10 mm, force bound 1.5 / 5 N, wall stiffness 3e5 / 3e6 N/m, the 50 Hz tasks
at 20 Hz and a 20 Hz task at 50 Hz, encoder 5000 / 10000 counts/rev, F/T noise 0.2 N and bias,
brake torque limit 0.5 / 2 N·m, and two whole hands moved together (stiff, fast and strong;
soft, slow and weak). With these no constant equal to the shipped hand's (300 N/m, 20 N·s/m,
0.03 m/s, 5 mm, 3 N) can be the reason a law passes the held-out set.

Each set runs in a few minutes on one core (4-6 s runs, 0.2-0.9 s each):
`passive_haptic_lab/experiments/retune_extensions.py` runs them. `tests/test_tuning_sets.py` checks that the two
sets share no case and no perturbed value, and that every case loads.
"""

from __future__ import annotations

from typing import Any

Case = tuple[str, int, dict[str, Any]]

_OP = "operator."

TUNING: list[Case] = [
    # The arm's suite tasks, shipped hand, seeds 0-1.
    ("suite/plane_50hz", 0, {}),
    ("suite/plane_50hz", 1, {}),
    ("suite/plane_20hz", 0, {}),
    ("suite/plane_20hz", 1, {}),
    ("suite/friction_wall", 0, {}),
    ("suite/friction_wall", 1, {}),
    ("suite/disc_convex", 0, {}),
    ("suite/square_corners", 0, {}),
    ("suite/channel", 0, {}),
    # The five-bar: two base brakes, and P-TER's four.
    ("suite_five_bar/plane_50hz", 0, {}),
    ("suite_five_bar/hole_concave", 0, {}),
    ("suite_five_bar_pter/plane_50hz", 0, {}),
    ("suite_five_bar_pter/square_corners", 0, {}),
    # One key at a time on the arm's 50 Hz plane, one value on each side of the shipped one.
    ("suite/plane_50hz", 2, {_OP + "stiffness_N_per_m": 200.0}),
    ("suite/plane_50hz", 3, {_OP + "stiffness_N_per_m": 500.0}),
    ("suite/plane_50hz", 2, {_OP + "damping_N_s_per_m": 10.0}),
    ("suite/plane_50hz", 3, {_OP + "damping_N_s_per_m": 40.0}),
    ("suite/plane_50hz", 2, {_OP + "speed_m_per_s": 0.02}),
    ("suite/plane_50hz", 3, {_OP + "speed_m_per_s": 0.05}),
    ("suite/plane_50hz", 2, {_OP + "depth_m": 0.003}),
    ("suite/plane_50hz", 3, {_OP + "depth_m": 0.008}),
    ("suite/plane_50hz", 2, {_OP + "max_force_N": 2.0}),
    ("suite/plane_50hz", 3, {_OP + "max_force_N": 4.0}),
    ("suite/plane_50hz", 2, {"wall.stiffness_N_per_m": 1.0e5}),
    ("suite/plane_50hz", 3, {"wall.stiffness_N_per_m": 1.0e6}),
    ("suite/plane_50hz", 2, {"device.encoder_counts_per_rev": 20000}),
    ("suite/plane_50hz", 3, {"device.encoder_counts_per_rev": 100000}),
    # The five-bar with one perturbed hand (a device check, not a second grid).
    ("suite_five_bar/plane_50hz", 1, {_OP + "stiffness_N_per_m": 500.0}),
]

HELD_OUT: list[Case] = [
    # Tasks the tuning set does not have, shipped hand, other seeds.
    ("suite/hole_concave", 2, {}),
    ("suite/hole_concave", 3, {}),
    ("suite/tilted_plane_50hz", 2, {}),
    ("suite/tilted_plane_50hz", 3, {}),
    ("suite/replay_hand", 2, {}),
    ("suite/replay_hand", 3, {}),
    ("plain_wall_m8_50hz", 4, {}),
    ("plain_wall_p8_20hz", 4, {}),
    ("pullout_50hz", 4, {}),
    ("pullout_20hz", 5, {}),
    ("suite_five_bar/channel", 2, {}),
    ("suite_five_bar/disc_convex", 2, {}),
    ("suite_five_bar/friction_wall", 2, {}),
    ("suite_five_bar/square_corners", 2, {}),
    ("suite_five_bar/tilted_plane_50hz", 2, {}),
    ("suite_five_bar/plane_20hz", 2, {}),
    ("suite_five_bar_pter/channel", 3, {}),
    ("suite_five_bar_pter/disc_convex", 3, {}),
    ("suite_five_bar_pter/friction_wall", 3, {}),
    ("suite_five_bar_pter/hole_concave", 3, {}),
    ("suite_five_bar_pter/tilted_plane_50hz", 3, {}),
    ("suite_five_bar_pter/plane_20hz", 3, {}),
    # The tuning tasks on seeds the tuning set never ran.
    ("suite/plane_50hz", 4, {}),
    ("suite/plane_50hz", 5, {}),
    ("suite/plane_20hz", 4, {}),
    ("suite/friction_wall", 5, {}),
    ("suite/disc_convex", 4, {}),
    ("suite/square_corners", 5, {}),
    ("suite/channel", 4, {}),
    ("suite_five_bar/plane_50hz", 5, {}),
    ("suite_five_bar_pter/plane_50hz", 4, {}),
    # Hand stiffness and damping, to values the tuning set never has, other tasks, both devices.
    ("suite/tilted_plane_50hz", 4, {_OP + "stiffness_N_per_m": 150.0}),
    ("suite/friction_wall", 4, {_OP + "stiffness_N_per_m": 800.0}),
    ("suite_five_bar/plane_50hz", 4, {_OP + "stiffness_N_per_m": 150.0}),
    ("suite_five_bar_pter/plane_50hz", 5, {_OP + "stiffness_N_per_m": 800.0}),
    ("suite/plane_50hz", 4, {_OP + "damping_N_s_per_m": 5.0}),
    ("suite/disc_convex", 5, {_OP + "damping_N_s_per_m": 60.0}),
    ("suite_five_bar/friction_wall", 4, {_OP + "damping_N_s_per_m": 60.0}),
    ("suite_five_bar_pter/plane_50hz", 4, {_OP + "damping_N_s_per_m": 5.0}),
    # Speed, depth and force bound.
    ("suite/plane_50hz", 5, {_OP + "speed_m_per_s": 0.015}),
    ("suite/hole_concave", 4, {_OP + "speed_m_per_s": 0.06}),
    ("suite_five_bar/tilted_plane_50hz", 4, {_OP + "speed_m_per_s": 0.06}),
    ("suite/tilted_plane_50hz", 5, {_OP + "depth_m": 0.002}),
    ("suite/plane_50hz", 4, {_OP + "depth_m": 0.01}),
    ("suite_five_bar/plane_50hz", 5, {_OP + "depth_m": 0.01}),
    ("suite/friction_wall", 5, {_OP + "max_force_N": 1.5}),
    ("suite/plane_50hz", 5, {_OP + "max_force_N": 5.0}),
    ("suite_five_bar_pter/friction_wall", 4, {_OP + "max_force_N": 5.0}),
    # The wall: stiffness and update rate.
    ("suite/plane_50hz", 4, {"wall.stiffness_N_per_m": 3.0e5}),
    ("suite/disc_convex", 4, {"wall.stiffness_N_per_m": 3.0e6}),
    ("suite_five_bar/plane_50hz", 4, {"wall.stiffness_N_per_m": 3.0e5}),
    ("suite/tilted_plane_50hz", 4, {"wall.update_rate_hz": 20.0}),
    ("suite/hole_concave", 5, {"wall.update_rate_hz": 20.0}),
    ("suite/plane_20hz", 5, {"wall.update_rate_hz": 50.0}),
    ("suite_five_bar/friction_wall", 5, {"wall.update_rate_hz": 20.0}),
    # Sensors and brakes.
    ("suite/plane_50hz", 5, {"device.encoder_counts_per_rev": 5000}),
    ("suite/tilted_plane_50hz", 5, {"device.encoder_counts_per_rev": 10000}),
    ("suite_five_bar/plane_50hz", 4, {"device.encoder_counts_per_rev": 5000}),
    ("suite/plane_50hz", 4, {"device.ft_noise_N": 0.2, "device.ft_bias_N": [0.05, -0.05]}),
    ("suite/plane_50hz", 5, {"device.brake_max_torque_N_m": 0.5}),
    ("suite/friction_wall", 4, {"device.brake_max_torque_N_m": 2.0}),
    # Whole hands moved together: stiff, fast and strong; soft, slow and weak.
    (
        "suite/plane_50hz",
        4,
        {
            _OP + "stiffness_N_per_m": 800.0,
            _OP + "damping_N_s_per_m": 60.0,
            _OP + "speed_m_per_s": 0.06,
            _OP + "max_force_N": 5.0,
        },
    ),
    (
        "suite/tilted_plane_50hz",
        5,
        {
            _OP + "stiffness_N_per_m": 150.0,
            _OP + "damping_N_s_per_m": 5.0,
            _OP + "speed_m_per_s": 0.015,
            _OP + "max_force_N": 1.5,
        },
    ),
    (
        "suite_five_bar/plane_50hz",
        5,
        {
            _OP + "stiffness_N_per_m": 800.0,
            _OP + "damping_N_s_per_m": 60.0,
            _OP + "speed_m_per_s": 0.06,
            _OP + "max_force_N": 5.0,
        },
    ),
    (
        "suite_five_bar_pter/tilted_plane_50hz",
        4,
        {
            _OP + "stiffness_N_per_m": 150.0,
            _OP + "damping_N_s_per_m": 5.0,
            _OP + "speed_m_per_s": 0.015,
            _OP + "max_force_N": 1.5,
        },
    ),
]

SETS: dict[str, list[Case]] = {"tuning": TUNING, "held_out": HELD_OUT}


def scenario(case: Case):
    """The `Scenario` of a case: the file, its seed and its overrides applied."""
    from passive_haptic.sim.resolution import load as load_scenario

    name, seed, overrides = case
    return load_scenario(name).with_overrides({**overrides, "seed": seed})


def label(case: Case) -> str:
    """A short, unique text for a case: `scenario seed=N key=value ...`."""
    name, seed, overrides = case
    keys = " ".join(f"{k.split('.')[-1]}={v}" for k, v in sorted(overrides.items()))
    return f"{name} seed={seed}" + (f" {keys}" if keys else "")


__all__ = ["Case", "HELD_OUT", "SETS", "TUNING", "label", "scenario"]
