"""The metric registry: every metric a run reports, its unit, the ticks it is taken over and its
definition, in one table.

The scenario schema's metric names (`[expect]` bounds), the JSON output, the run summary and the
reference page `docs/metrics.md` (`python -m passive_haptic.analysis.metric_registry >
docs/metrics.md`, kept equal by a test) all come from `METRICS`. A leaf module: it imports
nothing of the package, so the schema can read it.
"""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class Metric:
    """One metric.

    Attributes:
      name: the fixed name (SPEC §7, §9), units in the name.
      unit: the SI unit, "–" for a count or share.
      ticks: which ticks (or substeps) it is taken over.
      definition: what it is, in one paragraph of Markdown.
      group: `display` (what a haptics researcher reads), `paper` (the reproduction's), `diagnostic`
        (why a law behaves so) or `run` (bookkeeping).
      per_brake: a list in brake order, bounded as `<name>_brake<i>`.
      summary: shown in the run's summary table.
    """

    name: str
    unit: str
    ticks: str
    definition: str
    group: str
    per_brake: bool = False
    summary: bool = True


# Constants the definitions use (analysis/metrics.py, analysis/masks.py read them from here).
CONTACT_HYSTERESIS_M = 5e-5
SETTLE_S = 0.3
PRESS_SHARE = 0.1  # pressing: the hand's inward force is at least this share of its force bound
STALL_SHARE = 0.2  # stalled: tangential speed below this share of the reference's speed

_PRESS = (
    "**Pressing window** P: the ticks from the first contact (the first tick with δ > 0) on "
    f"at which the **true** hand force pushes into the surface, −F_h·n(x) ≥ {PRESS_SHARE:g} × the "
    "operator's force bound `max_force_N` (n the outward normal of the nearest surface feature). "
    f"**Steady window** S: the ticks of P later than {SETTLE_S:g} s after the first contact."
)

METRICS: tuple[Metric, ...] = (
    # -- the force displayed and its energy -----------------------------------------------------
    Metric(
        "passivity_displayed_min_J",
        "J",
        "all",
        "min(0, min_k W_k) of the SPEC §5 observer with the force the brakes **actually display** "
        "(`displayed_force_N`) in place of the command: W_k = W_{k−1} + f_{k−1} (v_k·n_d) Δt, "
        "f = −F_displayed·n_d, v the true handle velocity. `displayed_force_N` is the tick's mean of "
        "MuJoCo's brake friction-row forces τ (the constraint forces, after the torque limit and the "
        "brake lag) mapped to the handle: F = J⁻ᵀ Cᵀ τ with J the true handle Jacobian over the "
        "base joints. W ≥ 0 passive along n_d.",
        "display",
    ),
    Metric(
        "passivity_displayed_final_J",
        "J",
        "last",
        "The displayed-force observer at the last tick.",
        "display",
        summary=False,
    ),
    Metric(
        "force_error_rms_N",
        "N",
        "in contact",
        "RMS over in-contact ticks (true δ > 0) of |F_d − F_displayed|, F_d the held desired force "
        "of the virtual environment. With a stiff wall it is dominated by k·δ: what the brakes "
        "cannot show of the wall.",
        "display",
    ),
    Metric(
        "surface_error_rms_m",
        "m",
        "steady window",
        _PRESS + " The RMS over S of the signed distance e of the true handle from the surface "
        "(e > 0 inside the wall, e < 0 outside): how far from the surface the hand is held while it "
        "presses, either side. NaN without contact.",
        "display",
    ),
    Metric(
        "surface_error_in_max_m",
        "m",
        "steady window",
        "max(0, max e) over S: the deepest the handle sinks once the first contact has settled.",
        "display",
    ),
    Metric(
        "surface_error_out_max_m",
        "m",
        "pressing window",
        "max(0, max −e) over P: the farthest outside the surface the handle is held while the hand "
        "presses, after the first contact (a wall shown early). Without any contact: the closest "
        "the handle came to the surface while the hand pressed (the wall was never reached).",
        "display",
    ),
    Metric(
        "first_contact_penetration_m",
        "m",
        "first contact",
        "The peak δ of the first contact episode (first tick with δ > 0 to the first tick back at "
        "δ = 0): the virtual environment's hold and the brake lag, which every law meets.",
        "display",
    ),
    Metric(
        "first_contact_speed_m_per_s",
        "m/s",
        "first contact",
        "The true handle speed into the surface, −v·n, at the first tick with δ > 0.",
        "display",
        summary=False,
    ),
    Metric(
        "chatter_rms_m_per_s",
        "m/s",
        "steady window",
        "RMS over S of the true handle speed along the surface normal, v·n(x): zero for a handle "
        "that follows the surface, large for contact / non-contact chatter.",
        "display",
    ),
    Metric(
        "stall_fraction",
        "–",
        "steady window",
        f"The share of S in which the handle's speed along the surface is below {STALL_SHARE:g} × the "
        "operator reference's mean speed along the surface (stick-slip, jams). NaN for an operator "
        "with no reference path along the surface (`pullout`, `profile`, a force replay).",
        "display",
    ),
    Metric(
        "travel_fraction",
        "–",
        "first and last",
        "`tangential_distance_m` over the distance the operator's reference path covers along the "
        "same surface coordinate in the run: 1 for a handle that keeps up, 0 for one that jams. "
        "NaN when the reference does not travel along the surface (< 1 mm).",
        "display",
    ),
    Metric(
        "mean_tangential_hand_force_N",
        "N",
        "in contact",
        "The drag: mean over in-contact ticks of the **true** hand force along the direction of "
        "travel (positive: the hand pushes forward against a retarding force). Direction: for a "
        "plane, its tangent (−n_y, n_x) turned to the `slide` direction (other operators: turned to "
        "+x); for a circle or polygon, the counter-clockwise tangent of the nearest feature, "
        'reversed for a `contour` operator with `sense = "cw"`.',
        "display",
    ),
    Metric(
        "wall_friction_drag_N",
        "N",
        "in contact",
        "The drag the wall itself asks for, beside the measured one: `friction_coefficient` × the "
        "mean inward hand force over in-contact ticks (0 for a frictionless wall).",
        "display",
        summary=False,
    ),
    # -- the paper's metrics (SPEC §7) ------------------------------------------------------------
    Metric(
        "max_penetration_m",
        "m",
        "all",
        "max_k δ_k, δ_k = max(0, −g(x_k)) the true penetration (g the wall's signed gap, > 0 in free "
        "space, of the nearest surface feature, any wall kind).",
        "paper",
    ),
    Metric(
        "steady_penetration_m",
        "m",
        "t > t_first + 0.3 s",
        f"max δ over the ticks later than {SETTLE_S:g} s after the first touch (δ > 0). 0 if the run "
        "never makes a hysteresis entry or ends before then.",
        "paper",
    ),
    Metric(
        "contact_count",
        "–",
        "all",
        f"Wall entries with hysteresis: an entry at the first tick with δ > {CONTACT_HYSTERESIS_M * 1e3:g} "
        "mm; the next counts only after the handle has been more than that outside the surface.",
        "paper",
    ),
    Metric(
        "passivity_min_J",
        "J",
        "all",
        "min(0, min_k W_k) of the paper's observer (SPEC §5): f = −α Fc·n_d, the controller's "
        "command **before** the brake torque limit (about 1e4 N on a 1e7 N/m wall against the ~25 N "
        "a 1 N·m brake gives, so the first contact books joules that were never displayed: "
        "`passivity_displayed_min_J` is the physical one). Kept for the paper's claims.",
        "paper",
    ),
    Metric("passivity_final_J", "J", "last", "The paper's observer at the last tick.", "paper"),
    Metric(
        "brake_energy_J",
        "J",
        "all substeps",
        "The physical brake work Σ τ·θ̇B h over every physics substep, from MuJoCo's brake "
        "friction-row forces: ≤ 0 for brakes that only dissipate.",
        "paper",
    ),
    Metric(
        "tangential_distance_m",
        "m",
        "first and last",
        "Distance covered along the surface between the first and the last tick: plane: "
        "(x_last − x_0)·t̂; circle: R × the unwrapped polar angle change; polygon: the change of the "
        'perimeter coordinate (unwrapped); sign reversed for `sense = "cw"`. True position.',
        "paper",
    ),
    Metric(
        "approx_angle_deg_min",
        "deg",
        "in contact, Fd ≠ 0, Fc ≠ 0",
        "Min of the approximation angle γ between the force asked of the passive constraint "
        "(`controller_desired_force_N`) and Fc. NaN when no such tick exists.",
        "paper",
    ),
    Metric("approx_angle_deg_max", "deg", "in contact, Fd ≠ 0, Fc ≠ 0", "Max of γ (< 90°).", "paper"),
    Metric("alpha_mean", "–", "Fd ≠ 0", "Mean α over ticks whose held VE sample is inside.", "paper"),
    # -- diagnostics -------------------------------------------------------------------------------
    Metric(
        "stick_fraction",
        "–",
        "in contact",
        "Per brake: the share of in-contact ticks in which brake i holds (true |θ̇B_i| ≤ "
        "`stick_threshold_rad_per_s` while its lagged torque exceeds 1e-3 N·m). A diagnostic: which "
        "brake jams, on any device.",
        "diagnostic",
        per_brake=True,
    ),
    Metric(
        "brake_saturation_fraction",
        "–",
        "all",
        "Per brake: share of ticks whose command was clipped to `brake_max_torque_N_m`.",
        "diagnostic",
        per_brake=True,
        summary=False,
    ),
    Metric("sim_time_s", "s", "run", "Simulated time.", "run"),
    Metric("wall_time_s", "s", "run", "Wall-clock time of the control loop.", "run"),
)

BY_NAME = {m.name: m for m in METRICS}
NAMES = tuple(m.name for m in METRICS)
PER_BRAKE = tuple(m.name for m in METRICS if m.per_brake)
# NaN where the definition says so (no such tick, no path along the surface, no contact).
MAY_BE_NAN = (
    "approx_angle_deg_min",
    "approx_angle_deg_max",
    "alpha_mean",
    "surface_error_rms_m",
    "surface_error_out_max_m",
    "first_contact_speed_m_per_s",
    "chatter_rms_m_per_s",
    "stall_fraction",
    "travel_fraction",
    "force_error_rms_N",
)


def markdown() -> str:
    """The reference page docs/metrics.md."""
    lines = [
        "# Metrics: what each number is, of which signal, over which ticks",
        "",
        "Generated from `passive_haptic/analysis/metric_registry.py` by",
        "`python -m passive_haptic.analysis.metric_registry > docs/metrics.md`; do not edit by hand",
        "(a test compares this page with the registry). Every metric is computed after the run from",
        "the recorded signals (`passive_haptic/sim/recording.py`, one row per control tick k,",
        't_k = k Δt). "True" quantities come from the simulated state, "measured" ones from the',
        'encoders and the F/T sensor as the controller saw them. "In contact" means the tick\'s true',
        "penetration δ_k > 0. The criteria that judge a run from these metrics are in",
        "[criteria.md](criteria.md).",
        "",
    ]
    titles = {
        "display": "The display: force, surface, smoothness, freedom",
        "paper": "The paper's metrics (SPEC §7)",
        "diagnostic": "Diagnostics",
        "run": "The run",
    }
    for group, title in titles.items():
        lines += [f"## {title}", "", "| metric | unit | ticks | definition |", "|---|---|---|---|"]
        for m in METRICS:
            if m.group == group:
                name = f"`{m.name}`" + (" (per brake)" if m.per_brake else "")
                definition = m.definition.replace("|", "\\|")
                lines.append(f"| {name} | {m.unit} | {m.ticks} | {definition} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(), end="")
