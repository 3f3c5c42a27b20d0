"""The JSON Schema of scenario files (config/json_schema.py): the shipped copy is what the code
emits, every shipped scenario validates, and schema and loader agree on both sides of each rule
the schema encodes (a document the loader rejects for such a rule, the schema rejects too)."""

import copy
import json
import os
import pathlib
import tomllib

os.environ.setdefault("MUJOCO_GL", "disabled")

import pytest

from passive_haptic import cli, resources
from passive_haptic.cli import schema as schema_cli
from passive_haptic.control.controllers import registry
from passive_haptic.errors import ScenarioError
from passive_haptic.config import json_schema, schema
from passive_haptic.sim.resolution import from_dict  # validated and resolved, as `load_scenario` does

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "docs" / "scenario.schema.json"
BASE = tomllib.loads((ROOT / "scenarios" / "plain_wall_50hz.toml").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def sch():
    return schema_cli.scenario_schema(registry.BUILTIN)


def test_the_shipped_schema_is_what_the_code_emits():
    assert SHIPPED.read_text(encoding="utf-8") == schema_cli.text(registry.BUILTIN + registry.PRIVILEGED), (
        "regenerate: passive-haptic schema --out docs/scenario.schema.json"
    )


@pytest.mark.parametrize("name", sorted(resources.shipped_scenarios()))
def test_every_shipped_scenario_validates(name):
    shipped = json.loads(SHIPPED.read_text(encoding="utf-8"))
    doc = tomllib.loads(resources.shipped_scenarios()[name].read_text(encoding="utf-8"))
    assert json_schema.validate(doc, shipped) == []


def _set(doc, dotted, value):
    *parents, last = dotted.split(".")
    node = doc
    for p in parents:
        node = node.setdefault(p, {})
    if value is _DELETE:
        del node[last]
    else:
        node[last] = value


_DELETE = object()

# (dotted key, value) edits of plain_wall_50hz the loader rejects for a rule the schema encodes.
REJECTED = [
    ("colour", "red"),  # unknown top-level key
    ("wall.stiffnes_N_per_m", 1e7),  # unknown key in a section
    ("wall.stiffness_N_per_m", 0.0),  # exclusive minimum (> 0)
    ("wall.stiffness_N_per_m", 2e12),  # maximum
    ("seed", -1),  # minimum
    ("seed", 1.5),  # integer
    ("seed", True),  # a bool is no integer
    ("duration_s", "4"),  # number
    ("duration_s", _DELETE),  # required
    ("operator", _DELETE),  # required section
    ("operator.kind", "slid"),  # enum
    ("wall.normal", [0.0]),  # [x, y]
    ("wall.normal", [0.0, -1.0, 0.0]),
    ("operator.times_s", [0.0, 1.0]),  # a profile key on a slide
    ("wall.radius_m", 0.03),  # a circle key on the (default) plane
    ("controller.kind", "directt"),  # unknown controller
    ("expect.max_penetration_m", {"maxx": 0.1}),  # bound tables: min / max only
    ("expect.max_penetration_m", {}),
    ("expect.max_penetration", {"max": 0.1}),  # unknown metric
    ("expect.direct.contact_countt", {"max": 1}),
    ("expect.directt", {"contact_count": {"max": 1}}),  # unknown controller table
]
ACCEPTED = [
    ("seed", 3),
    ("duration_s", 1),  # an integer is a number
    ("wall.damping_N_s_per_m", 5.0),
    ("wall.kind", "plane"),
    ("controller.kind", "indirect_robust"),
    ("expect.direct.contact_count", {"max": 1}),
    ("expect.stick_fraction_brake2", {"min": 0.0, "max": 1.0}),
    ("device.ft_bias_N", [0.1, 0.0]),
]


def _loader_accepts(doc) -> bool:
    try:
        from_dict(doc, "<test>")
    except ScenarioError:
        return False
    return True


@pytest.mark.parametrize(
    "key,value", REJECTED, ids=[f"{k}=<deleted>" if v is _DELETE else f"{k}={v!r}" for k, v in REJECTED]
)
def test_schema_rejects_what_the_loader_rejects(sch, key, value):
    doc = copy.deepcopy(BASE)
    _set(doc, key, value)
    assert not _loader_accepts(doc)
    assert json_schema.validate(doc, sch) != []


@pytest.mark.parametrize(
    "key,value", ACCEPTED, ids=[f"{k}=<deleted>" if v is _DELETE else f"{k}={v!r}" for k, v in ACCEPTED]
)
def test_schema_accepts_what_the_loader_accepts(sch, key, value):
    doc = copy.deepcopy(BASE)
    _set(doc, key, value)
    assert _loader_accepts(doc)
    assert json_schema.validate(doc, sch) == []


def test_a_circle_wall_takes_circle_keys_and_not_plane_keys(sch):
    doc = copy.deepcopy(BASE)
    doc["wall"] = {
        "kind": "circle",
        "center_m": [0.11, 0.255],
        "radius_m": 0.03,
        "stiffness_N_per_m": 1e7,
        "update_rate_hz": 50,
    }
    assert json_schema.validate(doc, sch) == []
    doc["wall"]["point_m"] = [0.0, 0.225]
    assert json_schema.validate(doc, sch) == ["wall.point_m: not allowed here"]


def test_keys_carry_type_default_unit_bounds_and_choices(sch):
    wall = sch["properties"]["wall"]["properties"]
    k = wall["stiffness_N_per_m"]
    assert (k["type"], k["default"], k["exclusiveMinimum"], k["maximum"]) == ("number", 1e7, 0.0, 1e12)
    assert "Unit: N/m." in k["description"]
    assert wall["kind"]["enum"] == list(schema.WALL_KINDS)
    operator = sch["properties"]["operator"]
    assert operator["required"] == ["kind"]
    assert operator["properties"]["kind"]["enum"] == list(schema.OPERATOR_KINDS)
    device = sch["properties"]["device"]["properties"]
    assert "default" not in device["link1_length_m"]  # from the model file
    assert "model file" in device["link1_length_m"]["description"]
    assert sch["properties"]["controller"]["properties"]["kind"]["enum"] == list(registry.BUILTIN)
    assert sch["required"] == ["name", "duration_s", "wall", "operator"]


def test_controller_parameters_become_controller_keys():
    extra = schema.Key("gain_N_per_m", "float", 2.0, "A plugin's gain.", low=0.0)
    clash = schema.Key("K", "str", "x", "Shadows the built-in K.")
    built = json_schema.build(["none", "mine"], [extra, clash])
    props = built["properties"]["controller"]["properties"]
    assert props["gain_N_per_m"]["minimum"] == 0.0 and props["K"]["type"] == "number"
    assert props["kind"]["enum"] == ["none", "mine"]
    assert "mine" in built["properties"]["expect"]["properties"]


def test_the_validator_refuses_keywords_it_does_not_implement():
    with pytest.raises(ValueError, match="patternProperties"):
        json_schema.validate({}, {"type": "object", "patternProperties": {}})


def test_cli_prints_and_writes_the_schema(tmp_path, capsys):
    assert cli.main(["schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["$schema"].startswith("http://json-schema.org/draft-07")
    out = tmp_path / "s.json"
    assert cli.main(["schema", "--out", str(out)]) == 0
    assert json.loads(out.read_text(encoding="utf-8")) == printed
    assert cli.main(["schema", "--out", str(tmp_path / "s.txt")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and ".json" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]  # nothing half-written
