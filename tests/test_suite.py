"""The task suite: the leaderboard (hand-made rows judged by the criteria, shares, failing
tasks), the `suite` command end to end on a shortened two-task copy, and the physics battery over
every suite task under `none`. The criteria themselves are tested in tests/test_criteria.py."""

import csv
import math
import re

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.analysis import criteria
from passive_haptic.cli.app import main as cli_main
from passive_haptic.cli.suite import parse_seeds
from passive_haptic.errors import ScenarioError
from passive_haptic.suite.leaderboard import CRITERIA, judge_row, leaderboard
from tests.conftest import slow_except

SUITE_DIR = resources.scenarios_dir() / "suite"
SUITE = sorted(SUITE_DIR.glob("*.toml"))
MM = 1e-3
TASK = ph.load_scenario("plain_wall_m8_50hz")  # operator: 0.03 m/s, 5 mm press, 3 N
BRAKE_WORK_PER_TICK_J = 1e-10  # the bound on one tick's brake work


def _row(controller="direct", task="t", seed=0, **metrics):
    base = {
        "task": task,
        "seed": seed,
        "controller": controller,
        "error": "",
        "contact_count": 1,
        "passivity_displayed_min_J": 0.0,
        "surface_error_rms_m": 0.2 * MM,
        "surface_error_in_max_m": 0.5 * MM,
        "surface_error_out_max_m": 0.1 * MM,
        "first_contact_penetration_m": 0.6 * MM,
        "chatter_rms_m_per_s": 1e-3,
        "stall_fraction": 0.0,
        "travel_fraction": 0.95,
        "tangential_distance_m": 0.95 * 0.03 * 4.0,
        "sim_time_s": 4.0,
        "mean_tangential_hand_force_N": 1.0,
    }
    base.update(metrics)
    return base


def test_a_row_is_judged_by_the_criteria_on_its_own():
    assert judge_row(_row(), TASK) == dict.fromkeys(criteria.KEYS, True)
    assert judge_row(_row(contact_count=3), TASK)["smooth"] is False
    assert not any(judge_row(_row(error="SimulationError: x"), TASK).values())
    assert judge_row(_row(contact_count=math.nan), TASK)["smooth"] is False


def test_csv_strings_are_judged_like_numbers():
    row = _row(travel_fraction=0.7, tangential_distance_m=0.7 * 0.03 * 4.0)
    assert judge_row({k: str(v) for k, v in row.items()}, TASK) == judge_row(row, TASK)
    assert judge_row(row, TASK)["free"] is False


def test_leaderboard_shares_force_failing_tasks_and_per_task_grid():
    rows = [
        _row("none", task="a", seed=0, contact_count=9),
        _row("none", task="b", seed=0, travel_fraction=0.1, tangential_distance_m=0.1 * 0.12),
        _row("direct", task="a", seed=0, contact_count=5, mean_tangential_hand_force_N=1.2),
        _row("direct", task="b", seed=0, passivity_displayed_min_J=-1.0, mean_tangential_hand_force_N=1.4),
        _row("direct", task="b", seed=1, error="boom"),
        _row("direct", task="b", seed=2),
    ]
    board = {b.controller: b for b in leaderboard(rows, {"a": TASK, "b": TASK})}
    assert list(board) == ["none", "direct"]
    d = board["direct"]
    assert d.runs == 4
    assert d.shares == pytest.approx(
        {"smooth": 2 / 4, "passive": 2 / 4, "on_surface": 3 / 4, "free": 3 / 4, "all": 1 / 4}
    )
    assert d.mean_tangential_hand_force_N == pytest.approx(1.2)  # the failed run is left out
    assert d.failing_tasks == {"smooth": ["a", "b"], "passive": ["b"], "on_surface": ["b"], "free": ["b"]}
    assert d.per_task == pytest.approx({"a": 0.0, "b": 1 / 3})
    assert board["none"].shares["all"] == 0.0
    assert board["none"].failing_tasks["smooth"] == ["a"] and board["none"].failing_tasks["free"] == ["b"]
    assert set(CRITERIA) == set(criteria.KEYS)


@pytest.mark.parametrize(
    "spec,seeds", [("0-5", [0, 1, 2, 3, 4, 5]), ("3", [3]), ("0,3,7-8", [0, 3, 7, 8]), ("1-2,2", [1, 2])]
)
def test_seed_specs(spec, seeds):
    assert parse_seeds(spec) == seeds


@pytest.mark.parametrize("spec", ["", "5-2", "a", "-1", "0-", "1,,2"])
def test_bad_seed_specs_are_bad_input(spec):
    with pytest.raises(ScenarioError, match="--seeds"):
        parse_seeds(spec)


@pytest.fixture
def short_suite(tmp_path):
    """Two shipped tasks, copied and shortened to 0.5 s (their bounds dropped: a short run
    proves nothing about them)."""
    folder = tmp_path / "suite"
    folder.mkdir()
    for name in ("plane_50hz", "disc_convex"):
        text = (SUITE_DIR / f"{name}.toml").read_text()
        text = re.sub(r"(?m)^duration_s = .*$", "duration_s = 0.5", text)
        text = text.split("\n[expect]")[0] + "\n"
        (folder / f"{name}.toml").write_text(text)
    return folder


@pytest.mark.slow
def test_suite_command_runs_tasks_x_controllers_x_seed(short_suite, tmp_path, capsys):
    out, plot = tmp_path / "results.csv", tmp_path / "board.png"
    code = cli_main(
        [
            "suite",
            str(short_suite),
            "--controllers",
            "direct,indirect_robust",
            "--seeds",
            "2",
            "--workers",
            "1",
            "--out",
            str(out),
            "--plot",
            str(plot),
        ]
    )
    assert code == 0
    rows = list(csv.DictReader(out.open()))
    assert sorted((r["task"], r["controller"]) for r in rows) == sorted(
        (t, c) for t in ("plane_50hz", "disc_convex") for c in ("direct", "indirect_robust")
    )
    assert {r["seed"] for r in rows} == {"2"} and not any(r["error"] for r in rows)
    printed = capsys.readouterr()
    board_lines = [ln.split()[0] for ln in printed.out.splitlines()[1:3]]
    assert board_lines == ["direct", "indirect_robust"]
    assert "all" in printed.out.splitlines()[0].split()
    assert "4/4" in printed.err  # progress on stderr
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args,message",
    [
        (["--controllers", "direkt"], "unknown controller 'direkt'"),
        (["--seeds", "3-1"], "--seeds"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_suite_bad_input_exits_2_with_a_message(short_suite, tmp_path, capsys, args, message):
    code = cli_main(["suite", str(short_suite), *args, "--out", str(tmp_path / "r.csv")])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r.csv").exists()


def test_suite_on_an_empty_folder_exits_2(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    code = cli_main(["suite", str(tmp_path / "empty"), "--out", str(tmp_path / "r.csv")])
    assert code == 2
    assert "no .toml scenario files" in capsys.readouterr().err


PENETRATION_KEYS = {"max_penetration_m", "steady_penetration_m"}


def test_the_shipped_suite_bounds_penetration_in_common_tables_only():
    assert len(SUITE) >= 8
    for path in SUITE:
        expect = ph.load_scenario(path).expect
        assert {"max_penetration_m", "brake_energy_J"} <= set(expect["*"]), path.name
        named = set(expect) - {"*"}
        for kind in named:  # guard tables: contacts, passivity, stick fractions, never depth
            assert not PENETRATION_KEYS & set(expect[kind]), (path.name, kind)
        if named:  # `check` runs named controllers only: none must stay among them
            assert "none" in named, path.name


class _LazyRuns(dict):
    """none_runs[stem]: the suite task under `none`, run on first use."""

    def __missing__(self, stem):
        self[stem] = ph.run_scenario(
            ph.load_scenario(next(p for p in SUITE if p.stem == stem)), controller="none"
        )
        return self[stem]


@pytest.fixture(scope="module")
def none_runs():
    return _LazyRuns()


@pytest.mark.parametrize("path", slow_except(SUITE, {"plane_50hz"}, ids=[p.stem for p in SUITE]))
def test_suite_task_under_none_keeps_the_physics_invariants(none_runs, path):
    result = none_runs[path.stem]
    assert result.completed
    assert result.recording.n == result.scenario.n_ticks
    assert np.isfinite(result.recording.table).all()
    energy = result.recording["brake_energy_J"]
    assert result.metrics["brake_energy_J"] <= 0.0
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    assert all(w.number == 0 for w in result.physics.data.ptr.warning), "MuJoCo warning"
    for name in ("max_penetration_m", "passivity_min_J", "tangential_distance_m"):
        assert math.isfinite(result.metrics[name]), name


@pytest.mark.parametrize("path", slow_except(SUITE, {"plane_50hz"}, ids=[p.stem for p in SUITE]))
def test_suite_task_under_none_brake_power_is_never_positive(none_runs, path):
    energy = none_runs[path.stem].recording["brake_energy_J"]
    # With MuJoCo's default friction row this reached +1.6e-7 J (square_corners, docs/findings/brake-work.md);
    # the hard row (brake_friction_row = "hard") keeps it under the bound on every task.
    assert np.all(np.diff(energy) <= BRAKE_WORK_PER_TICK_J), "brake power must be ≤ 0 at every tick"
