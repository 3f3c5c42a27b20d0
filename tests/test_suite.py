"""The task suite: leaderboard criteria (hand-made rows on both sides of every boundary), the
`suite` command end to end on a shortened two-task copy, and the physics battery over every
suite task under `none`."""

import csv
import math
import re

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.cli.app import main as cli_main
from passive_haptic.cli.suite import parse_seeds
from passive_haptic.errors import ScenarioError
from passive_haptic.studies.leaderboard import CRITERIA, judge, leaderboard

SUITE_DIR = resources.scenarios_dir() / "suite"
SUITE = sorted(SUITE_DIR.glob("*.toml"))
MM = 1e-3


def _row(controller="direct", task="t", seed=0, **metrics):
    base = {
        "task": task,
        "seed": seed,
        "controller": controller,
        "error": "",
        "contact_count": 1,
        "passivity_min_J": 0.5,
        "max_penetration_m": 1.0 * MM,
        "steady_penetration_m": 0.5 * MM,
        "tangential_distance_m": 0.1,
        "mean_tangential_hand_force_N": 1.0,
    }
    base.update(metrics)
    return base


REF = _row("none", max_penetration_m=2.0 * MM, tangential_distance_m=0.1)


@pytest.mark.parametrize("contacts,smooth", [(2, True), (3, False), (0, True)])
def test_smooth_means_at_most_two_wall_entries(contacts, smooth):
    assert judge(_row(contact_count=contacts), REF)["smooth"] is smooth


@pytest.mark.parametrize("energy,passive", [(0.0, True), (-1e-9, False), (3.0, True)])
def test_passive_means_passivity_min_not_negative(energy, passive):
    assert judge(_row(passivity_min_J=energy), REF)["passive"] is passive


@pytest.mark.parametrize("p_max_mm,bounded", [(2.3, True), (2.31, False)])
def test_bounded_max_against_the_reference_is_1_1_times_plus_0_1_mm(p_max_mm, bounded):
    # reference max 2 mm → bound 1.1 × 2 + 0.1 = 2.3 mm
    row = _row(max_penetration_m=p_max_mm * MM, steady_penetration_m=0.1 * MM)
    assert judge(row, REF)["bounded"] is bounded


@pytest.mark.parametrize("steady_mm,bounded", [(2.0, True), (2.01, False)])
def test_bounded_steady_against_the_reference_is_its_max(steady_mm, bounded):
    row = _row(max_penetration_m=2.0 * MM, steady_penetration_m=steady_mm * MM)
    assert judge(row, REF)["bounded"] is bounded


def test_bounded_needs_both_the_task_bounds_and_the_reference_rule():
    ref_max = REF["max_penetration_m"]
    tight = {
        "*": {"max_penetration_m": {"max": 0.5 * ref_max}},
        "direct": {"steady_penetration_m": {"max": 0.4 * ref_max}},
    }
    assert judge(_row(max_penetration_m=0.5 * ref_max, steady_penetration_m=0.4 * ref_max), REF, tight)[
        "bounded"
    ]
    assert not judge(_row(max_penetration_m=0.51 * ref_max, steady_penetration_m=0.1 * ref_max), REF, tight)[
        "bounded"
    ]
    assert not judge(_row(max_penetration_m=0.1 * ref_max, steady_penetration_m=0.41 * ref_max), REF, tight)[
        "bounded"
    ]
    # A loose CI guard never loosens the wall: deeper than no control fails all the same.
    loose = {"*": {"max_penetration_m": {"max": 10 * ref_max}, "steady_penetration_m": {"max": 10 * ref_max}}}
    assert not judge(_row(max_penetration_m=ref_max, steady_penetration_m=1.01 * ref_max), REF, loose)[
        "bounded"
    ]
    # the controller's own table applies to that controller only
    other = _row("indirect", max_penetration_m=0.1 * ref_max, steady_penetration_m=0.45 * ref_max)
    assert judge(other, REF, tight)["bounded"]


@pytest.mark.parametrize("distance,free", [(0.0901, True), (0.0899, False)])
def test_free_means_ninety_percent_of_the_uncontrolled_distance(distance, free):
    assert judge(_row(tangential_distance_m=distance), REF)["free"] is free


def test_a_failed_run_or_a_missing_reference_meets_nothing_that_needs_it():
    assert not any(judge(_row(error="SimulationError: x"), REF).values())
    alone = judge(_row(), None)
    assert alone["smooth"] and alone["passive"]
    assert not alone["bounded"] and not alone["free"]
    assert not judge(_row(), {**REF, "error": "boom"})["free"]
    assert not judge(_row(contact_count=math.nan), REF)["smooth"]


def test_leaderboard_shares_force_and_failing_tasks_per_controller():
    rows = [
        _row("none", task="a", seed=0),
        _row("none", task="b", seed=0),
        _row("direct", task="a", seed=0, contact_count=5, mean_tangential_hand_force_N=2.0),
        _row("direct", task="b", seed=0, tangential_distance_m=0.01, mean_tangential_hand_force_N=4.0),
        _row("direct", task="b", seed=1, error="boom"),
    ]  # no reference for seed 1 either
    board = {b.controller: b for b in leaderboard(rows)}
    assert list(board) == ["none", "direct"]
    d = board["direct"]
    assert d.runs == 3
    assert d.shares == pytest.approx({"smooth": 1 / 3, "passive": 2 / 3, "bounded": 2 / 3, "free": 1 / 3})
    assert d.mean_tangential_hand_force_N == pytest.approx(3.0)  # the failed run is left out
    assert d.failing_tasks == {"smooth": ["a", "b"], "passive": ["b"], "bounded": ["b"], "free": ["b"]}
    assert board["none"].shares == {c: 1.0 for c in CRITERIA}


def test_leaderboard_matches_references_by_task_and_seed_even_from_csv_strings():
    rows = [
        {k: str(v) for k, v in _row("none", seed=s, tangential_distance_m=d).items()}
        for s, d in ((0, 0.1), (1, 0.2))
    ]
    rows.append({k: str(v) for k, v in _row(seed=1, tangential_distance_m=0.15).items()})
    board = {b.controller: b for b in leaderboard(rows)}
    assert board["direct"].shares["free"] == 0.0  # 0.15 < 0.9 × 0.2 (seed 1), not × 0.1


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


def test_suite_command_runs_tasks_x_controllers_x_seed_with_none_added(short_suite, tmp_path, capsys):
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
        (t, c) for t in ("plane_50hz", "disc_convex") for c in ("none", "direct", "indirect_robust")
    )
    assert {r["seed"] for r in rows} == {"2"} and not any(r["error"] for r in rows)
    printed = capsys.readouterr()
    board_lines = [ln.split()[0] for ln in printed.out.splitlines()[1:4]]
    assert board_lines == ["none", "direct", "indirect_robust"]
    assert "3/6 runs" in printed.err or "6/6 runs" in printed.err  # progress on stderr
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


def test_guard_tables_leave_the_leaderboard_verdicts_unchanged():
    # A per-controller table without penetration keys must judge every row like the common
    # table alone, on both sides of each penetration bound the common table sets.
    guarded = [p for p in SUITE if set(ph.load_scenario(p).expect) - {"*"}]
    assert guarded
    for path in guarded:
        expect = ph.load_scenario(path).expect
        common = {"*": expect["*"]}
        bound = expect["*"]["max_penetration_m"]["max"]
        for kind in set(expect) - {"*"}:
            for p_max in (0.5 * bound, bound, bound * 1.001):
                row = _row(kind, max_penetration_m=p_max, steady_penetration_m=0.1 * MM)
                ref = _row("none", max_penetration_m=p_max)
                assert judge(row, ref, expect) == judge(row, ref, common), (path.name, kind)
            with_depth = {**expect, kind: {"max_penetration_m": {"max": 0.5 * bound}}}
            row = _row(kind, max_penetration_m=0.75 * bound, steady_penetration_m=0.1 * MM)
            ref = _row("none", max_penetration_m=bound)
            # the same row fails once a guard table bounds depth: the test could fail
            assert judge(row, ref, with_depth)["bounded"] is False
            assert judge(row, ref, expect)["bounded"] is True


@pytest.fixture(scope="module")
def none_runs():
    return {p.stem: ph.run_scenario(ph.load_scenario(p), controller="none") for p in SUITE}


@pytest.mark.parametrize("path", SUITE, ids=[p.stem for p in SUITE])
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


# Measured (`none`, seed 0): the per-tick brake work rises by up to 3.4e-10 J (disc_convex),
# 6.9e-11 J (hole_concave), 4.0e-8 J (replay_hand) and 1.6e-7 J (square_corners) on some ticks,
# while the net work stays ≤ 0 (test above). Cause, measured per physics step
# (docs/brake-work.md): MuJoCo's regularized friction row, not the brake lag's arithmetic:
# square_corners/replay_hand: brake 1 slipping at −0.03 rad/s while its torque ramps up through
# the lag, the shaft decelerating (~9 rad/s²) faster than the row's reference deceleration
# (2/solreffriction timeconst × |θ̇| ≈ 3 rad/s²), so the row pushes along the motion;
# disc_convex/hole_concave: a stuck brake at its 1 N·m limit holding ~0.16 N·m while creeping
# 0.4–2 µm/s in the direction of its own force (the noslip residual). The five-bar's remedy
# (solreffriction 1 ms, solimpfriction 0.9999) changes the arm's plain-wall runs (contacts 21 →
# 31 under none) and is not applied; marked strict so a fix shows up here.
PER_TICK_OPEN = {"disc_convex", "hole_concave", "replay_hand", "square_corners"}


@pytest.mark.parametrize(
    "path",
    [
        pytest.param(p, marks=pytest.mark.xfail(strict=True, reason="open: per-tick brake work > 0"))
        if p.stem in PER_TICK_OPEN
        else p
        for p in SUITE
    ],
    ids=[p.stem for p in SUITE],
)
def test_suite_task_under_none_brake_power_is_never_positive(none_runs, path):
    energy = none_runs[path.stem].recording["brake_energy_J"]
    assert np.all(np.diff(energy) <= 1e-12), "brake power must be ≤ 0 at every tick"
