"""The typed scenario model: one frozen dataclass per section, the one source of every key.

Each field is one scenario key: its annotation is the key's type (mypy checks every
`scenario.<section>.<key>` read against it) and its metadata (`key(...)`) holds the rest: the
doc line, the default, the valid range and the kinds it applies to. `keys_of(cls)` turns a
class into its `Key`s (the kind from the annotation: `float`, `int`, `str`, a `Literal` of
strings, `Vec2`, `Floats`, `Vec2s`), from which the validator (`loader.py`), the JSON Schema
(`json_schema.py`, `passive-haptic schema`) and the reference page `docs/scenarios.md`
(`python -m passive_haptic.config.schema`) are built, so none of them can drift from the types.

Keys whose default is `FROM_MODEL` are typed by their value after loading: the loader fills
them from the compiled MJCF model before it builds the section.
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from dataclasses import field
from typing import Any, Literal

from passive_haptic.config.keys import _PY_TYPES, FROM_MODEL, REQUIRED, Key

Vec2 = tuple[float, float]
"""A point or vector [x, y] (TOML: an array of two numbers)."""
Floats = tuple[float, ...]
"""A non-empty array of numbers."""
Vec2s = tuple[tuple[float, float], ...]
"""A non-empty array of [x, y] pairs."""

WallKind = Literal["plane", "circle", "polygon"]
WallSide = Literal["outside", "inside"]
OperatorKind = Literal["slide", "pullout", "profile", "contour", "replay"]

_SPEC = "passive_haptic.config.key"  # the metadata entry `key` writes


def key(
    doc: str,
    default: Any = REQUIRED,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    applies_to: tuple[str, ...] = (),
    unit: str = "",
) -> dict[str, Any]:
    """The metadata of one key's field: `field(metadata=key(...))`.

    Args:
      doc: one line for the reference page.
      default: the value used when the key is absent (TOML form: lists for vectors), REQUIRED,
        or FROM_MODEL (the scenario's MJCF model's value).
      low, high: inclusive bounds for numbers (None: unbounded); `low_open`: the lower bound is
        exclusive.
      applies_to: the section kinds that use the key (empty: all).
      unit: the unit for the reference page; empty: read from the name's suffix.
    """
    spec = dict(
        doc=doc, default=default, low=low, high=high, low_open=low_open, applies_to=applies_to, unit=unit
    )
    return {_SPEC: spec}


class _SharedWhenCopied:
    """A frozen section of immutable values: its deep copy is itself, so a run's snapshot
    (`Core.snapshot`) shares the scenario's sections instead of copying them (~2 ms a restore)."""

    def __deepcopy__(self, memo: dict[int, Any]) -> Any:
        return self


@dataclasses.dataclass(frozen=True)
class TopLevel:
    """The top-level keys of a scenario file (`Scenario` inherits them).

    Attributes: one per key, documented in the key's metadata (`docs/scenarios.md`).
    """

    name: str = field(metadata=key("Scenario name, used in reports."))
    description: str = field(metadata=key("Free text.", ""))
    duration_s: float = field(metadata=key("Simulated time.", low=0.0, high=600.0, low_open=True))
    seed: int = field(metadata=key("Seed of every random source (sensor noise).", 0, low=0))


@dataclasses.dataclass(frozen=True)
class DeviceSection(_SharedWhenCopied):
    """[device]: the model file, brakes, sensors and rates.

    Keys whose default is the model's (`FROM_MODEL`) hold the compiled model's value once
    loaded. Attributes: one per key, documented in the key's metadata (`docs/scenarios.md`).
    """

    model: str = field(
        metadata=key(
            "MJCF scene: relative to `models/`, else to the working directory, or absolute.",
            "coupled_tendon_arm/scene.xml",
        )
    )
    link1_length_m: float = field(
        metadata=key("Link 1 length (base to elbow).", FROM_MODEL, low=0.01, high=2.0)
    )
    link2_length_m: float = field(
        metadata=key("Link 2 length (elbow to handle).", FROM_MODEL, low=0.01, high=2.0)
    )
    base_m: Vec2 = field(metadata=key("Base (joint 1) position in the world x-y plane.", FROM_MODEL))
    reduction_ratio_1: float = field(
        metadata=key("k1: brake 1 shaft turns per link 1 turn.", FROM_MODEL, low=0.01, high=100.0)
    )
    reduction_ratio_2: float = field(
        metadata=key(
            "k2: brake 2 shaft turns per turn of link 2's absolute angle.", FROM_MODEL, low=0.01, high=100.0
        )
    )
    # Masses below 0.1 g are not a device (and below ~1e-15 kg MuJoCo refuses to compile).
    link1_mass_kg: float = field(metadata=key("Link 1 mass.", FROM_MODEL, low=1e-4, high=100.0))
    link2_mass_kg: float = field(metadata=key("Link 2 mass.", FROM_MODEL, low=1e-4, high=100.0))
    handle_mass_kg: float = field(
        metadata=key("Handle and F/T sensor mass.", FROM_MODEL, low=1e-4, high=100.0)
    )
    brake_armature_kg_m2: float = field(
        metadata=key("Brake rotor inertia on its shaft.", FROM_MODEL, low=0.0, high=1.0)
    )
    brake_max_torque_N_m: float = field(
        metadata=key("Brake torque limit (saturation).", 1.0, low=0.0, high=1000.0, low_open=True)
    )
    brake_response_time_s: float = field(
        metadata=key(
            "The brake's response time, read as `brake_response_reading` says.",
            0.02,
            low=0.0,
            high=1.0,
            low_open=True,
        )
    )
    brake_response_reading: Literal["rise_10_90", "settling_2pct", "time_constant"] = field(
        metadata=key(
            "How the response time maps to the first-order lag's time constant τ: `rise_10_90` τ = t/ln 9,"
            " `settling_2pct` τ = t/ln 50, `time_constant` τ = t.",
            "rise_10_90",
        )
    )
    timestep_s: float = field(
        metadata=key("Physics timestep; must divide the control period.", FROM_MODEL, low=1e-6, high=0.01)
    )
    control_rate_hz: float = field(metadata=key("Brake control loop rate.", 1000.0, low=1.0, high=1e5))
    brake_friction_row: Literal["hard", "soft", "model"] = field(
        metadata=key(
            "MuJoCo's friction row of the brake tendons (`passive_haptic/device/model.py`): `hard` sets it"
            " for the timestep (time constant 2·dt/0.99, impedance 0.9999: a clamped brake stops its shaft"
            " within one step, like a brake); `soft` is MuJoCo's default row (0.02 s, impedance 0.9-0.95: "
            "a stuck brake slows its shaft like a 10 ms damper, what every result before the third round "
            "used); `model` keeps what the MJCF file says.",
            "hard",
        )
    )
    noslip_iterations: int = field(
        metadata=key(
            "MuJoCo noslip iterations; 0 lets a stuck brake creep (SPEC §2 trap).",
            FROM_MODEL,
            low=0,
            high=1000,
        )
    )
    encoder_counts_per_rev: int = field(
        metadata=key("Brake shaft encoder resolution.", 40000, low=4, high=10**9)
    )
    velocity_filter_hz: float = field(
        metadata=key(
            "Cut-off of the first-order low-pass on the backward-difference shaft rate.",
            50.0,
            low=0.0,
            high=1e5,
            low_open=True,
        )
    )
    velocity_estimator: Literal["filtered_difference", "foaw", "levant"] = field(
        metadata=key(
            "Shaft-rate estimator (`passive_haptic/device/velocity.py`): `filtered_difference` (backward "
            "difference through the low-pass), `foaw` (first-order adaptive windowing) or `levant` "
            "(Levant's robust exact differentiator).",
            "filtered_difference",
        )
    )
    velocity_foaw_band_counts: float = field(
        metadata=key(
            "FOAW's noise band d in encoder counts (1: the quantum of a clean encoder).",
            1.0,
            low=0.0,
            high=1e6,
            low_open=True,
        )
    )
    velocity_foaw_max_window: int = field(
        metadata=key("FOAW's longest window, in control ticks.", 16, low=1, high=1000)
    )
    velocity_levant_accel_bound_rad_per_s2: float = field(
        metadata=key(
            "Levant's bound L on the shaft's angular acceleration.", 1000.0, low=0.0, high=1e9, low_open=True
        )
    )
    velocity_noise_rad_per_s: float = field(
        metadata=key(
            "Gaussian noise (std) added to each estimated brake shaft rate.", 0.0, low=0.0, high=1000.0
        )
    )
    stick_threshold_rad_per_s: float = field(
        metadata=key(
            "A brake shaft slower than this is in stick mode (passive constraint, Eq. 1b).",
            0.05,
            low=0.0,
            high=1000.0,
            low_open=True,
        )
    )
    ft_noise_N: float = field(
        metadata=key("Gaussian noise (std, per axis) of the F/T sensor.", 0.05, low=0.0, high=1000.0)
    )
    ft_bias_N: Vec2 = field(
        metadata=key("Constant bias of the F/T sensor (x, y), added before the noise.", [0.0, 0.0])
    )


@dataclasses.dataclass(frozen=True)
class WallSection(_SharedWhenCopied):
    """[wall]: the virtual wall, its kind (`WallKind`) and geometry.

    Every kind's keys are present (the other kinds' hold their defaults; the loader refuses a
    key set for another kind). The normal is normalized and `angle_deg` is its angle.
    Attributes: one per key, documented in the key's metadata (`docs/scenarios.md`).
    """

    kind: WallKind = field(metadata=key("Wall surface: a half-plane, a circle or a polygon.", "plane"))
    point_m: Vec2 = field(
        metadata=key("A point p0 on the wall surface.", [0.0, 0.225], applies_to=("plane",))
    )
    normal: Vec2 = field(
        metadata=key("Outward normal n (into free space); normalized.", [0.0, -1.0], applies_to=("plane",))
    )
    angle_deg: float = field(
        metadata=key(
            "The plane turned from the paper's wall (normal (0, −1)) by this angle, counter-clockwise: n ="
            " (sin θ, −cos θ), computed for you. Set `normal` or `angle_deg`, not both; with `normal` set,"
            " this holds the angle of that normal.",
            0.0,
            low=-180.0,
            high=180.0,
            applies_to=("plane",),
        )
    )
    stiffness_N_per_m: float = field(
        metadata=key("Wall stiffness k: Fd = k δ n.", 1.0e7, low=0.0, high=1e12, low_open=True)
    )
    update_rate_hz: float = field(
        metadata=key(
            "Virtual-environment update rate (zero-order hold); must divide the control rate.",
            50.0,
            low=0.0,
            high=1e5,
            low_open=True,
        )
    )
    center_m: Vec2 = field(metadata=key("Circle centre.", [0.11, 0.255], applies_to=("circle",)))
    radius_m: float = field(
        metadata=key("Circle radius.", 0.03, low=0.0, high=10.0, low_open=True, applies_to=("circle",))
    )
    vertices_m: Vec2s = field(
        metadata=key(
            "Polygon vertices, counter-clockwise, simple (no self-intersection), no repeats.",
            [[0.09, 0.225], [0.13, 0.225], [0.13, 0.265], [0.09, 0.265]],
            applies_to=("polygon",),
        )
    )
    side: WallSide = field(
        metadata=key(
            "`outside`: the shape is the wall (an obstacle; free space outside it); `inside`: the shape is"
            " the free space (a hole, a box, a channel).",
            "outside",
            applies_to=("circle", "polygon"),
        )
    )
    damping_N_s_per_m: float = field(
        metadata=key("Normal damping b while inside: F_n = max(0, k δ − b v_n).", 0.0, low=0.0, high=1e9)
    )
    friction_coefficient: float = field(
        metadata=key(
            "Coulomb friction μ on the surface: −μ F_n t̂ against the tangential motion.",
            0.0,
            low=0.0,
            high=10.0,
        )
    )
    friction_regularization_m_per_s: float = field(
        metadata=key(
            "Tangential speed ε below which friction is viscous (−μ F_n v_t/ε): no stiction.",
            0.001,
            low=0.0,
            high=10.0,
            low_open=True,
        )
    )


@dataclasses.dataclass(frozen=True)
class OperatorSection(_SharedWhenCopied):
    """[operator]: the scripted hand, its kind (`OperatorKind`) and keys.

    Every kind's keys are present (the other kinds' hold their defaults; the loader refuses a
    key set for another kind). Attributes: one per key, documented in the key's metadata
    (`docs/scenarios.md`).
    """

    kind: OperatorKind = field(metadata=key("Scripted hand."))
    start_m: Vec2 = field(metadata=key("Handle start position.", [0.055, 0.215]))
    max_force_N: float = field(
        metadata=key("Bound on the hand force magnitude.", 3.0, low=0.0, high=1000.0, low_open=True)
    )
    stiffness_N_per_m: float = field(
        metadata=key(
            "Hand impedance stiffness.",
            300.0,
            low=0.0,
            high=1e6,
            applies_to=("slide", "pullout", "contour", "replay"),
        )
    )
    damping_N_s_per_m: float = field(metadata=key("Hand impedance damping.", 20.0, low=0.0, high=10000.0))
    speed_m_per_s: float = field(
        metadata=key(
            "Reference speed along the wall.", 0.04, low=0.0, high=10.0, applies_to=("slide", "contour")
        )
    )
    direction: Vec2 = field(
        metadata=key("Direction of travel, projected onto the wall.", [1.0, 0.0], applies_to=("slide",))
    )
    depth_m: float = field(
        metadata=key(
            "How far beyond the surface the reference runs.",
            0.005,
            low=0.0,
            high=1.0,
            applies_to=("slide", "pullout", "contour"),
        )
    )
    press_duration_s: float = field(
        metadata=key(
            "Time spent pressing before withdrawing.", 1.0, low=0.0, high=600.0, applies_to=("pullout",)
        )
    )
    withdraw_speed_m_per_s: float = field(
        metadata=key(
            "Speed of the withdrawing reference.",
            0.05,
            low=0.0,
            high=10.0,
            low_open=True,
            applies_to=("pullout",),
        )
    )
    withdraw_distance_m: float = field(
        metadata=key(
            "How far out of the wall the reference ends.", 0.03, low=0.0, high=1.0, applies_to=("pullout",)
        )
    )
    times_s: Floats = field(
        metadata=key("Profile breakpoints (increasing).", [0.0, 1.0], applies_to=("profile",))
    )
    force_N: Vec2s = field(
        metadata=key(
            "Hand force at each breakpoint, linear in between, held after the last.",
            [[0.0, 0.0], [0.0, 0.0]],
            applies_to=("profile",),
        )
    )
    sense: Literal["ccw", "cw"] = field(
        metadata=key(
            "Contour direction about the shape: counter-clockwise or clockwise (on a plane, ccw is the "
            "normal turned +90°: +x on the paper's wall).",
            "ccw",
            applies_to=("contour",),
        )
    )
    file: str = field(
        metadata=key(
            "CSV to replay, relative to the scenario file: columns `t_s, x_m, y_m` (reference path) or "
            "`t_s, fx_N, fy_N` (hand force).",
            "",
            applies_to=("replay",),
        )
    )


@dataclasses.dataclass(frozen=True)
class ControllerSection(_SharedWhenCopied):
    """[controller]: the controller's name and the built-in laws' parameters.

    A loaded scenario's section is a subclass with one more field per key that registered
    controllers declare (`PARAMETERS`, `with_parameters`). Attributes: one per key, documented
    in the key's metadata (`docs/scenarios.md`).
    """

    kind: str = field(
        metadata=key(
            "Controller name: a built-in (`none`, `tdpc`, `direct`, `indirect`) or one registered under "
            "`passive_haptic.control.controllers`.",
            "none",
        )
    )
    alpha_rate_limit: float = field(
        metadata=key(
            "Largest change of α per `alpha_rate_limit_period` (paper §5.2: 0.01).",
            0.01,
            low=0.0,
            high=1.0,
            low_open=True,
        )
    )
    alpha_rate_limit_period: Literal["control_tick", "brake_response"] = field(
        metadata=key(
            "The period the rate limit is per: one control tick or one brake response time.", "control_tick"
        )
    )
    alpha_rate_limit_mode: Literal["symmetric", "increase_only", "relative"] = field(
        metadata=key(
            "`symmetric`: |Δα| ≤ limit both ways; `increase_only`: decreases act at once; `relative`: |Δ "
            "ln α| ≤ ln(1 + limit), α ≥ 1e-7.",
            "symmetric",
        )
    )
    alpha_reset: Literal["rate_limited", "immediate"] = field(
        metadata=key(
            "Whether Eq. 24's (and Eq. 14's) `else 1` goes through the rate limit or is immediate.",
            "rate_limited",
        )
    )
    direct_reading: Literal["ours", "literal"] = field(
        metadata=key(
            "`ours`: Eq. 14 unless moving inward faster than `inward_threshold_m_per_s` (stick included); "
            "`literal`: Eq. 14 only when Fd·v > 0.",
            "ours",
        )
    )
    inward_threshold_m_per_s: float = field(
        metadata=key("Inward normal speed above which `direct` (ours) uses α = 1.", 0.002, low=0.0, high=10.0)
    )
    K: float = field(
        metadata=key(
            "Indirect gain of Eq. 23, W·J (no value in the paper).",
            1.0,
            low=0.0,
            high=1e12,
            low_open=True,
            unit="W·J",
        )
    )
    W0_J: float = field(
        metadata=key("Initial energy W0 of the controllers' own observers.", 0.0, low=-1e6, high=1e6)
    )


SECTION_CLASSES: dict[str, type] = {
    "": TopLevel,
    "device": DeviceSection,
    "wall": WallSection,
    "operator": OperatorSection,
    "controller": ControllerSection,
}
"""Each section's class, by the section's TOML name ("" for the top level)."""

_KINDS: dict[Any, str] = {
    float: "float",
    int: "int",
    bool: "bool",
    str: "str",
    Vec2: "vec2",
    Floats: "floats",
    Vec2s: "vec2s",
}


def _kind_of(owner: str, hint: Any) -> tuple[str, tuple[str, ...]]:
    """A field annotation as a `Key` kind and its string choices (from a `Literal`)."""
    if typing.get_origin(hint) is Literal:
        choices = typing.get_args(hint)
        if not all(isinstance(c, str) for c in choices):
            raise TypeError(f"{owner}: a Literal key takes strings, got {choices!r}")
        return "str", choices
    try:
        return _KINDS[hint], ()
    except (KeyError, TypeError):
        raise TypeError(f"{owner}: no scenario key kind for the annotation {hint!r}") from None


@functools.cache
def keys_of(cls: type) -> tuple[Key, ...]:
    """The `Key`s of a section class, in field order (fields without `key` metadata skipped).

    Raises:
      TypeError: a key's annotation is not one of the kinds a scenario key can have.
    """
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        spec = f.metadata.get(_SPEC)
        if spec is None:
            continue
        kind, choices = _kind_of(f"{cls.__name__}.{f.name}", hints[f.name])
        out.append(Key(f.name, kind, choices=choices, **spec))
    return tuple(out)


_WITH_PARAMETERS: dict[tuple[tuple[str, str], ...], type[ControllerSection]] = {}


def with_parameters(extra: tuple[Key, ...]) -> type[ControllerSection]:
    """`ControllerSection` with one more field per key registered controllers declare.

    The extra keys' types are those of their kind (`Key.kind`); mypy sees the base class, so
    a controller reads its own parameters through its `params` (typed `Any`). Instances pickle
    by their keys (sweeps send scenarios to worker processes).
    """
    if not extra:
        return ControllerSection
    cache_key = tuple((k.name, k.kind) for k in extra)
    cached = _WITH_PARAMETERS.get(cache_key)
    if cached is not None:
        return cached
    fields = [(k.name, _PY_TYPES[k.kind], field(metadata={"key": k})) for k in extra]

    def __reduce__(self: ControllerSection) -> tuple[Any, ...]:
        values = tuple(getattr(self, f.name) for f in dataclasses.fields(self))
        return _rebuild_controller, (extra, values)

    cls = dataclasses.make_dataclass(
        "ControllerSection",
        fields,
        bases=(ControllerSection,),
        frozen=True,
        namespace={"__reduce__": __reduce__, "__doc__": ControllerSection.__doc__},
    )
    cls.__module__ = __name__
    _WITH_PARAMETERS[cache_key] = cls
    return cls


def _rebuild_controller(extra: tuple[Key, ...], values: tuple[Any, ...]) -> ControllerSection:
    return with_parameters(extra)(*values)
