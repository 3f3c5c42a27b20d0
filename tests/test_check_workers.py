"""`passive-haptic check --workers N`: the same table for any N; bad N is input error."""

import pytest

from passive_haptic.cli import app


def _table(capsys, *args):
    rc = app.main(["check", *args])
    return rc, capsys.readouterr().out


@pytest.mark.slow
def test_two_workers_print_the_same_table_as_one(capsys):
    names = ["plain_wall_50hz", "pullout_50hz", "suite/disc_convex"]
    rc1, one = _table(capsys, *names)
    rc2, two = _table(capsys, *names, "--workers", "2")
    assert (rc1, one) == (rc2, two)
    assert " passed, 0 failed" in one and one.count("\n") > 4


def test_workers_below_one_is_bad_input(capsys):
    rc = app.main(["check", "plain_wall_50hz", "--workers", "0"])
    assert rc == 2
    assert "--workers: expected a whole number ≥ 1, got 0" in capsys.readouterr().err


def test_a_failed_run_fails_the_check_and_names_the_error(tmp_path, capsys, monkeypatch):
    from passive_haptic.suite import sweep

    def failing(task):
        return {"run": task.index, "controller": task.controller, "error": "SimulationError: boom"}

    monkeypatch.setattr(sweep, "run_task", failing)
    rc, out = _table(capsys, "plain_wall_50hz")
    assert rc == 1
    assert "run failed: SimulationError: boom" in out
