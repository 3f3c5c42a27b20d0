"""The scenario schema: every key, its type, unit, default and valid range.

The keys are declared once, as the typed fields of the section classes in
`passive_haptic.config.sections`; this module reads them into tables (`TOP`, `DEVICE`, `WALL`,
`OPERATOR`, `CONTROLLER`, `SECTIONS`) that serve the validator (`passive_haptic.config.loader`),
the JSON Schema (`passive_haptic.config.json_schema`) and the generated reference page
`docs/scenarios.md` (`python -m passive_haptic.config.schema > docs/scenarios.md`), so none of
them can drift from the types mypy checks. Units ride in key names (SPEC §7).
"""

from __future__ import annotations

import typing
from typing import Any

from passive_haptic.analysis import metric_registry
from passive_haptic.config import sections
from passive_haptic.config.keys import (  # noqa: F401 (re-exported: schema.Key etc.)
    FROM_MODEL,
    REQUIRED,
    Key,
    _k,
)

# The keys of each section, read from its typed class (`sections.py`, the one source).
TOP = sections.keys_of(sections.TopLevel)
DEVICE = sections.keys_of(sections.DeviceSection)
WALL = sections.keys_of(sections.WallSection)
OPERATOR = sections.keys_of(sections.OperatorSection)
CONTROLLER = sections.keys_of(sections.ControllerSection)

WALL_KINDS: tuple[str, ...] = typing.get_args(sections.WallKind)
WALL_SIDES: tuple[str, ...] = typing.get_args(sections.WallSide)
OPERATOR_KINDS: tuple[str, ...] = typing.get_args(sections.OperatorKind)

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
    package = sections.__name__.rsplit(".", 1)[0]  # the names follow the package if it moves
    lines = [
        "# Scenario file reference",
        "",
        f"Generated from the typed section classes in `{sections.__name__.replace('.', '/')}.py` by",
        f"`python -m {package}.schema`; do not edit by hand (a test compares this page with the",
        "generator's output). The same classes give the JSON Schema `docs/scenario.schema.json`",
        "(`passive-haptic schema`). Scenario files are TOML; unknown keys, wrong types and",
        "out-of-range values are errors that name the file and key.",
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
        cls = sections.SECTION_CLASSES[section]
        where = f"`scenario.{section}`" if section else "`scenario` itself"
        lines += [
            f"## {titles[section]}{req}",
            "",
            f"In Python: {where}, a frozen `{package}.sections.{cls.__name__}`.",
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
