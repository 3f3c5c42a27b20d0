"""The paper's twelve claims, one module each, named for what the paper claims.

Each module has `measure(ctx) -> ClaimResult`: it runs (through the `Context` cache) what the
claim needs, states its criterion in code next to the measurement, and returns the result as
data (numbers in `values`, per-seed counts, the verdict) with the prose built from those numbers
by the module's own sentence templates. `CLAIMS` lists them in the paper's (issue 4's) order:
the claim number is the position in that tuple, never part of a module's name.
"""

from __future__ import annotations

from typing import Callable

from passive_haptic_lab.reproduction.claims import (
    alpha_stays_near_zero,
    approximation_angle_grows,
    first_contact_depth_from_brake_lag,
    fme_regions_display_nearest_reference,
    improvement_at_both_update_rates,
    indirect_needs_no_force_magnitude,
    no_control_chatters,
    passivity_observer_stays_nonnegative,
    proposed_controllers_are_smooth,
    tangential_force_grows_with_gamma,
    tdpc_retards_pullout,
    velocity_noise_degrades_indirect,
)
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.results import ClaimResult

MODULES = (
    fme_regions_display_nearest_reference,  # 1, §2 Fig. 3
    tdpc_retards_pullout,  # 2, §3
    no_control_chatters,  # 3, §5.2
    proposed_controllers_are_smooth,  # 4, §5.2
    first_contact_depth_from_brake_lag,  # 5, §5.2
    alpha_stays_near_zero,  # 6, §5.2
    approximation_angle_grows,  # 7, §5.2
    tangential_force_grows_with_gamma,  # 8, §5.2, §6
    passivity_observer_stays_nonnegative,  # 9, §5.2, §6
    improvement_at_both_update_rates,  # 10, §6
    indirect_needs_no_force_magnitude,  # 11, §4.2
    velocity_noise_degrades_indirect,  # 12, §6
)
CLAIMS: tuple[Callable[[Context], ClaimResult], ...] = tuple(m.measure for m in MODULES)
