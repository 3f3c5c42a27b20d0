"""A JSON Schema (draft-07) of scenario files, built from the typed sections' Keys, for editors.

The Keys are the fields of the section classes (`sections.py`, read into `schema.py`'s tables),
so the schema, the validator and the types mypy checks have one source.

TOML language servers (e.g. Taplo / "Even Better TOML") read a JSON Schema and then complete keys,
show each key's doc and unit, and flag unknown keys, wrong types, values out of range and keys of
another wall or operator kind. The shipped copy is `docs/scenario.schema.json`
(`passive-haptic schema --out docs/scenario.schema.json` writes it; a test keeps it equal to
what `build` emits). In a scenario file, a first line `#:schema ../docs/scenario.schema.json`
points Taplo at it.

What it encodes, per Key: the JSON type (float → number, int → integer, vec2 → [x, y], floats →
a non-empty array of numbers, vec2s → a non-empty array of [x, y]), `default` (none for keys
whose default comes from the model file: their description says so), `enum` for choices, bounds
(`minimum` / `exclusiveMinimum` / `maximum`), the description with the unit, `required` for
REQUIRED keys; per kind (`[wall] kind`, `[operator] kind`) the keys of other kinds are forbidden;
`[expect]` bounds are `{ min, max }` tables per boundable metric, for every controller or in
`[expect.KIND]`. What it does not encode (the loader checks them, with messages that name the
key): cross-key rules (rates that must divide, a start inside a wall, polygon simplicity) and
controllers registered after the file was written (regenerate it where they are installed).

`validate(instance, schema)` checks a document against the subset of JSON Schema `build` emits
(no dependency on `jsonschema`); it returns messages naming the offending path.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Sequence

from passive_haptic.config import schema
from passive_haptic.config.schema import FROM_MODEL, REQUIRED, Key

DRAFT = "http://json-schema.org/draft-07/schema#"
SCHEMA_ID = "https://passive-haptic.invalid/scenario.schema.json"  # a name, not a download


def key_schema(key: Key) -> dict[str, Any]:
    """The JSON Schema of one key's value."""
    number: dict[str, Any] = {"type": "number"}
    out: dict[str, Any]
    if key.kind in ("float", "int"):
        out = {"type": "number" if key.kind == "float" else "integer"}
        if key.low is not None:
            out["exclusiveMinimum" if key.low_open else "minimum"] = key.low
        if key.high is not None:
            out["maximum"] = key.high
    elif key.kind == "str":
        out = {"type": "string"}
        if key.choices:
            out["enum"] = list(key.choices)
    elif key.kind == "bool":
        out = {"type": "boolean"}
    elif key.kind == "vec2":
        out = {"type": "array", "items": number, "minItems": 2, "maxItems": 2}
    elif key.kind == "floats":
        out = {"type": "array", "items": number, "minItems": 1}
    elif key.kind == "vec2s":
        out = {
            "type": "array",
            "minItems": 1,
            "items": {"type": "array", "items": number, "minItems": 2, "maxItems": 2},
        }
    else:
        raise ValueError(f"key '{key.name}': no JSON Schema for kind '{key.kind}'")
    unit = key.unit_text()
    text = key.doc + (f" Unit: {unit}." if unit != "—" else "")
    if key.applies_to:
        text += f" Only for kind {' or '.join(key.applies_to)}."
    if key.default is FROM_MODEL:
        text += " Default: the model file's value."
    elif key.default is not REQUIRED:
        out["default"] = _json_value(key.default)
    out["description"] = text.strip()
    return out


def _json_value(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_json_value(v) for v in value]
    if isinstance(value, list):
        return [_json_value(v) for v in value]
    return value


def section_schema(keys: Sequence[Key], description: str) -> dict[str, Any]:
    """A table of keys: no other keys, the REQUIRED ones required, the kinds' keys per kind."""
    out: dict[str, Any] = {
        "type": "object",
        "description": description,
        "properties": {k.name: key_schema(k) for k in keys},
        "additionalProperties": False,
    }
    required = [k.name for k in keys if k.default is REQUIRED]
    if required:
        out["required"] = required
    kind = next((k for k in keys if k.name == "kind" and k.choices), None)
    per_kind = [k for k in keys if k.applies_to]
    if kind is not None and per_kind:
        rules = []
        for choice in kind.choices:
            banned = [k.name for k in per_kind if choice not in k.applies_to]
            if not banned:
                continue
            is_kind: dict[str, Any] = {"required": ["kind"], "properties": {"kind": {"const": choice}}}
            if kind.default == choice:  # an absent kind is this one
                is_kind = {"anyOf": [{"not": {"required": ["kind"]}}, is_kind]}
            rules.append({"if": is_kind, "then": {"properties": {n: False for n in banned}}})
        out["allOf"] = rules
    return out


def bound_schema() -> dict[str, Any]:
    """`{ min = ..., max = ... }` (one or both); `#/definitions/bound`."""
    number = {"type": "number"}
    return {
        "type": "object",
        "properties": {"min": number, "max": number},
        "additionalProperties": False,
        "minProperties": 1,
    }


def _bound_schema(metric: str) -> dict[str, Any]:
    return {
        "description": f"Bounds on the metric `{metric}` (SI units).",
        "allOf": [{"$ref": "#/definitions/bound"}],
    }


def metric_bounds_schema() -> dict[str, Any]:
    """A table of metric bounds (one controller's, in [expect.KIND]); `#/definitions/bounds`."""
    return {
        "type": "object",
        "additionalProperties": False,
        "properties": {m: _bound_schema(m) for m in schema.BOUNDABLE_METRICS},
    }


def expect_schema(controller_kinds: Sequence[str]) -> dict[str, Any]:
    """[expect]: metric bounds for every controller, and [expect.KIND] for one controller
    (a reference to `#/definitions/bounds`, so the table is written once)."""
    props: dict[str, Any] = {m: _bound_schema(m) for m in schema.BOUNDABLE_METRICS}
    for kind in controller_kinds:
        props[kind] = {
            "description": f"Bounds for controller `{kind}` only.",
            "allOf": [{"$ref": "#/definitions/bounds"}],
        }
    return {
        "type": "object",
        "additionalProperties": False,
        "properties": props,
        "description": "Optional bounds checked by `passive-haptic check`: "
        "`metric = { min = ..., max = ... }`, or per controller in "
        "[expect.KIND].",
    }


SECTION_DOCS = {
    "device": "The device: model file, brakes, sensors, rates.",
    "wall": "The virtual wall: kind (" + ", ".join(schema.WALL_KINDS) + ") and its geometry.",
    "operator": "The scripted hand: kind (" + ", ".join(schema.OPERATOR_KINDS) + ") and its keys.",
    "controller": "The controller and its parameters.",
}


def build(controller_kinds: Sequence[str] = (), controller_keys: Sequence[Key] = ()) -> dict[str, Any]:
    """The JSON Schema of a scenario file.

    Args:
      controller_kinds: the controller names `[controller] kind` and `[expect.KIND]` accept
        (the CLI passes the registry's; empty: any string).
      controller_keys: extra [controller] keys that controllers declare (`PARAMETERS`); a key
        named like a built-in one is left out (the built-in wins, as in the loader).

    Returns:
      the schema as a JSON-ready dict (keys in schema order).
    """
    builtin = {k.name for k in schema.CONTROLLER}
    extra: dict[str, Key] = {}
    for key in controller_keys:
        if key.name not in builtin:
            extra.setdefault(key.name, key)
    controller_keys_all = list(schema.CONTROLLER) + list(extra.values())
    if controller_kinds:
        kind = next(k for k in controller_keys_all if k.name == "kind")
        controller_keys_all[controller_keys_all.index(kind)] = dataclasses.replace(
            kind, choices=tuple(controller_kinds)
        )
    top = section_schema(schema.TOP, "A passive_haptic scenario.")
    for section, keys in (
        ("device", schema.DEVICE),
        ("wall", schema.WALL),
        ("operator", schema.OPERATOR),
        ("controller", controller_keys_all),
    ):
        top["properties"][section] = section_schema(keys, SECTION_DOCS[section])
    top["properties"]["expect"] = expect_schema(controller_kinds)
    top["required"] = list(top.get("required", [])) + list(schema.REQUIRED_SECTIONS)
    return {
        "$schema": DRAFT,
        "$id": SCHEMA_ID,
        "title": "passive_haptic scenario",
        **top,
        "definitions": {"bound": bound_schema(), "bounds": metric_bounds_schema()},
    }


# --------------------------------------------------------------------------------------------
# A validator for the subset `build` emits.

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
}
_SUPPORTED = {
    "$schema",
    "$id",
    "$ref",
    "definitions",
    "title",
    "description",
    "default",
    "type",
    "properties",
    "additionalProperties",
    "required",
    "enum",
    "const",
    "minimum",
    "maximum",
    "exclusiveMinimum",
    "items",
    "minItems",
    "maxItems",
    "minProperties",
    "allOf",
    "anyOf",
    "not",
    "if",
    "then",
}


def validate(instance: Any, sch: Any, path: str = "", root: Any = None) -> list[str]:
    """Messages for every way `instance` breaks `sch` (empty: valid).

    Args:
      instance: the document (a parsed TOML scenario).
      sch: the schema, or a part of it.
      path: where `instance` sits in the document (dotted), for the messages.
      root: the whole schema, for `$ref` (default: `sch`).

    Raises:
      ValueError: the schema uses a keyword this validator does not implement, or a `$ref`
        that is not `#/definitions/NAME`.
    """
    root = sch if root is None else root
    where = path or "(top level)"
    if sch is True:
        return []
    if sch is False:
        return [f"{where}: not allowed here"]
    unknown = set(sch) - _SUPPORTED
    if unknown:
        raise ValueError(f"validate: unsupported JSON Schema keywords {sorted(unknown)}")
    errors: list[str] = []
    if "$ref" in sch:
        ref = sch["$ref"]
        if not ref.startswith("#/definitions/"):
            raise ValueError(f"validate: unsupported $ref {ref!r}")
        errors += validate(instance, root["definitions"][ref.rsplit("/", 1)[1]], path, root)
    if "type" in sch and not _TYPES[sch["type"]](instance):
        return [f"{where}: expected {sch['type']}, got {type(instance).__name__} ({instance!r})"]
    if "enum" in sch and instance not in sch["enum"]:
        errors.append(f"{where}: {instance!r} is not one of {sch['enum']}")
    if "const" in sch and instance != sch["const"]:
        errors.append(f"{where}: {instance!r} is not {sch['const']!r}")
    if _TYPES["number"](instance):
        if "minimum" in sch and instance < sch["minimum"]:
            errors.append(f"{where}: {instance!r} < minimum {sch['minimum']!r}")
        if "exclusiveMinimum" in sch and instance <= sch["exclusiveMinimum"]:
            errors.append(f"{where}: {instance!r} ≤ exclusive minimum {sch['exclusiveMinimum']!r}")
        if "maximum" in sch and instance > sch["maximum"]:
            errors.append(f"{where}: {instance!r} > maximum {sch['maximum']!r}")
    if isinstance(instance, list):
        if "minItems" in sch and len(instance) < sch["minItems"]:
            errors.append(f"{where}: fewer than {sch['minItems']} items")
        if "maxItems" in sch and len(instance) > sch["maxItems"]:
            errors.append(f"{where}: more than {sch['maxItems']} items")
        if "items" in sch:
            for i, item in enumerate(instance):
                errors += validate(item, sch["items"], f"{path}[{i}]", root)
    if isinstance(instance, dict):
        errors += _validate_object(instance, sch, path, root)
    for sub in sch.get("allOf", ()):
        errors += validate(instance, sub, path, root)
    if "anyOf" in sch and all(validate(instance, sub, path, root) for sub in sch["anyOf"]):
        errors.append(f"{where}: matches none of the alternatives")
    if "not" in sch and not validate(instance, sch["not"], path, root):
        errors.append(f"{where}: matches a schema it must not")
    if "if" in sch and "then" in sch and not validate(instance, sch["if"], path, root):
        errors += validate(instance, sch["then"], path, root)
    return errors


def _validate_object(instance: dict, sch: dict, path: str, root: Any) -> list[str]:
    errors = []
    props = sch.get("properties", {})
    for name in sch.get("required", ()):
        if name not in instance:
            errors.append(f"{path or '(top level)'}: missing required key '{name}'")
    if "minProperties" in sch and len(instance) < sch["minProperties"]:
        errors.append(f"{path or '(top level)'}: needs at least {sch['minProperties']} keys")
    for name, value in instance.items():
        sub_path = f"{path}.{name}" if path else name
        if name in props:
            errors += validate(value, props[name], sub_path, root)
        elif sch.get("additionalProperties", True) is False:
            errors.append(f"{sub_path}: unknown key")
    return errors


__all__ = ["build", "expect_schema", "key_schema", "section_schema", "validate"]
