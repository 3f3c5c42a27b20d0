"""Scenario files: TOML in, a validated `Scenario` out.

Every check runs before anything is simulated, and every failure raises `ScenarioError` with a
message that names the file, the key and what was expected. The keys, types, defaults and ranges
live in `passive_haptic.config.schema`.

Validation and resolution are two steps. Validation (this module) checks the document on its
own: keys, types, ranges, the rules between keys, the wall's geometry and the operator; it
compiles no model and imports no controller. Resolution needs the layers above: the [device]
values the file leaves to the model (read from the compiled model), the controller kind and the
keys registered controllers declare, the [expect.KIND] tables' controller names, and the
device's workspace. A `Resolver` (`passive_haptic.sim.resolution`, the setup of a run) passed to
`load` / `from_dict` does those during the same pass; a `Scenario` remembers its resolver, so
`with_overrides` re-resolves. `passive_haptic.load_scenario` and every run resolve; a scenario
validated alone (`resolver=None`) holds None for the model's values and keeps unknown
[controller] keys for the resolver (in `document`).
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import hashlib
import math
import pathlib
import tomllib
from typing import Any, Mapping, Protocol

from passive_haptic.config import schema
from passive_haptic.config.sections import (
    ControllerSection,
    DeviceSection,
    OperatorSection,
    TopLevel,
    WallSection,
    with_parameters,
)
from passive_haptic import resources
from passive_haptic.world import hand, walls
from passive_haptic.errors import ScenarioError


class Resolver(Protocol):
    """What resolution supplies to `from_dict` (implemented by `passive_haptic.sim.resolution`).

    Every method raises `ScenarioError` with a message naming the file and the key.
    """

    def controller_keys(self, raw: Mapping[str, Any], source: str) -> tuple[schema.Key, ...]:
        """The extra [controller] keys registered controllers declare; checks `kind` exists."""
        ...

    def controller_names(self) -> list[str]:
        """The registered controller kinds (for [expect.KIND] tables)."""
        ...

    def model_values(self, device_values: dict, device_set: frozenset, source: str) -> dict:
        """The [device] values the model supplies (the keys in `device_set` applied)."""
        ...

    def check(self, scenario: "Scenario") -> None:
        """The checks that need the compiled device (the workspace)."""
        ...


@dataclasses.dataclass(frozen=True)
class Scenario(TopLevel):
    """A validated, immutable scenario.

    Attributes:
      name, description, duration_s, seed: top-level keys (`sections.TopLevel`).
      device, wall, operator, controller: the typed, frozen sections (`sections.DeviceSection`
        etc.), one field per key, defaults filled in, vectors as tuples of floats, the wall
        normal normalized. [device] keys whose default is the model's hold the compiled
        model's value; [controller] has a field more per key registered controllers declare.
      expect: {controller kind or "*": {metric: {"min": x, "max": y}}}.
      source: the file (or "<dict>") the scenario came from, for messages.
      document: the raw TOML document, for overrides (sweeps) and re-validation.
      device_keys_set: the [device] keys the document itself sets (the model supplies the rest);
        the device layer edits the model tree for these only.
      source_sha256: the SHA-256 (hex) of the scenario file's bytes as `load` read them; None
        for a scenario built from a dict. Overrides keep it: it names the file they started from.
      overrides: the `with_overrides` values applied since the file, as (dotted key, value)
        pairs in the order first given (a later value of a key replaces the earlier one).
      resolver: the `Resolver` the scenario was resolved with, None if only validated (module
        docstring); `with_overrides` uses it again.
    """

    device: DeviceSection
    wall: WallSection
    operator: OperatorSection
    controller: ControllerSection
    expect: dict[str, dict[str, dict[str, float]]]
    source: str
    document: dict[str, Any]
    device_keys_set: frozenset[str] = frozenset()
    source_sha256: str | None = None
    overrides: tuple[tuple[str, Any], ...] = ()
    resolver: Resolver | None = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def resolved(self) -> bool:
        """Whether the model's [device] values, the controller keys and the workspace are in."""
        return self.resolver is not None

    @property
    def control_period_s(self) -> float:
        return 1.0 / self.device.control_rate_hz

    @property
    def substeps(self) -> int:
        if self.device.timestep_s is None:
            raise ScenarioError(
                f"{self.source}: 'device.timestep_s' is the model's and this scenario is only "
                "validated: resolve it first (`passive_haptic.load_scenario`, `sim.resolution.resolve`)"
            )
        return int(round(self.control_period_s / self.device.timestep_s))

    @property
    def ticks_per_update(self) -> int:
        return int(round(self.device.control_rate_hz / self.wall.update_rate_hz))

    @property
    def n_ticks(self) -> int:
        return int(round(self.duration_s * self.device.control_rate_hz))

    @property
    def model_path(self) -> pathlib.Path:
        return model_path(self.device.model)

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario":
        """Returns a new, re-validated scenario with dotted keys replaced.

        The new scenario keeps `source_sha256` and adds `overrides` to its own `overrides`
        (what `output.provenance` reports).

        Args:
          overrides: e.g. {"wall.update_rate_hz": 20, "controller.kind": "direct"}.
        """
        doc = copy.deepcopy(self.document)
        for dotted, value in overrides.items():
            parts = dotted.split(".")
            node = doc
            for part in parts[:-1]:
                node = node.setdefault(part, {})
                if not isinstance(node, dict):
                    raise ScenarioError(f"{self.source}: override '{dotted}': '{part}' is not a table")
            node[parts[-1]] = value
            # A plane's orientation is one thing: overriding one spelling replaces the other.
            exclusive = {"wall.angle_deg": "normal", "wall.normal": "angle_deg"}
            if dotted in exclusive and f"wall.{exclusive[dotted]}" not in overrides:
                doc.get("wall", {}).pop(exclusive[dotted], None)
        applied = dict(self.overrides) | {k: copy.deepcopy(v) for k, v in overrides.items()}
        return dataclasses.replace(
            from_dict(doc, self.source, self.resolver),
            source_sha256=self.source_sha256,
            overrides=tuple(applied.items()),
        )


def load(path: str | pathlib.Path, resolver: Resolver | None = None) -> Scenario:
    """Reads and validates a scenario file (and resolves it, given a `Resolver`).

    Raises:
      ScenarioError: the file is missing, is not valid TOML, or fails validation.
    """
    path = resources.resolve_scenario(path)
    try:
        data = path.read_bytes()
        # Decoded as `read_text` would (universal newlines), from the bytes that are hashed.
        text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as err:
        raise ScenarioError(f"{path}: cannot read scenario file ({err.__class__.__name__})") from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        detail = str(err)
        if "(at end of document)" in detail:  # e.g. an unclosed array: name the last line
            last = len(text.rstrip().splitlines()) or 1
            detail = detail.replace("(at end of document)", f"(at end of document, line {last})")
        raise ScenarioError(f"{path}: malformed TOML: {detail}") from None
    scenario = from_dict(document, str(path), resolver)
    return dataclasses.replace(scenario, source_sha256=hashlib.sha256(data).hexdigest())


def from_dict(
    document: Mapping[str, Any], source: str = "<dict>", resolver: Resolver | None = None
) -> Scenario:
    """Validates a scenario given as a parsed TOML document (and resolves it, given a `Resolver`)."""
    if not isinstance(document, Mapping):
        raise ScenarioError(f"{source}: a scenario must be a table")
    document = copy.deepcopy(dict(document))
    known_sections = set(schema.SECTIONS) - {""} | {"expect"}
    top_keys = {k.name for k in schema.TOP}
    for key, value in document.items():
        if key in top_keys or key in known_sections:
            continue
        raise ScenarioError(_unknown(source, key, sorted(top_keys | known_sections)))
    for section in schema.REQUIRED_SECTIONS:
        if section not in document:
            raise ScenarioError(f"{source}: missing required table [{section}]")

    top = _section(document, "", schema.TOP, source)
    sections = {}
    for section in ("device", "wall", "operator", "controller"):
        raw = document.get(section, {})
        if not isinstance(raw, Mapping):
            raise ScenarioError(f"{source}: '{section}' must be a table [{section}]")
        keys = schema.SECTIONS[section]
        deferred = False
        if section == "controller":  # the registered controllers' keys: resolution's
            keys = keys + (resolver.controller_keys(raw, source) if resolver else ())
            deferred = resolver is None
        sections[section] = (keys, _section(raw, section, keys, source, deferred))

    _check_kind_keys(
        document.get("operator", {}), "operator", schema.OPERATOR, sections["operator"][1]["kind"], source
    )
    _check_kind_keys(document.get("wall", {}), "wall", schema.WALL, sections["wall"][1]["kind"], source)
    wall = sections["wall"][1]
    given = document.get("wall", {})
    if "angle_deg" in given and "normal" in given:
        raise ScenarioError(
            f"{source}: 'wall.angle_deg' and 'wall.normal' both set: give one (the normal is "
            "computed from the angle as (sin θ, −cos θ))"
        )
    if "angle_deg" in given:
        theta = math.radians(wall["angle_deg"])
        wall["normal"] = (math.sin(theta), -math.cos(theta))
    nx, ny = wall["normal"]
    norm = math.hypot(nx, ny)
    if norm < 1e-9:
        raise ScenarioError(f"{source}: 'wall.normal' must not be the zero vector")
    wall["normal"] = (nx / norm, ny / norm)
    if "angle_deg" not in given:
        wall["angle_deg"] = math.degrees(math.atan2(wall["normal"][0], -wall["normal"][1]))
    expect = _expect(document.get("expect", {}), source, resolver.controller_names() if resolver else None)
    device_set = frozenset(document.get("device", {}))
    device_keys, device_values = sections["device"]
    model_keys = [k.name for k in device_keys if k.default is schema.FROM_MODEL]
    if resolver is not None and any(device_values[name] is None for name in model_keys):
        device_values.update(resolver.model_values(device_values, device_set, source))

    builtin_controller_keys = len(schema.CONTROLLER)
    plugin_keys = sections["controller"][0][builtin_controller_keys:]

    scenario = Scenario(
        name=top["name"],
        description=top["description"],
        duration_s=top["duration_s"],
        seed=top["seed"],
        device=DeviceSection(**sections["device"][1]),
        wall=WallSection(**sections["wall"][1]),
        operator=OperatorSection(**sections["operator"][1]),
        controller=with_parameters(plugin_keys)(**sections["controller"][1]),
        expect=expect,
        source=source,
        document=dict(document),
        device_keys_set=device_set,
        resolver=resolver,
    )
    _cross_checks(scenario)
    return scenario


def _unknown(source: str, key: str, known: list[str], where: str = "") -> str:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.5)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    place = f" in [{where}]" if where else ""
    return f"{source}: unknown key '{key}'{place}{hint}"


def _section(
    raw: Mapping[str, Any], section: str, keys: tuple[schema.Key, ...], source: str, deferred: bool = False
) -> dict:
    """The typed values of one section; with `deferred` an unknown key is left to resolution
    (a registered controller's key) instead of refused."""
    by_name = {k.name: k for k in keys}
    skip = (set(schema.SECTIONS) - {""}) | {"expect"} if section == "" else set()
    for name in raw:
        if name not in by_name and name not in skip and not deferred:
            raise ScenarioError(_unknown(source, name, sorted(by_name), section))
    values = {}
    for key in keys:
        label = f"{section}.{key.name}" if section else key.name
        if key.name in raw:
            values[key.name] = _coerce(raw[key.name], key, label, source)
        elif key.default is schema.REQUIRED:
            where = f" in [{section}]" if section else ""
            raise ScenarioError(f"{source}: missing required key '{key.name}'{where}")
        elif key.default is schema.FROM_MODEL:
            values[key.name] = None  # filled from the compiled model by _fill_from_model
        else:
            values[key.name] = _coerce(copy.deepcopy(key.default), key, label, source)
    return values


def _type_name(value: Any) -> str:
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        list: "an array",
        dict: "a table",
    }.get(type(value), type(value).__name__)


def _number(value: Any, label: str, source: str, integer: bool = False) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        want = "an integer" if integer else "a number"
        raise ScenarioError(f"{source}: '{label}' must be {want}, got {_type_name(value)} ({value!r})")
    if integer and not isinstance(value, int):
        raise ScenarioError(f"{source}: '{label}' must be an integer, got {value!r}")
    if isinstance(value, int) and not -(2**63) <= value < 2**63:  # TOML's range; overrides may exceed it
        raise ScenarioError(f"{source}: '{label}' must be a 64-bit integer, got {value}")
    if not math.isfinite(value):
        raise ScenarioError(f"{source}: '{label}' must be finite, got {value!r}")
    return int(value) if integer else float(value)


def _coerce(value: Any, key: schema.Key, label: str, source: str) -> Any:
    kind = key.kind
    if kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(f"{source}: '{label}' must be a string, got {_type_name(value)}")
        if key.choices and value not in key.choices:
            close = difflib.get_close_matches(value, key.choices, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ScenarioError(
                f"{source}: '{label}' must be one of {', '.join(key.choices)}; got '{value}'{hint}"
            )
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(f"{source}: '{label}' must be true or false, got {value!r}")
        return value
    if kind in ("float", "int"):
        number = _number(value, label, source, integer=(kind == "int"))
        _range(number, key, label, source)
        return number
    if kind == "vec2":
        return _vec2(value, label, source)
    if kind == "floats":
        if not isinstance(value, list) or not value:
            raise ScenarioError(f"{source}: '{label}' must be a non-empty array of numbers")
        return tuple(_number(v, f"{label}[{i}]", source) for i, v in enumerate(value))
    if kind == "vec2s":
        if not isinstance(value, list) or not value:
            raise ScenarioError(f"{source}: '{label}' must be a non-empty array of [x, y] pairs")
        return tuple(_vec2(v, f"{label}[{i}]", source) for i, v in enumerate(value))
    raise AssertionError(kind)


def _vec2(value: Any, label: str, source: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ScenarioError(f"{source}: '{label}' must be an array of two numbers [x, y], got {value!r}")
    return (_number(value[0], f"{label}[0]", source), _number(value[1], f"{label}[1]", source))


def _range(number: float, key: schema.Key, label: str, source: str) -> None:
    if key.low is not None and (number <= key.low if key.low_open else number < key.low):
        rel = ">" if key.low_open else "≥"
        raise ScenarioError(f"{source}: '{label}' must be {rel} {key.low:g}, got {number:g}")
    if key.high is not None and number > key.high:
        raise ScenarioError(f"{source}: '{label}' must be ≤ {key.high:g}, got {number:g}")


def _check_kind_keys(
    raw: Mapping[str, Any], section: str, keys: tuple[schema.Key, ...], kind: str, source: str
) -> None:
    """A key that applies to other kinds of the section is an error (a typo'd kind, a stale key)."""
    for key in keys:
        if key.name in raw and key.applies_to and kind not in key.applies_to:
            raise ScenarioError(
                f"{source}: '{section}.{key.name}' applies to {section} kind "
                f"{' or '.join(key.applies_to)}, not '{kind}'"
            )


def _expect(raw: Any, source: str, known: list[str] | None) -> dict:
    """The [expect] bounds: {"*": common bounds, KIND: that controller's}. `known`: the
    registered controller kinds (resolution), None when validating alone: then a table of
    metric bounds is a controller's and its kind is checked at resolution."""
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"{source}: 'expect' must be a table")
    out: dict[str, dict] = {}

    def bounds(table: Mapping, where: str, into: dict) -> None:
        for metric, bound in table.items():
            label = f"{where}.{metric}"
            if metric not in schema.BOUNDABLE_METRICS:
                raise ScenarioError(_unknown(source, metric, sorted(schema.BOUNDABLE_METRICS), where))
            if not isinstance(bound, Mapping) or not bound or set(bound) - {"min", "max"}:
                raise ScenarioError(
                    f"{source}: '{label}' must be a table like {{ min = 0.0 }} or {{ max = 0.01 }} or both"
                )
            into[metric] = {b: _number(v, f"{label}.{b}", source) for b, v in bound.items()}
            if "min" in bound and "max" in bound and into[metric]["min"] > into[metric]["max"]:
                raise ScenarioError(f"{source}: '{label}': min is greater than max")

    def per_controller(name: str, value: Any) -> bool:
        if known is not None:
            return isinstance(value, Mapping) and name in known
        return (
            isinstance(value, Mapping)
            and name not in schema.BOUNDABLE_METRICS
            and (not value or not set(value) <= {"min", "max"})
        )

    common = {k: v for k, v in raw.items() if not per_controller(k, v)}
    for name, value in common.items():  # a table that is no metric bound: a misspelt controller
        if known is not None and (
            isinstance(value, Mapping)
            and (not value or not set(value) <= {"min", "max"})
            and name not in schema.BOUNDABLE_METRICS
        ):
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ScenarioError(
                f"{source}: [expect.{name}]: unknown controller '{name}' (known: {', '.join(known)}){hint}"
            )
    bounds(common, "expect", out.setdefault("*", {}))
    for kind, table in raw.items():
        if kind in common:
            continue
        bounds(table, f"expect.{kind}", out.setdefault(kind, {}))
    return out


def _cross_checks(s: Scenario) -> None:
    """Rules between keys. Raises ScenarioError; changes nothing."""
    src = s.source
    dev = s.device
    if not s.model_path.is_file():
        raise ScenarioError(f"{src}: 'device.model': model file not found: {s.model_path}")
    ratio = s.control_period_s / dev.timestep_s if dev.timestep_s is not None else 1.0  # else: resolution's
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ScenarioError(
            f"{src}: 'device.timestep_s' = {dev.timestep_s:g} s does not divide the control "
            f"period {s.control_period_s:g} s (1/control_rate_hz) into a whole number of steps"
        )
    if s.n_ticks < 1:
        raise ScenarioError(
            f"{src}: 'duration_s' = {s.duration_s:g} s is shorter than one control "
            f"period ({s.control_period_s:g} s)"
        )
    if s.n_ticks > schema.MAX_TICKS:
        raise ScenarioError(
            f"{src}: 'duration_s' × 'device.control_rate_hz' = {s.n_ticks} control ticks; at most "
            f"{schema.MAX_TICKS} are recorded (one row each): shorten the run or lower the rate"
        )
    ratio = dev.control_rate_hz / s.wall.update_rate_hz
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ScenarioError(
            f"{src}: 'wall.update_rate_hz' = {s.wall.update_rate_hz:g} Hz does not divide the "
            f"control rate {dev.control_rate_hz:g} Hz into a whole number of control ticks"
        )
    start = s.operator.start_m
    if s.resolver is not None:  # the start (and path) in the device's workspace
        s.resolver.check(s)
    try:
        wall = walls.make_wall(s.wall)
        wall.validate()
        walls.check_start(wall, start)
    except ValueError as err:
        raise ScenarioError(f"{src}: {err}") from None
    op = s.operator
    if op.kind in ("slide", "pullout") and s.wall.kind != "plane":
        raise ScenarioError(
            f"{src}: 'operator.kind' = '{op.kind}' needs a plane wall; use "
            f'kind = "contour" to follow a {s.wall.kind}'
        )
    _check_operator(s, wall)
    if op.kind == "profile":
        if len(op.times_s) != len(op.force_N):
            raise ScenarioError(
                f"{src}: 'operator.times_s' and 'operator.force_N' must have the "
                f"same length ({len(op.times_s)} vs {len(op.force_N)})"
            )
        if any(b <= a for a, b in zip(op.times_s, op.times_s[1:])):
            raise ScenarioError(f"{src}: 'operator.times_s' must be strictly increasing")
    if op.kind == "slide":
        tx, ty = op.direction
        t_along = tx * -s.wall.normal[1] + ty * s.wall.normal[0]
        if abs(t_along) < 1e-9:
            raise ScenarioError(
                f"{src}: 'operator.direction' is normal to the wall; its projection onto the wall is zero"
            )


def _check_operator(s: Scenario, wall) -> None:
    """The operator can be built (a replay file parses); its reach is checked at resolution."""
    if s.operator.kind == "replay" and not s.operator.file.strip():
        raise ScenarioError(
            f"{s.source}: 'operator.file' is missing: a replay operator plays a CSV "
            "(`t_s, x_m, y_m` or `t_s, fx_N, fy_N`), given relative to the scenario file"
        )
    try:
        hand.make(s, wall)
    except ValueError as err:
        raise ScenarioError(f"{s.source}: {err}") from None


def model_path(model: str) -> pathlib.Path:
    """The MJCF scene a [device] model key names: an absolute path, a path under the shipped
    models folder, or else a path relative to the working directory (your own device)."""
    path = pathlib.Path(model)
    if path.is_absolute():
        return path
    shipped = resources.models_dir() / path
    return shipped if shipped.exists() or not path.exists() else path.resolve()
