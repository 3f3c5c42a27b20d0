"""The tuning and held-out sets of the extensions' re-tune (passive_haptic_lab/tuning_sets.py): disjoint, and
the held-out set really is out of the tuning set's reach."""

import json

import pytest

from passive_haptic import resources
from passive_haptic_lab import tuning_sets as ts


def _key(case):
    name, seed, overrides = case
    return (str(resources.resolve_scenario(name).resolve()), seed, json.dumps(overrides, sort_keys=True))


def _task(case):
    return str(resources.resolve_scenario(case[0]).resolve())


def test_the_sets_share_no_case():
    tuning = {_key(c) for c in ts.TUNING}
    held = [_key(c) for c in ts.HELD_OUT]
    assert len(tuning) == len(ts.TUNING) and len(set(held)) == len(held), "a set repeats a case"
    assert tuning.isdisjoint(held)


def test_no_perturbed_value_of_the_held_out_set_is_tuned_on():
    tuned: dict[str, set] = {}
    for _, _, overrides in ts.TUNING:
        for k, v in overrides.items():
            tuned.setdefault(k, set()).add(json.dumps(v))
    for case in ts.HELD_OUT:
        for k, v in case[2].items():
            assert json.dumps(v) not in tuned.get(k, set()), (ts.label(case), k)


def test_held_out_has_tasks_and_seeds_the_tuning_set_never_runs():
    tuning_tasks = {_task(c) for c in ts.TUNING}
    held_tasks = {_task(c) for c in ts.HELD_OUT}
    assert len(held_tasks - tuning_tasks) >= 10
    assert {c[1] for c in ts.HELD_OUT} - {c[1] for c in ts.TUNING} >= {4, 5}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ts.SETS))
def test_every_case_loads_and_both_devices_are_in_each_set(name):
    models = set()
    for case in ts.SETS[name]:
        scenario = ts.scenario(case)
        assert scenario.seed == case[1]
        models.add(scenario.device.model)
    assert any("five_bar" in m for m in models) and any("coupled_tendon_arm" in m for m in models)
    assert any("pter" in m for m in models)
