"""Readable tables of metrics for the terminal."""

from __future__ import annotations

import math

from passive_haptic.analysis import metric_registry
from passive_haptic.analysis.metrics import flatten

# Display units: lengths in mm, speeds in mm/s, the rest in the registry's unit.
_DISPLAY = {"m": ("mm", 1e3), "m/s": ("mm/s", 1e3)}


def _units_scale() -> dict[str, tuple[str, float]]:
    """metric (per-brake: `<name>_brake1`, `_brake2`) → (label, scale), from the registry's
    summary metrics in its order."""
    out: dict[str, tuple[str, float]] = {}
    for m in metric_registry.METRICS:
        if not m.summary:
            continue
        unit, scale = _DISPLAY.get(m.unit, (m.unit, 1.0))
        suffix = "" if unit == "–" else f" [{unit}]"
        if m.per_brake:
            for i in (1, 2):
                out[f"{m.name}_brake{i}"] = (f"{m.name} brake {i}{suffix}", scale)
        else:
            out[m.name] = (f"{m.name}{suffix}", scale)
    return out


UNITS_SCALE = _units_scale()


def _fmt(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return f"{value:.4g}"


def _rows(flat: dict[str, dict]) -> dict:
    """`UNITS_SCALE`, with the per-brake rows of brakes 3 … m after brake 2's when a run has
    more than two brakes."""
    rows = {}
    for key, entry in UNITS_SCALE.items():
        rows[key] = entry
        if key.endswith("_brake2"):
            stem = key[: -len("_brake2")]
            i = 3
            while any(f"{stem}_brake{i}" in values for values in flat.values()):
                rows[f"{stem}_brake{i}"] = (entry[0].replace("brake 2", f"brake {i}"), entry[1])
                i += 1
    return rows


def table(columns: dict[str, dict]) -> str:
    """A metrics table: one column per run (e.g. per controller)."""
    flat = {name: flatten(values) for name, values in columns.items()}
    rows = _rows(flat)
    width = max(len(label) for label, _ in rows.values())
    col = max(10, *(len(n) for n in columns))
    lines = ["".ljust(width) + "  " + "  ".join(n.rjust(col) for n in columns)]
    for key, (label, scale) in rows.items():
        cells = []
        for values in flat.values():
            v = values.get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and scale != 1:
                v = v * scale
            cells.append(_fmt(v).rjust(col))
        lines.append(label.ljust(width) + "  " + "  ".join(cells))
    return "\n".join(lines)


def criteria_line(verdict: dict[str, bool]) -> str:
    """`criteria: smooth yes, passive no, …, all no` (`passive_haptic.judge`'s verdict)."""
    return "criteria: " + ", ".join(f"{name} {'yes' if ok else 'no'}" for name, ok in verdict.items())
