"""What a scenario key is: `Key` (name, type, unit, default, range, doc).

The keys themselves are the typed fields of the section classes in
`passive_haptic.config.sections` (read into tables by `passive_haptic.config.schema`);
controllers declare their extra [controller] keys as `Key`s (`PARAMETERS`).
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


# The Python type of each kind (the fields of controllers' extra keys, `sections.with_parameters`).
_PY_TYPES: dict[str, Any] = {
    "float": float,
    "int": int,
    "str": str,
    "bool": bool,
    "vec2": tuple[float, float],
    "floats": tuple[float, ...],
    "vec2s": tuple[tuple[float, float], ...],
}


def _k(*args, **kwargs) -> Key:
    return Key(*args, **kwargs)
