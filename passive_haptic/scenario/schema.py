"""The scenario schema: every key, its type, unit, default and valid range.

One table serves the validator (`passive_haptic.scenario`) and the generated reference page
`docs/scenarios.md` (`python -m passive_haptic.scenario.schema > docs/scenarios.md`), so the two cannot
drift. Units ride in key names (SPEC §7).
"""

from __future__ import annotations

from typing import Any

from passive_haptic.analysis import metric_registry
from passive_haptic.scenario.keys import (  # noqa: F401 (re-exported: schema.Key etc.)
    FROM_MODEL,
    REQUIRED,
    Key,
    _k,
    section_type,
)

TOP = (
    _k("name", "str", doc="Scenario name, used in reports."),
    _k("description", "str", "", doc="Free text."),
    _k("duration_s", "float", doc="Simulated time.", low=0.0, high=600.0, low_open=True),
    _k("seed", "int", 0, doc="Seed of every random source (sensor noise).", low=0),
)

DEVICE = (
    _k(
        "model",
        "str",
        "coupled_tendon_arm/scene.xml",
        doc="MJCF scene: relative to `models/`, else to the working directory, or absolute.",
    ),
    _k("link1_length_m", "float", FROM_MODEL, doc="Link 1 length (base to elbow).", low=0.01, high=2.0),
    _k("link2_length_m", "float", FROM_MODEL, doc="Link 2 length (elbow to handle).", low=0.01, high=2.0),
    _k("base_m", "vec2", FROM_MODEL, doc="Base (joint 1) position in the world x-y plane."),
    _k(
        "reduction_ratio_1",
        "float",
        FROM_MODEL,
        doc="k1: brake 1 shaft turns per link 1 turn.",
        low=0.01,
        high=100.0,
    ),
    _k(
        "reduction_ratio_2",
        "float",
        FROM_MODEL,
        doc="k2: brake 2 shaft turns per turn of link 2's absolute angle.",
        low=0.01,
        high=100.0,
    ),
    # Masses below 0.1 g are not a device (and below ~1e-15 kg MuJoCo refuses to compile).
    _k("link1_mass_kg", "float", FROM_MODEL, doc="Link 1 mass.", low=1e-4, high=100.0),
    _k("link2_mass_kg", "float", FROM_MODEL, doc="Link 2 mass.", low=1e-4, high=100.0),
    _k("handle_mass_kg", "float", FROM_MODEL, doc="Handle and F/T sensor mass.", low=1e-4, high=100.0),
    _k(
        "brake_armature_kg_m2",
        "float",
        FROM_MODEL,
        doc="Brake rotor inertia on its shaft.",
        low=0.0,
        high=1.0,
    ),
    _k(
        "brake_max_torque_N_m",
        "float",
        1.0,
        doc="Brake torque limit (saturation).",
        low=0.0,
        high=1000.0,
        low_open=True,
    ),
    _k(
        "brake_response_time_s",
        "float",
        0.020,
        doc="The brake's response time, read as `brake_response_reading` says.",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    _k(
        "brake_response_reading",
        "str",
        "rise_10_90",
        doc="How the response time maps to the first-order lag's time constant τ: "
        "`rise_10_90` τ = t/ln 9, `settling_2pct` τ = t/ln 50, `time_constant` τ = t.",
        choices=("rise_10_90", "settling_2pct", "time_constant"),
    ),
    _k(
        "timestep_s",
        "float",
        FROM_MODEL,
        doc="Physics timestep; must divide the control period.",
        low=1e-6,
        high=0.01,
    ),
    _k("control_rate_hz", "float", 1000.0, doc="Brake control loop rate.", low=1.0, high=1e5),
    _k(
        "brake_friction_row",
        "str",
        "hard",
        doc="MuJoCo's friction row of the brake tendons (`device/model.py`): `hard` sets it "
        "for the timestep (time constant 2·dt/0.99, impedance 0.9999: a clamped brake stops "
        "its shaft within one step, like a brake); `soft` is MuJoCo's default row (0.02 s, "
        "impedance 0.9-0.95: a stuck brake slows its shaft like a 10 ms damper, what every "
        "result before the third round used); `model` keeps what the MJCF file says.",
        choices=("hard", "soft", "model"),
    ),
    _k(
        "noslip_iterations",
        "int",
        FROM_MODEL,
        doc="MuJoCo noslip iterations; 0 lets a stuck brake creep (SPEC §2 trap).",
        low=0,
        high=1000,
    ),
    _k("encoder_counts_per_rev", "int", 40000, doc="Brake shaft encoder resolution.", low=4, high=10**9),
    _k(
        "velocity_filter_hz",
        "float",
        50.0,
        doc="Cut-off of the first-order low-pass on the backward-difference shaft rate.",
        low=0.0,
        high=1e5,
        low_open=True,
    ),
    _k(
        "velocity_estimator",
        "str",
        "filtered_difference",
        doc="Shaft-rate estimator (`device/velocity.py`): `filtered_difference` (backward "
        "difference through the low-pass), `foaw` (first-order adaptive windowing) or "
        "`levant` (Levant's robust exact differentiator).",
        choices=("filtered_difference", "foaw", "levant"),
    ),
    _k(
        "velocity_foaw_band_counts",
        "float",
        1.0,
        doc="FOAW's noise band d in encoder counts (1: the quantum of a clean encoder).",
        low=0.0,
        high=1e6,
        low_open=True,
    ),
    _k(
        "velocity_foaw_max_window",
        "int",
        16,
        doc="FOAW's longest window, in control ticks.",
        low=1,
        high=1000,
    ),
    _k(
        "velocity_levant_accel_bound_rad_per_s2",
        "float",
        1000.0,
        doc="Levant's bound L on the shaft's angular acceleration.",
        low=0.0,
        high=1e9,
        low_open=True,
    ),
    _k(
        "velocity_noise_rad_per_s",
        "float",
        0.0,
        doc="Gaussian noise (std) added to each estimated brake shaft rate.",
        low=0.0,
        high=1e3,
    ),
    _k(
        "stick_threshold_rad_per_s",
        "float",
        0.05,
        doc="A brake shaft slower than this is in stick mode (passive constraint, Eq. 1b).",
        low=0.0,
        high=1e3,
        low_open=True,
    ),
    _k(
        "ft_noise_N",
        "float",
        0.05,
        doc="Gaussian noise (std, per axis) of the F/T sensor.",
        low=0.0,
        high=1e3,
    ),
    _k(
        "ft_bias_N", "vec2", [0.0, 0.0], doc="Constant bias of the F/T sensor (x, y), added before the noise."
    ),
)

WALL_KINDS = ("plane", "circle", "polygon")
WALL_SIDES = ("outside", "inside")
WALL = (
    _k("kind", "str", "plane", doc="Wall surface: a half-plane, a circle or a polygon.", choices=WALL_KINDS),
    _k("point_m", "vec2", [0.0, 0.225], doc="A point p0 on the wall surface.", applies_to=("plane",)),
    _k(
        "normal",
        "vec2",
        [0.0, -1.0],
        doc="Outward normal n (into free space); normalized.",
        applies_to=("plane",),
    ),
    _k(
        "angle_deg",
        "float",
        0.0,
        doc="The plane turned from the paper's wall (normal (0, −1)) by this angle, counter-clockwise: "
        "n = (sin θ, −cos θ), computed for you. Set `normal` or `angle_deg`, not both; with `normal` "
        "set, this holds the angle of that normal.",
        low=-180.0,
        high=180.0,
        applies_to=("plane",),
    ),
    _k(
        "stiffness_N_per_m",
        "float",
        1.0e7,
        doc="Wall stiffness k: Fd = k δ n.",
        low=0.0,
        high=1e12,
        low_open=True,
    ),
    _k(
        "update_rate_hz",
        "float",
        50.0,
        doc="Virtual-environment update rate (zero-order hold); must divide the control rate.",
        low=0.0,
        high=1e5,
        low_open=True,
    ),
    _k("center_m", "vec2", [0.11, 0.255], doc="Circle centre.", applies_to=("circle",)),
    _k(
        "radius_m",
        "float",
        0.03,
        doc="Circle radius.",
        low=0.0,
        high=10.0,
        low_open=True,
        applies_to=("circle",),
    ),
    _k(
        "vertices_m",
        "vec2s",
        [[0.09, 0.225], [0.13, 0.225], [0.13, 0.265], [0.09, 0.265]],
        doc="Polygon vertices, counter-clockwise, simple (no self-intersection), no repeats.",
        applies_to=("polygon",),
    ),
    _k(
        "side",
        "str",
        "outside",
        doc="`outside`: the shape is the wall (an obstacle; free space outside it); "
        "`inside`: the shape is the free space (a hole, a box, a channel).",
        choices=WALL_SIDES,
        applies_to=("circle", "polygon"),
    ),
    _k(
        "damping_N_s_per_m",
        "float",
        0.0,
        doc="Normal damping b while inside: F_n = max(0, k δ − b v_n).",
        low=0.0,
        high=1e9,
    ),
    _k(
        "friction_coefficient",
        "float",
        0.0,
        doc="Coulomb friction μ on the surface: −μ F_n t̂ against the tangential motion.",
        low=0.0,
        high=10.0,
    ),
    _k(
        "friction_regularization_m_per_s",
        "float",
        1e-3,
        doc="Tangential speed ε below which friction is viscous (−μ F_n v_t/ε): no stiction.",
        low=0.0,
        high=10.0,
        low_open=True,
    ),
)

OPERATOR_KINDS = ("slide", "pullout", "profile", "contour", "replay")
OPERATOR = (
    _k("kind", "str", doc="Scripted hand.", choices=OPERATOR_KINDS),
    _k("start_m", "vec2", [0.055, 0.215], doc="Handle start position."),
    _k(
        "max_force_N",
        "float",
        3.0,
        doc="Bound on the hand force magnitude.",
        low=0.0,
        high=1e3,
        low_open=True,
    ),
    _k(
        "stiffness_N_per_m",
        "float",
        300.0,
        doc="Hand impedance stiffness.",
        low=0.0,
        high=1e6,
        applies_to=("slide", "pullout", "contour", "replay"),
    ),
    _k("damping_N_s_per_m", "float", 20.0, doc="Hand impedance damping.", low=0.0, high=1e4),
    _k(
        "speed_m_per_s",
        "float",
        0.04,
        doc="Reference speed along the wall.",
        low=0.0,
        high=10.0,
        applies_to=("slide", "contour"),
    ),
    _k(
        "direction",
        "vec2",
        [1.0, 0.0],
        doc="Direction of travel, projected onto the wall.",
        applies_to=("slide",),
    ),
    _k(
        "depth_m",
        "float",
        0.005,
        doc="How far beyond the surface the reference runs.",
        low=0.0,
        high=1.0,
        applies_to=("slide", "pullout", "contour"),
    ),
    _k(
        "press_duration_s",
        "float",
        1.0,
        doc="Time spent pressing before withdrawing.",
        low=0.0,
        high=600.0,
        applies_to=("pullout",),
    ),
    _k(
        "withdraw_speed_m_per_s",
        "float",
        0.05,
        doc="Speed of the withdrawing reference.",
        low=0.0,
        high=10.0,
        low_open=True,
        applies_to=("pullout",),
    ),
    _k(
        "withdraw_distance_m",
        "float",
        0.03,
        doc="How far out of the wall the reference ends.",
        low=0.0,
        high=1.0,
        applies_to=("pullout",),
    ),
    _k("times_s", "floats", [0.0, 1.0], doc="Profile breakpoints (increasing).", applies_to=("profile",)),
    _k(
        "force_N",
        "vec2s",
        [[0.0, 0.0], [0.0, 0.0]],
        doc="Hand force at each breakpoint, linear in between, held after the last.",
        applies_to=("profile",),
    ),
    _k(
        "sense",
        "str",
        "ccw",
        doc="Contour direction about the shape: counter-clockwise or "
        "clockwise (on a plane, ccw is the normal turned +90°: +x on the paper's wall).",
        choices=("ccw", "cw"),
        applies_to=("contour",),
    ),
    _k(
        "file",
        "str",
        "",
        doc="CSV to replay, relative to the scenario file: columns "
        "`t_s, x_m, y_m` (reference path) or `t_s, fx_N, fy_N` (hand force).",
        applies_to=("replay",),
    ),
)

CONTROLLER = (
    _k(
        "kind",
        "str",
        "none",
        doc="Controller name: a built-in (`none`, `tdpc`, `direct`, "
        "`indirect`) or one registered under `passive_haptic.control.controllers`.",
    ),
    _k(
        "alpha_rate_limit",
        "float",
        0.01,
        doc="Largest change of α per `alpha_rate_limit_period` (paper §5.2: 0.01).",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    _k(
        "alpha_rate_limit_period",
        "str",
        "control_tick",
        doc="The period the rate limit is per: one control tick or one brake response time.",
        choices=("control_tick", "brake_response"),
    ),
    _k(
        "alpha_rate_limit_mode",
        "str",
        "symmetric",
        doc="`symmetric`: |Δα| ≤ limit both ways; `increase_only`: decreases act at once; "
        "`relative`: |Δ ln α| ≤ ln(1 + limit), α ≥ 1e-7.",
        choices=("symmetric", "increase_only", "relative"),
    ),
    _k(
        "alpha_reset",
        "str",
        "rate_limited",
        doc="Whether Eq. 24's (and Eq. 14's) `else 1` goes through the rate limit or is immediate.",
        choices=("rate_limited", "immediate"),
    ),
    _k(
        "direct_reading",
        "str",
        "ours",
        doc="`ours`: Eq. 14 unless moving inward faster than `inward_threshold_m_per_s` "
        "(stick included); `literal`: Eq. 14 only when Fd·v > 0.",
        choices=("ours", "literal"),
    ),
    _k(
        "inward_threshold_m_per_s",
        "float",
        0.002,
        doc="Inward normal speed above which `direct` (ours) uses α = 1.",
        low=0.0,
        high=10.0,
    ),
    _k(
        "K",
        "float",
        1.0,
        unit="W·J",
        doc="Indirect gain of Eq. 23, W·J (no value in the paper).",
        low=0.0,
        high=1e12,
        low_open=True,
    ),
    _k("W0_J", "float", 0.0, doc="Initial energy W0 of the controllers' own observers.", low=-1e6, high=1e6),
)

SECTIONS: dict[str, tuple[Key, ...]] = {
    "": TOP,
    "device": DEVICE,
    "wall": WALL,
    "operator": OPERATOR,
    "controller": CONTROLLER,
}

# Metric names (SPEC §7), fixed: the [expect] tables bound them, the analysis layer computes them.
# The metric names come from the registry (`analysis/metric_registry.py`, one source).
METRIC_NAMES = tuple(n for n in metric_registry.NAMES if n != "brake_saturation_fraction")
EXTRA_METRICS = ("brake_saturation_fraction",)
PER_BRAKE = metric_registry.PER_BRAKE  # lists in brake order
MAX_BRAKES = 8  # per-brake bounds are named `<metric>_brake1` … `<metric>_brake8`
BOUNDABLE_METRICS = tuple(
    [m for m in METRIC_NAMES + EXTRA_METRICS if m not in PER_BRAKE]
    + [f"{m}_brake{i}" for m in PER_BRAKE for i in range(1, MAX_BRAKES + 1)]
)

REQUIRED_SECTIONS = ("wall", "operator")
MAX_TICKS = 5_000_000  # recorded rows of one run (one float64 row per control tick, ~1.5 GB)


def markdown() -> str:
    """Renders the reference page docs/scenarios.md from the schema."""
    lines = [
        "# Scenario file reference",
        "",
        "Generated from `passive_haptic/schema.py` by `python -m passive_haptic.scenario.schema`; do not",
        "edit by hand (a test compares this page with the schema). Scenario files are TOML;",
        "unknown keys, wrong types and out-of-range values are errors that name the file and key.",
        "",
    ]
    titles = {
        "": "Top level",
        "device": "[device]",
        "wall": "[wall]",
        "operator": "[operator]",
        "controller": "[controller]",
    }
    for section, keys in SECTIONS.items():
        req = " (required section)" if section in REQUIRED_SECTIONS else ""
        lines += [
            f"## {titles[section]}{req}",
            "",
            "| key | type | unit | default | valid | meaning |",
            "|---|---|---|---|---|---|",
        ]
        for key in keys:
            default = (
                "required"
                if key.default is REQUIRED
                else "the model's"
                if key.default is FROM_MODEL
                else f"`{_toml(key.default)}`"
            )
            doc = key.doc
            if key.applies_to:
                doc += f" ({', '.join(key.applies_to)} only)"
            lines.append(
                f"| `{key.name}` | {key.kind} | {key.unit_text()} | {default} | {key.range_text()} | {doc} |"
            )
        lines.append("")
    lines += [
        "## [expect] (optional)",
        "",
        "Bounds on metrics, checked by `passive-haptic check`: `metric = { min = A, max = B }`",
        "(either bound may be left out). `[expect]` applies to every controller the file names;",
        "`[expect.KIND]` to controller KIND only, and naming a controller there makes `check` run",
        "it. With no `[expect.KIND]` table, `check` runs the `[controller]` kind. Metric names are",
        "those of `passive_haptic.analysis.metrics.METRIC_NAMES`; `stick_fraction` is bounded per brake as",
        "`stick_fraction_brake1`, `stick_fraction_brake2`.",
        "",
        "Keys whose default is \"the model's\" take the value in the scenario's MJCF model file",
        "(for the shipped device: `models/coupled_tendon_arm/README.md`); setting one edits the",
        "model tree before it is compiled, so the model stays the single source of the geometry",
        "and of the coupling matrix C.",
        "",
        "Cross-key rules: the control period must be a whole number of physics timesteps; the",
        "virtual-environment period a whole number of control periods; a run lasts at least one",
        f"control period and at most {MAX_TICKS:,} control ticks (`duration_s` × `control_rate_hz`);",
        "the wall normal must not be zero; the handle start must be reachable by the arm (strictly",
        "inside its annulus) and outside the wall; the model file must exist; a `slide` direction",
        "must not be normal to the wall; a `profile`'s `times_s` must increase strictly and match",
        "`force_N` in length. Messages name the file and the key; exit code 2.",
        "",
    ]
    return "\n".join(lines)


def _toml(value: Any) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


if __name__ == "__main__":
    print(markdown(), end="")
