"""docs/scenarios.md is generated from the schema the validator uses, so the two cannot drift."""

import copy
import re
import subprocess
import sys
import tomllib

import pytest

import passive_haptic as ph
from passive_haptic.config import schema
from tests.conftest import ROOT
from tests.test_validation import BASE

PAGE = ROOT / "docs" / "scenarios.md"


def test_page_is_the_generated_markdown():
    # Regenerate with: python -m passive_haptic.config.schema > docs/scenarios.md
    assert PAGE.read_text(encoding="utf-8") == schema.markdown()


@pytest.mark.slow
def test_generator_command_prints_the_page():
    proc = subprocess.run(
        [sys.executable, "-m", "passive_haptic.config.schema"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == schema.markdown()


def _rows():
    for section, keys in schema.SECTIONS.items():
        for key in keys:
            yield section, key


def _page_tables() -> dict[str, dict[str, list[str]]]:
    """{section: {key name: the row's cells}} parsed from the committed page itself (not from
    the generator), the section read from the `## [section]` / `## Top level` headings."""
    tables: dict[str, dict[str, list[str]]] = {}
    section = None
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            m = re.match(r"## \[(\w+)\]", line)
            section = m.group(1) if m else ("" if line.startswith("## Top level") else None)
            continue
        m = re.match(r"\| `(\w+)` \|", line)
        if m and section is not None:
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            assert m.group(1) not in tables.setdefault(section, {}), f"duplicate row {line}"
            tables[section][m.group(1)] = cells
    return tables


@pytest.mark.parametrize("section, key", list(_rows()), ids=lambda v: v if isinstance(v, str) else v.name)
def test_every_key_has_one_row_whose_default_parses_back_to_the_schemas(section, key):
    cells = _page_tables().get(section, {}).get(key.name)
    assert cells is not None, f"no row for {section}.{key.name} in docs/scenarios.md"
    assert cells[1] == key.kind
    assert key.doc and cells[-1], "every key needs a line of documentation"
    default = cells[3]
    if key.default is schema.REQUIRED:
        assert default == "required"
    elif key.default is schema.FROM_MODEL:
        assert default == "the model's"
    else:  # the cell is TOML: a real TOML parser must read back the schema's default
        value = tomllib.loads(f"v = {default.strip('`')}")["v"]
        assert value == (list(key.default) if isinstance(key.default, tuple) else key.default)


def test_documented_units_and_ranges_of_known_keys():
    # Written out by hand from the physics, not rebuilt with the schema's helpers.
    t = _page_tables()
    assert t["wall"]["stiffness_N_per_m"][2:5] == ["N/m", "`1e+07`", "> 0, ≤ 1e+12"]
    assert t["operator"]["stiffness_N_per_m"][2] == "N/m"
    assert t["controller"]["K"][2] == "W·J"
    assert t["controller"]["inward_threshold_m_per_s"][2:4] == ["m/s", "`0.002`"]
    assert t["wall"]["normal"][2] == "—"
    assert t["device"]["brake_max_torque_N_m"][2] == "N·m"


@pytest.mark.parametrize(
    "section, key",
    [(s, k) for s, k in _rows() if k.default not in (schema.REQUIRED, schema.FROM_MODEL) and s != ""],
    ids=lambda v: v if isinstance(v, str) else v.name,
)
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


@pytest.mark.parametrize(
    "page,module",
    [
        ("metrics.md", "passive_haptic.analysis.metric_registry"),
        ("criteria.md", "passive_haptic.analysis.criteria"),
    ],
)
def test_generated_reference_pages_match_their_modules(page, module):
    """docs/metrics.md and docs/criteria.md are generated (`python -m MODULE > docs/PAGE`)."""
    import importlib

    assert (ROOT / "docs" / page).read_text(encoding="utf-8") == importlib.import_module(module).markdown()


def test_every_metric_a_run_reports_is_in_the_registry():
    from passive_haptic.analysis import metric_registry

    result = ph.run_scenario(ph.load_scenario("plain_wall_50hz").with_overrides({"duration_s": 0.2}))
    reported = set(result.metrics) - {"completed"}
    assert reported == set(metric_registry.NAMES)
