"""The typed scenario (scenario/sections.py): every section is a frozen class whose annotations are
the types of the values a loaded scenario holds; the key tables, the JSON Schema and
docs/scenarios.md are read from those classes; mypy checks a `scenario.<section>.<key>` read."""

import dataclasses
import importlib
import importlib.util
import json
import os
import pathlib
import pickle
import re
import shutil
import subprocess
import sys
import tomllib
import typing
from typing import Literal

os.environ.setdefault("MUJOCO_GL", "disabled")

import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import registry
from passive_haptic.config import json_schema, schema, sections
from passive_haptic.config.sections import (
    ControllerSection,
    DeviceSection,
    OperatorSection,
    WallSection,
    field,
    key,
    keys_of,
)
from tests.conftest import ROOT

SHIPPED = sorted((ROOT / "scenarios").rglob("*.toml"))
PAGE = ROOT / "docs" / "scenarios.md"
SCHEMA_FILE = ROOT / "docs" / "scenario.schema.json"


def _conforms(value, hint) -> bool:
    """`value` is of the annotation `hint` (the subset the section classes use)."""
    if typing.get_origin(hint) is Literal:
        return value in typing.get_args(hint)
    if hint is float:
        return type(value) is float
    if hint is int:
        return type(value) is int
    if hint in (str, bool):
        return type(value) is hint
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, tuple):
            return False
        if len(args) == 2 and args[1] is Ellipsis:
            return len(value) >= 1 and all(_conforms(v, args[0]) for v in value)
        return len(value) == len(args) and all(_conforms(v, a) for v, a in zip(value, args))
    raise AssertionError(f"no check for {hint!r}")


def test_conforms_rejects_what_it_must():
    vec2 = tuple[float, float]
    assert _conforms((0.0, 1.0), vec2)
    assert not _conforms([0.0, 1.0], vec2)  # a list is no tuple
    assert not _conforms((0.0, 1), vec2)  # an int is no float
    assert not _conforms((0.0,), vec2)
    assert not _conforms((), tuple[float, ...])
    assert not _conforms(True, int)
    assert not _conforms("polygon ", Literal["polygon"])


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_every_shipped_scenario_holds_values_of_its_annotated_types(path):
    s = ph.load_scenario(path)
    for section in ("device", "wall", "operator", "controller"):
        value = getattr(s, section)
        cls = sections.SECTION_CLASSES[section]
        assert isinstance(value, cls) and dataclasses.is_dataclass(value)
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            got = getattr(value, f.name)
            assert _conforms(got, hints[f.name]), f"{section}.{f.name} = {got!r} is not {hints[f.name]}"
    top = typing.get_type_hints(sections.TopLevel)
    for name, hint in top.items():
        assert _conforms(getattr(s, name), hint), name


def test_the_key_tables_are_the_classes_fields_in_order():
    for section, cls in sections.SECTION_CLASSES.items():
        assert [k.name for k in schema.SECTIONS[section]] == [f.name for f in dataclasses.fields(cls)]
    assert schema.WALL_KINDS == ("plane", "circle", "polygon")
    assert schema.OPERATOR_KINDS == ("slide", "pullout", "profile", "contour", "replay")
    # a Literal annotation is the key's choices, in order
    reading = next(k for k in schema.DEVICE if k.name == "brake_response_reading")
    assert reading.kind == "str" and reading.choices == ("rise_10_90", "settling_2pct", "time_constant")
    assert {k.name: k.kind for k in schema.WALL}["vertices_m"] == "vec2s"
    assert {k.name: k.kind for k in schema.OPERATOR}["times_s"] == "floats"
    assert {k.name: k.kind for k in schema.DEVICE}["noslip_iterations"] == "int"


def test_an_annotation_no_key_can_have_is_refused():
    @dataclasses.dataclass(frozen=True)
    class Listy:
        x: list[float] = field(metadata=key("a list"))

    @dataclasses.dataclass(frozen=True)
    class IntChoices:
        x: Literal[1, 2] = field(metadata=key("ints"))

    with pytest.raises(TypeError, match=r"Listy\.x: no scenario key kind"):
        keys_of(Listy)
    with pytest.raises(TypeError, match=r"IntChoices\.x: a Literal key takes strings"):
        keys_of(IntChoices)


def test_sections_are_frozen_replaceable_and_pickle():
    s = ph.load_scenario("plain_wall_50hz")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.wall.stiffness_N_per_m = 1.0  # type: ignore[misc]
    wall = dataclasses.replace(s.wall, stiffness_N_per_m=1e5)
    assert type(wall) is WallSection and wall.stiffness_N_per_m == 1e5 and wall.normal == s.wall.normal
    t = dataclasses.replace(s, duration_s=1.0)
    assert type(t) is type(s) and t.duration_s == 1.0 and t.wall is s.wall
    back = pickle.loads(pickle.dumps(s))
    assert back == s and type(back.controller) is type(s.controller)


def test_the_controller_section_carries_the_registered_controllers_keys():
    s = ph.load_scenario("plain_wall_50hz")
    c = s.controller
    assert isinstance(c, ControllerSection) and type(c) is not ControllerSection
    extra = {k.name: k for name in registry.BUILTIN for k in getattr(registry.get(name), "PARAMETERS", ())}
    for name, k in extra.items():
        if name not in {f.name for f in dataclasses.fields(ControllerSection)}:
            assert getattr(c, name) == k.default, name
    assert repr(c).startswith("ControllerSection(kind=")
    over = s.with_overrides({"controller.kind": "sdof", "controller.lock_torque_N_m": 0.5})
    assert over.controller.lock_torque_N_m == 0.5  # type: ignore[attr-defined]
    assert type(over.controller) is type(c)  # one class per key set


def test_from_model_keys_hold_the_models_values_typed():
    s = ph.load_scenario("plain_wall_50hz")
    assert type(s.device.timestep_s) is float and s.device.timestep_s > 0.0
    assert type(s.device.noslip_iterations) is int
    assert isinstance(s.device, DeviceSection) and isinstance(s.operator, OperatorSection)


# ---------------------------------------------------------------------------------------------
# The JSON Schema and the reference page come from the classes.


def _schema():
    return json.loads(SCHEMA_FILE.read_text(encoding="utf-8"))


def test_the_json_schema_has_one_property_per_field_and_the_literals_as_enums():
    sch = _schema()
    for section, cls in sections.SECTION_CLASSES.items():
        props = sch["properties"] if section == "" else sch["properties"][section]["properties"]
        names = [f.name for f in dataclasses.fields(cls)]
        if section == "":
            assert names == [
                n for n in props if n not in ("device", "wall", "operator", "controller", "expect")
            ]
        elif section == "controller":
            assert names == list(props)[: len(names)]  # then the registered controllers' keys
        else:
            assert names == list(props)
        hints = typing.get_type_hints(cls)
        for name in names:
            if typing.get_origin(hints[name]) is Literal:
                assert props[name]["enum"] == list(typing.get_args(hints[name])), f"{section}.{name}"
    # with jsonschema absent, a structural check of the draft-07 keywords used
    assert sch["$schema"] == json_schema.DRAFT


def _validator():
    """jsonschema's draft-07 validator when installed, else the package's own (same subset)."""
    try:
        import jsonschema
    except ImportError:
        sch = _schema()
        return lambda doc: json_schema.validate(doc, sch)
    v = jsonschema.Draft7Validator(_schema())
    return lambda doc: [e.message for e in v.iter_errors(doc)]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_every_shipped_scenario_file_validates_against_the_json_schema(path):
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    assert _validator()(doc) == []


@pytest.mark.parametrize(
    "section, name, value",
    [
        ("wall", "kind", "cube"),  # not one of the Literal
        ("wall", "stiffnes_N_per_m", 1e7),  # no such field
        ("operator", "start_m", [0.05]),  # not a Vec2
        ("device", "noslip_iterations", 1.5),  # not an int
        ("controller", "alpha_reset", "sometimes"),
    ],
)
def test_what_the_types_forbid_the_schema_refuses(section, name, value):
    doc = tomllib.loads((ROOT / "scenarios" / "plain_wall_50hz.toml").read_text(encoding="utf-8"))
    doc.setdefault(section, {})[name] = value
    assert _validator()(doc) != []
    with pytest.raises(ph.ScenarioError, match=rf"^x\.toml: .*\b{name}\b"):
        ph.scenario_from_dict(doc, "x.toml")


_PATH = re.compile(r"`((?:[\w.-]+/)+[\w.-]+\.(?:py|md|json|toml|xml|csv))`")
_MODULE = re.compile(r"`(passive_haptic(?:\.\w+)+)`")


def stale_names(text: str, root: pathlib.Path) -> list[str]:
    """The files (relative to the repository or the docs folder) and `passive_haptic` modules or
    attributes a page names in backticks that do not exist."""
    missing = []
    for name in _PATH.findall(text):
        if not ((root / name).exists() or (root / "docs" / name).exists()):
            missing.append(name)
    for dotted in _MODULE.findall(text):
        parts = dotted.split(".")
        for i in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            try:
                for attr in parts[i:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                missing.append(dotted)
            break
        else:
            missing.append(dotted)
    return missing


def test_the_reference_page_names_no_file_or_module_that_does_not_exist():
    assert stale_names(PAGE.read_text(encoding="utf-8"), ROOT) == []


def test_stale_names_finds_what_is_gone():
    text = "from `passive_haptic/schema.py`, `passive_haptic.config.nothing`, `passive_haptic.nope.x`"
    assert stale_names(text, ROOT) == [
        "passive_haptic/schema.py",
        "passive_haptic.config.nothing",
        "passive_haptic.nope.x",
    ]
    assert stale_names("`passive_haptic/config/sections.py` and `passive_haptic.config.load`", ROOT) == []


def test_the_page_is_the_generators_output_and_names_the_classes():
    page = PAGE.read_text(encoding="utf-8")
    assert page == schema.markdown()  # regenerate: python -m passive_haptic.config.schema > docs/scenarios.md
    for cls in ("DeviceSection", "WallSection", "OperatorSection", "ControllerSection"):
        assert f"`{sections.__name__}.{cls}`" in page


# ---------------------------------------------------------------------------------------------
# mypy checks the reads.


@pytest.mark.slow
@pytest.mark.skipif(
    shutil.which("mypy") is None and importlib.util.find_spec("mypy") is None, reason="no mypy"
)
def test_mypy_refuses_a_misspelt_key_and_a_wrong_type(tmp_path):
    package = sections.__name__.rsplit(".", 1)[0]  # where `Scenario` lives, if the package moves
    good = tmp_path / "good.py"
    good.write_text(
        f"from {package} import Scenario\n\n\n"
        "def stiffness(s: Scenario) -> float:\n"
        "    return s.wall.stiffness_N_per_m * s.operator.start_m[0]\n"
    )
    bad = tmp_path / "bad.py"
    bad.write_text(
        f"from {package} import Scenario\n\n\n"
        "def stiffness(s: Scenario) -> float:\n"
        "    return s.wall.stiffnes_N_per_m\n\n\n"
        "def kind(s: Scenario) -> int:\n"
        "    return s.operator.kind\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT), MYPYPATH=str(ROOT))
    cmd = [sys.executable, "-m", "mypy", "--no-error-summary"]
    ok = subprocess.run([*cmd, str(good)], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    out = subprocess.run([*cmd, str(bad)], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert out.returncode == 1
    assert '"WallSection" has no attribute "stiffnes_N_per_m"' in out.stdout
    assert "bad.py:9: error: Incompatible return value type" in out.stdout
