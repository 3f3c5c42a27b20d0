"""The reproduction's criteria: every threshold a verdict rests on, the noise seeds, the
robustness range, the shared variants and the sensitivity-study grids (constants only).
"""

from __future__ import annotations


REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
PROPOSED = ("direct", "indirect")
CONTROLLERS = ("none", "tdpc", "direct", "indirect")

# The plain-wall path: x from 0.055 m over PATH_LENGTH_M (the paper's Fig. 8 runs to x ≈ 0.17 m).
PATH_LENGTH_M = 0.115
# Where the paper quotes its approximation angles (§5.2): "3° around x = 0.06 m and 33° around
# x = 0.17 m". The band is ±X_BAND_M around each.
GAMMA_POINTS_X_M = (0.06, 0.17)
GAMMA_PAPER_DEG = (3.0, 33.0)
X_BAND_M = 0.005
GAMMA_TOLERANCE_DEG = 3.0  # our criterion for "about"
FIRST_CONTACT_WINDOW_S = 0.2  # the first contact's penetration is the max over this window
SMOOTH_MAX_REENTRIES = 1  # "a smooth path after the first contact": at most this many re-entries
STICK2_MAX_SMOOTH = 0.2  # "brake 2 does not stick": stuck at most this share of contact time
CHATTER_MIN_CONTACTS = 5  # "contact and non-contact alternate": at least this many entries
STICK2_MIN_CHATTER = 0.3  # "brake 2 sticks": at least this share of contact time
ALPHA_NEAR_ZERO = 1e-2  # "α nearly zero": median α in steady contact below this
MIN_TRAVEL_RATIO = 0.8  # the handle covers at least this share of the hand's reference travel
GAMMA_MAX_START_DEG = 8.0
GAMMA_MIN_GROWTH_DEG = 20.0
IMPROVEMENT_CONTACT_RATIO = 0.5  # claim 10: at most half the contacts of no control

# The noise seeds (top-level scenario key `seed`: F/T and velocity noise) every check that rests
# on a noisy run is repeated over. A check counts as holding only if it holds for all of them.
SEEDS = tuple(range(6))

# The stated robustness range (operator speed, push depth, max hand force, wall orientation),
# each varied alone from the nominal plain_wall_50hz scenario, both ends tested.
NOMINAL = {"speed_m_per_s": 0.03, "depth_m": 0.005, "max_force_N": 3.0, "wall_rotation_deg": 0.0}
ROBUSTNESS_RANGE = {
    "speed_m_per_s": (0.02, 0.04),
    "depth_m": (0.003, 0.008),
    "max_force_N": (2.0, 4.0),
    "wall_rotation_deg": (-2.0, 2.0),
}
# Reported beside the range, not counted: at a wall turned by −2.5° or more the wall normal lines
# up with R2− at the start (γ = 0) and the uncontrolled handle jams there (see claim 3).
BEYOND_RANGE = {"wall_rotation_deg": (-3.0, 3.0)}
ROBUSTNESS_UNITS = {"speed_m_per_s": "m/s", "depth_m": "m", "max_force_N": "N", "wall_rotation_deg": "°"}


QUIET_FT = {"device.ft_noise_N": 0.0}
WIDE_INWARD = {"controller.inward_threshold_m_per_s": 0.005}

# (label, overrides, controllers) for claims 9 and 10: the defaults and the two readings under
# which direct can keep the observer non-negative.
PASSIVITY_VARIANTS: tuple[tuple[str, dict, tuple[str, ...]], ...] = (
    ("defaults", {}, ("none",) + PROPOSED),
    ("F/T noise 0", QUIET_FT, ("none",) + PROPOSED),
    ("inward threshold 5 mm/s", WIDE_INWARD, ("direct",)),
)

# Sensitivity-study grids

UPDATE_RATES_HZ = (20, 50, 100, 1000)
TIME_CONSTANTS_S = (0.005, 0.010, 0.020, 0.030, 0.040)
HAND_DAMPINGS = (10.0, 20.0, 40.0, 80.0)
PHASE_OFFSETS_M = tuple(0.0004 * i for i in range(8))  # 8 starts, 0.4 mm apart
FIRST_CONTACT_RUN_S = 0.6
DEFAULT_BRAKE_MAX_N_M = 1.0
WEAK_BRAKE_MAX_N_M = 0.1
K_VALUES = (1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4)
VELOCITY_NOISES = (0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0)
FT_NOISES = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2)
