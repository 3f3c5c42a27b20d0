"""`passive-haptic check`: the CI gate researchers put in their own pipelines.

That the shipped scenarios pass their own bounds is CI's last line (`.ci/run`:
`passive-haptic check scenarios/`), not repeated here; these check what that line cannot: a
violated bound fails, per-controller and per-brake bounds, bad bounds are input errors."""

import pytest

from passive_haptic import cli
from passive_haptic.cli import check
from tests.conftest import SCENARIO_DIR


def _write(tmp_path, expect: str, name="s.toml"):
    text = (SCENARIO_DIR / "pullout_50hz.toml").read_text().split("[expect]")[0]
    text = text.replace("duration_s = 2.0", "duration_s = 1.0")
    path = tmp_path / name
    path.write_text(text + expect)
    return path


def test_a_violated_bound_fails_with_exit_1(tmp_path, capsys):
    path = _write(tmp_path, "[expect]\nmax_penetration_m = { max = 1e-6 }\n")
    assert cli.main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "1 failed" in out


def test_per_controller_bounds_run_each_named_controller(tmp_path, capsys):
    path = _write(
        tmp_path,
        "[expect]\nbrake_energy_J = { max = 0.0 }\n\n"
        "[expect.direct]\nmax_penetration_m = { max = 1e-6 }\n\n[expect.none]\n",
    )
    assert cli.main(["check", str(path)]) == 1
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[1:-1]]
    by_controller = {}
    for row in rows:
        by_controller.setdefault(row[1], []).append(row[-1])
    assert by_controller["none"] == ["pass"]
    assert by_controller["direct"] == ["pass", "FAIL"]


def test_per_brake_metrics_are_bounded_by_name(tmp_path):
    path = _write(tmp_path, "[expect]\nstick_fraction_brake1 = { min = 0.0, max = 1.0 }\n")
    assert cli.main(["check", str(path)]) == 0


@pytest.mark.parametrize(
    "expect,message",
    [
        ("[expect]\nmax_penetraton_m = { max = 1 }\n", "did you mean 'max_penetration_m'"),
        ("[expect]\nmax_penetration_m = 0.01\n", "must be a table like"),
        ("[expect]\nmax_penetration_m = { min = 2, max = 1 }\n", "min is greater than max"),
    ],
)
def test_bad_bounds_are_input_errors(tmp_path, capsys, expect, message):
    path = _write(tmp_path, expect)
    assert cli.main(["check", str(path)]) == 2
    assert message in capsys.readouterr().err


def test_evaluate_compares_both_sides():
    rows = check.evaluate(
        {"max_penetration_m": 0.001, "stick_fraction": [0.2, 0.9]},
        {"max_penetration_m": {"min": 0.0, "max": 0.002}, "stick_fraction_brake2": {"max": 0.5}},
    )
    assert [r[-1] for r in rows] == [True, True, False]


def test_a_scenario_without_bounds_is_reported_and_checking_nothing_fails(tmp_path, capsys):
    text = (SCENARIO_DIR / "pullout_50hz.toml").read_text().split("[expect]")[0]
    path = tmp_path / "noexp.toml"
    path.write_text(text.replace("duration_s = 2.0", "duration_s = 0.2"))
    assert cli.main(["check", str(path)]) == 1
    captured = capsys.readouterr()
    assert "no [expect] table: skipped" in captured.out
    assert "nothing was checked" in captured.err


def test_a_folder_named_like_a_scenario_is_not_read_as_one(tmp_path, capsys):
    (tmp_path / "sub.toml").mkdir()
    _write(tmp_path, "[expect]\nbrake_energy_J = { max = 0.0 }\n")
    assert cli.main(["check", str(tmp_path)]) == 0


def test_a_jammed_slide_is_warned_about_and_a_free_one_is_not(tmp_path, capsys):
    """Wall turned −5°: its normal lines up with R2− at the start, both brakes hold and the
    handle does not slide (docs/reproduction.md robustness range); +5° slides."""
    import math

    base = (SCENARIO_DIR / "plain_wall_50hz.toml").read_text().split("[expect]")[0]
    base = base.replace("duration_s = 4.0", "duration_s = 1.0")
    for deg, jammed in ((-5.0, True), (5.0, False)):
        a = math.radians(deg)
        text = base.replace("normal = [0.0, -1.0]", f"normal = [{math.sin(a)}, {-math.cos(a)}]")
        text = text.replace("direction = [1.0, 0.0]", f"direction = [{math.cos(a)}, {math.sin(a)}]")
        path = tmp_path / f"tilt{deg}.toml"
        path.write_text(text)
        assert cli.main(["run", str(path)]) == 0
        assert ("the device jammed" in capsys.readouterr().err) is jammed


def test_a_folder_is_searched_recursively(tmp_path, capsys):
    sub = tmp_path / "suite"
    sub.mkdir()
    _write(sub, "[expect]\nmax_penetration_m = { max = 1.0 }\n", name="nested.toml")
    assert cli.main(["check", str(tmp_path)]) == 0
    assert "1 passed" in capsys.readouterr().out
