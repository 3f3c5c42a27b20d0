"""docs/scenarios.md is generated from the schema the validator uses, so the two cannot drift."""

import copy
import subprocess
import sys

import pytest

import passive_haptic as ph
from passive_haptic.scenario import schema
from tests.conftest import ROOT
from tests.test_validation import BASE

PAGE = ROOT / "docs" / "scenarios.md"


def test_page_is_the_generated_markdown():
    # Regenerate with: python -m passive_haptic.scenario.schema > docs/scenarios.md
    assert PAGE.read_text(encoding="utf-8") == schema.markdown()


def test_generator_command_prints_the_page():
    proc = subprocess.run([sys.executable, "-m", "passive_haptic.scenario.schema"], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == schema.markdown()


def _rows():
    for section, keys in schema.SECTIONS.items():
        for key in keys:
            yield section, key


@pytest.mark.parametrize("section, key", list(_rows()),
                         ids=lambda v: v if isinstance(v, str) else v.name)
def test_every_key_has_a_row_with_unit_default_and_range(section, key):
    default = ("required" if key.default is schema.REQUIRED else
               "the model's" if key.default is schema.FROM_MODEL else f"`{schema._toml(key.default)}`")
    row = (f"| `{key.name}` | {key.kind} | {key.unit_text()} | {default} | {key.range_text()} | ")
    assert row in schema.markdown()
    assert key.doc, "every key needs a line of documentation"


@pytest.mark.parametrize("section, key", [(s, k) for s, k in _rows()
                                          if k.default not in (schema.REQUIRED, schema.FROM_MODEL)
                                          and s != ""],
                         ids=lambda v: v if isinstance(v, str) else v.name)
def test_documented_default_is_the_validators_default(section, key):
    doc = copy.deepcopy(BASE)
    doc.setdefault(section, {}).pop(key.name, None)
    value = getattr(getattr(ph.scenario_from_dict(doc), section), key.name)
    expected = key.default
    if key.kind == "vec2":
        expected = tuple(float(v) for v in expected)
    elif key.kind == "vec2s":
        expected = tuple(tuple(float(v) for v in pair) for pair in expected)
    elif key.kind == "floats":
        expected = tuple(float(v) for v in expected)
    assert value == expected


def test_units_come_from_the_key_names():
    units = {k.name: k.unit_text() for _, k in _rows()}
    assert units["stiffness_N_per_m"] == "N/m"
    assert units["damping_N_s_per_m"] == "N·s/m"
    assert units["brake_max_torque_N_m"] == "N·m"
    assert units["inward_threshold_m_per_s"] == "m/s"
    assert units["control_rate_hz"] == "Hz"
    assert units["K"] == "W·J"
    assert units["normal"] == "—"
