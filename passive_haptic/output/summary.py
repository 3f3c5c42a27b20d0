"""Readable tables of metrics for the terminal."""

from __future__ import annotations

import math

from passive_haptic.analysis.metrics import flatten

UNITS_SCALE = {  # metric: (label, scale) for display
    "max_penetration_m": ("max penetration [mm]", 1e3),
    "steady_penetration_m": ("steady penetration [mm]", 1e3),
    "contact_count": ("contacts", 1),
    "passivity_min_J": ("passivity min [J]", 1),
    "passivity_final_J": ("passivity final [J]", 1),
    "brake_energy_J": ("brake energy [J]", 1),
    "stick_fraction_brake1": ("stick fraction brake 1", 1),
    "stick_fraction_brake2": ("stick fraction brake 2", 1),
    "mean_tangential_hand_force_N": ("mean tangential hand force [N]", 1),
    "tangential_distance_m": ("tangential distance [m]", 1),
    "approx_angle_deg_min": ("approx. angle min [deg]", 1),
    "approx_angle_deg_max": ("approx. angle max [deg]", 1),
    "alpha_mean": ("alpha mean", 1),
    "brake_saturation_fraction_brake1": ("saturation fraction brake 1", 1),
    "brake_saturation_fraction_brake2": ("saturation fraction brake 2", 1),
    "sim_time_s": ("sim time [s]", 1),
    "wall_time_s": ("wall time [s]", 1),
}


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
            stem, label = key[: -len("_brake2")], entry[0][: -len("brake 2")]
            i = 3
            while any(f"{stem}_brake{i}" in values for values in flat.values()):
                rows[f"{stem}_brake{i}"] = (f"{label}brake {i}", entry[1])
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
