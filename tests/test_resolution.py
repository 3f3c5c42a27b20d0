"""Validation and resolution (issue 17 item 5): `passive_haptic.config.loader` validates a
file without compiling its model or asking the controller registry; `sim.resolution` supplies
the model's values, the controller's keys and the workspace checks, with the messages the
loader gave before."""

import pickle

import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import registry
from passive_haptic.device import model
from passive_haptic.errors import ScenarioError
from passive_haptic.config import loader
from passive_haptic.sim import resolution


def _refuse(*args, **kwargs):
    raise AssertionError("validation called into the layers above it")


def test_validation_alone_compiles_no_model_and_asks_no_controller(monkeypatch):
    for name in ("model_defaults", "compiled_kinematics", "compiled_model", "_compiled"):
        monkeypatch.setattr(model, name, _refuse)
    monkeypatch.setattr(registry, "get", _refuse)
    monkeypatch.setattr(registry, "names", _refuse)
    for name in ("plain_wall_50hz", "five_bar_pter_plain_wall"):
        s = loader.load(name)
        assert not s.resolved
        assert s.device.link1_length_m is None and s.device.timestep_s is None  # the model's
        assert not s.with_overrides({"seed": 2}).resolved
    with pytest.raises(ScenarioError, match="only validated"):
        loader.load("plain_wall_50hz").substeps  # noqa: B018 (needs the model's timestep)


def test_resolution_fills_the_model_values_and_resolved_overrides_stay_resolved():
    validated = loader.load("plain_wall_50hz")
    resolved = resolution.resolve(validated)
    assert resolved.resolved and resolution.resolve(resolved) is resolved
    assert resolved == ph.load_scenario("plain_wall_50hz")
    assert resolved.source_sha256 == validated.source_sha256
    assert resolved.device.link1_length_m == pytest.approx(0.23)
    assert resolved.substeps == 4
    again = resolved.with_overrides({"device.link1_length_m": 0.25})
    assert again.resolved and again.device.link1_length_m == 0.25
    assert pickle.loads(pickle.dumps(resolved)).resolved  # workers get resolved scenarios


def _doc(**changes):
    doc = dict(loader.load("plain_wall_50hz").document)
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        doc[section] = {**doc.get(section, {}), key: value}
    return doc


@pytest.mark.parametrize(
    "changes,message",
    [
        ({"controller__kind": "direkt"}, "unknown controller 'direkt'"),
        ({"controller__bogus_gain": 1.0}, "unknown key 'bogus_gain' in [controller]"),
        ({"expect__direkt": {"contact_count": {"max": 1}}}, "[expect.direkt]: unknown controller"),
        ({"operator__start_m": [1.0, 0.1]}, "is outside the workspace"),
    ],
    ids=["kind", "controller key", "expect table", "workspace"],
)
def test_what_needs_the_layers_above_passes_validation_and_fails_resolution(changes, message):
    doc = _doc(**changes)
    s = loader.from_dict(doc, "t.toml")  # validation alone: nothing above is asked
    assert not s.resolved
    with pytest.raises(ScenarioError) as err:
        resolution.resolve(s)
    assert message in str(err.value) and str(err.value).startswith("t.toml: ")
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")):
        ph.scenario_from_dict(doc, "t.toml")  # the public loader resolves: same message


def test_a_plugin_key_validates_only_once_its_controller_is_registered():
    class WithGain(ph.Controller):
        name = "with_gain_for_resolution_test"
        PARAMETERS = (loader.schema.Key("gain_for_resolution_test", "float", 1.0, doc="g", low=0.0),)

    doc = _doc(controller__gain_for_resolution_test=2.0)
    assert not loader.from_dict(doc).resolved  # deferred, not refused
    with pytest.raises(ScenarioError, match="unknown key 'gain_for_resolution_test'"):
        ph.scenario_from_dict(doc)
    ph.register(WithGain)
    try:
        s = ph.scenario_from_dict(doc)
        assert s.controller.gain_for_resolution_test == 2.0
    finally:
        registry.unregister(WithGain.name)
