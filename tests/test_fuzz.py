"""Property-based tests (issue 6, item 6): random and mutated scenario documents and files.

Whatever the input, the outcome is one of: a completed run, a `ScenarioError` (bad input, exit 2)
or a `SimulationError` (a run that failed cleanly, with its time: exit 1). Never another
exception, which the command line would print as a traceback. Runs are kept short (50 ms of
simulated time at most, a bounded number of physics steps) so the whole file takes seconds.
"""

import copy
import math
import pathlib

import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

import passive_haptic as ph
from passive_haptic.config import schema
from passive_haptic.sim import resolution as scenario_mod  # validated and resolved, as the CLI loads
from passive_haptic.analysis.metrics import METRIC_NAMES
from tests.test_validation import BASE, toml_text

MAX_PHYSICS_STEPS = 20_000  # per fuzzed run (about 10 ms of wall time per 1000)
MAX_DURATION_S = 0.05

# The valid document every mutation starts from: 0.5 mm from the wall, so that 50 ms reach it
# and the controllers' in-contact branches run.
START = copy.deepcopy(BASE)
START["operator"]["start_m"] = [0.055, 0.2245]

KEYS = [(section, key) for section, keys in schema.SECTIONS.items() for key in keys]
SECTIONS = [s for s in schema.SECTIONS if s] + ["expect"]

finite = st.floats(allow_nan=False, allow_infinity=False)
junk = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=6,
)


def numbers(key: schema.Key):
    """Numbers around and inside the key's documented range, edges included."""
    lo = key.low if key.low is not None else -1e3
    hi = key.high if key.high is not None else 1e3
    edges = [lo, hi, 0.0, -1.0, 1.0, lo * 0.5 + hi * 0.5]
    inside = st.floats(min_value=lo, max_value=hi, allow_nan=False)
    if key.kind == "int":
        return st.integers(min_value=int(max(lo, -(2**62))) - 2, max_value=int(min(hi, 2**62)) + 2)
    return st.sampled_from(edges) | inside | st.floats()


def values_for(key: schema.Key):
    if key.kind in ("float", "int"):
        plain = numbers(key)
    elif key.kind == "str":
        plain = (
            st.sampled_from(key.choices)
            if key.choices
            else st.sampled_from(["none", "tdpc", "direct", "indirect", "coupled_tendon_arm/scene.xml", "x"])
        )
    elif key.kind == "bool":
        plain = st.booleans()
    elif key.kind == "vec2":
        plain = st.lists(st.floats(min_value=-0.5, max_value=0.5), min_size=2, max_size=2)
    elif key.kind == "floats":
        plain = st.lists(st.floats(min_value=0.0, max_value=0.1), min_size=1, max_size=4)
    else:  # vec2s
        plain = st.lists(
            st.lists(st.floats(min_value=-5, max_value=5), min_size=2, max_size=2), min_size=1, max_size=4
        )
    return plain | junk  # mostly plausible, sometimes anything


@st.composite
def mutation(draw):
    what = draw(st.sampled_from(["set", "set", "set", "delete", "unknown", "section"]))
    if what in ("set", "delete"):
        section, key = draw(st.sampled_from(KEYS))
        value = draw(values_for(key)) if what == "set" else None
        return what, section, key.name, value
    if what == "unknown":
        return what, draw(st.sampled_from([""] + SECTIONS)), draw(st.text(min_size=1, max_size=8)), draw(junk)
    return what, draw(st.sampled_from(SECTIONS)), None, draw(junk)


def mutate(doc: dict, mutations) -> dict:
    doc = copy.deepcopy(doc)
    for what, section, name, value in mutations:
        node = doc if section == "" else doc.setdefault(section, {})
        if not isinstance(node, dict):
            continue
        if what == "set" or what == "unknown":
            node[name] = value
        elif what == "delete":
            node.pop(name, None)
        else:
            doc[section] = value
    return doc


def outcome(run_document) -> str:
    """Validates, then (if valid and cheap enough) runs briefly; returns what happened."""
    try:
        scenario = run_document()
    except ph.ScenarioError as err:
        assert str(err), "a ScenarioError must say what is wrong"
        return "invalid"
    duration = min(scenario.duration_s, max(MAX_DURATION_S, scenario.control_period_s))
    try:
        if duration != scenario.duration_s:
            scenario = scenario.with_overrides({"duration_s": duration})
    except ph.ScenarioError:
        return "invalid"
    if scenario.n_ticks * scenario.substeps > MAX_PHYSICS_STEPS:
        return "valid, not run (too many physics steps)"
    try:
        result = ph.run_scenario(scenario)
    except ph.ScenarioError:  # e.g. a model file that does not compile
        return "invalid at build"
    except ph.SimulationError as err:
        assert err.sim_time_s is not None and math.isfinite(err.sim_time_s)
        return "run failed cleanly"
    assert result.completed
    assert set(METRIC_NAMES) <= set(result.metrics)
    assert result.recording.n == scenario.n_ticks
    return "completed"


FUZZ = settings(
    max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)


@pytest.mark.slow
@FUZZ
@given(st.lists(mutation(), min_size=1, max_size=4))
@example([("set", "wall", "update_rate_hz", 1.1125369292536007e-308)])  # found: 1000/1e-308 = inf
def test_mutated_documents_run_or_fail_cleanly(mutations):
    doc = mutate(START, mutations)
    event(outcome(lambda: ph.scenario_from_dict(doc, "fuzz.toml")))


@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from([k.name for k in schema.TOP] + SECTIONS) | st.text(max_size=6), junk, max_size=6
    )
)
def test_random_documents_are_rejected_cleanly(doc):
    event(outcome(lambda: ph.scenario_from_dict(doc, "fuzz.toml")))


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> pathlib.Path:
    return tmp_path_factory.mktemp("fuzz") / "scenario.toml"


@st.composite
def garbled_text(draw):
    """The valid file with a few characters deleted, inserted or replaced."""
    text = toml_text(START)
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["delete", "insert", "replace"]))
        char = draw(st.sampled_from(list("[]{}=\"., \n#0123456789e-+abc\\'")) | st.characters())
        if op == "delete":
            text = text[:i] + text[i + 1 :]
        elif op == "insert":
            text = text[:i] + char + text[i:]
        else:
            text = text[:i] + char + text[i + 1 :]
    return text


@FUZZ
@given(text=garbled_text())
def test_garbled_files_run_or_fail_cleanly(scratch, text):
    scratch.write_text(text, encoding="utf-8", errors="surrogatepass")
    event(outcome(lambda: scenario_mod.load(scratch)))


@settings(max_examples=60, deadline=None)
@given(data=st.binary(max_size=64))
def test_arbitrary_bytes_are_rejected_cleanly(scratch, data):
    scratch.write_bytes(data)
    event(outcome(lambda: scenario_mod.load(scratch)))
