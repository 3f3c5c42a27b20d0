"""Warnings about a run that the metrics alone do not explain: the hand's reference leaving the
arm's reach, and a slide that barely moved (a jam)."""

from __future__ import annotations

from passive_haptic.world import hand
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

JAM_TRAVEL_SHARE = 0.2


def reach_warning(scenario: Scenario) -> str | None:
    """A sentence naming the time and the reach when the operator's reference path leaves the
    arm's workspace during the run (None when it stays inside, or the operator plays a force).

    A warning, not a validation error: the paper's robustness runs at 0.04 m/s on the shipped
    plain wall leave reach at 3.70 s of 4 s (the reference runs 5 mm beyond the surface), and
    the reproduction keeps them as measured.
    """
    reference = hand.reference_of(hand.make(scenario))
    if reference is None:
        return None
    dev = scenario.device
    t_out = hand.path_leaves_workspace(
        reference, scenario.duration_s, dev.base_m, dev.link1_length_m, dev.link2_length_m
    )
    if t_out is None:
        return None
    return hand.workspace_message(reference, t_out, dev.base_m, dev.link1_length_m, dev.link2_length_m)


def jam_warning(scenario: Scenario, metrics: dict[str, Any]) -> str | None:
    """A sentence when a slide or contour run barely moved along the surface (both brakes
    holding: a passive device is rigid then, e.g. when the wall normal lines up with a
    reference force, or on a convex surface)."""
    op = scenario.operator
    if op.kind not in ("slide", "contour"):
        return None
    asked = op.speed_m_per_s * metrics["sim_time_s"]
    travelled = metrics["tangential_distance_m"]
    if asked > 1e-3 and travelled < JAM_TRAVEL_SHARE * asked:
        stuck = ", ".join(f"brake {i + 1} {share:.0%}" for i, share in enumerate(metrics["stick_fraction"]))
        return (
            f"the handle travelled {travelled * 1e3:.1f} mm along the surface of the "
            f"{asked * 1e3:.1f} mm the hand asked for: the device jammed (stuck in contact: "
            f"{stuck})"
        )
    return None
