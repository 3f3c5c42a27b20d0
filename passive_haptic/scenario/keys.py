"""What a scenario key is: `Key` (name, type, unit, default, range, doc) and the frozen, typed
section classes built from a tuple of keys (`section_type`).

The tables of keys themselves are in `passive_haptic.scenario.schema`.
"""

from __future__ import annotations

import dataclasses
from typing import Any

REQUIRED = object()
FROM_MODEL = object()  # default: the value in the MJCF model file (read back after compiling)


@dataclasses.dataclass(frozen=True)
class Key:
    """One scenario key.

    Attributes:
      name: the key as written in TOML.
      kind: one of "float", "int", "str", "bool", "vec2", "floats", "vec2s".
      default: the value used when the key is absent, REQUIRED, or FROM_MODEL (the value in
        the scenario's MJCF model, read back from the compiled model).
      doc: one line for the reference page.
      low, high: inclusive bounds for numbers (None: unbounded).
      low_open: the lower bound is exclusive (a value must be > low).
      choices: the allowed strings, for kind "str".
      applies_to: for operator keys, the operator kinds that use the key (empty: all).
      unit: the unit for the reference page; empty: read from the name's suffix (`_m_per_s`).
    """

    name: str
    kind: str
    default: Any = REQUIRED
    doc: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    applies_to: tuple[str, ...] = ()
    unit: str = ""

    def unit_text(self) -> str:
        """The key's unit: explicit, else from its name's suffix, else "—" (none)."""
        if self.unit:
            return self.unit
        for suffix, unit in _UNIT_SUFFIXES:
            if self.name.endswith(suffix):
                return unit
        return "—"

    def range_text(self) -> str:
        if self.choices:
            return " \\| ".join(f"`{c}`" for c in self.choices)
        if self.low is None and self.high is None:
            return ""
        lo = "" if self.low is None else (f"> {self.low:g}" if self.low_open else f"≥ {self.low:g}")
        hi = "" if self.high is None else f"≤ {self.high:g}"
        return ", ".join(p for p in (lo, hi) if p)


# Longest first: "_N_per_m" must win over "_m".
_UNIT_SUFFIXES = (
    ("_counts_per_rev", "counts/rev"),
    ("_N_s_per_m", "N·s/m"),
    ("_rad_per_s", "rad/s"),
    ("_N_per_m", "N/m"),
    ("_m_per_s", "m/s"),
    ("_kg_m2", "kg·m²"),
    ("_N_m", "N·m"),
    ("_hz", "Hz"),
    ("_kg", "kg"),
    ("_J", "J"),
    ("_N", "N"),
    ("_s", "s"),
    ("_m", "m"),
)


_PY_TYPES: dict[str, Any] = {
    "float": float,
    "int": int,
    "str": str,
    "bool": bool,
    "vec2": tuple[float, float],
    "floats": tuple[float, ...],
    "vec2s": tuple[tuple[float, float], ...],
}


_SECTION_TYPES: dict[tuple[str, tuple[str, ...]], type] = {}


def section_type(section: str, keys: tuple[Key, ...]) -> type:
    """A frozen dataclass for one section, one field per key (the `Key` in its metadata).

    A key whose default is FROM_MODEL is `None` until the device layer fills it from the
    compiled model. The type is cached per key set (the [controller] section grows by the
    keys registered controllers declare).
    """
    cache_key = (section, tuple(key.name for key in keys))
    cached = _SECTION_TYPES.get(cache_key)
    if cached is not None:
        return cached
    fields = []
    for key in keys:
        kind = _PY_TYPES[key.kind]
        if key.default is FROM_MODEL:
            kind = kind | None
        fields.append((key.name, kind, dataclasses.field(metadata={"key": key})))
    title = "".join(part.capitalize() for part in (section or "top").split("_")) + "Section"

    def __reduce__(self):  # a generated class pickles by its keys (sweeps send scenarios to workers)
        return _rebuild_section, (section, keys, dataclasses.astuple(self))

    def __deepcopy__(self, memo):  # frozen, immutable values: a snapshot shares it (Core.snapshot)
        return self

    namespace = {"__reduce__": __reduce__, "__deepcopy__": __deepcopy__}
    cls = dataclasses.make_dataclass(title, fields, frozen=True, namespace=namespace)
    cls.__module__ = __name__
    _SECTION_TYPES[cache_key] = cls
    return cls


def _rebuild_section(section: str, keys: tuple[Key, ...], values: tuple) -> Any:
    return section_type(section, keys)(*values)


def _k(*args, **kwargs) -> Key:
    return Key(*args, **kwargs)
