"""Everyday command-line use: `--set KEY=VALUE` on run, compare, check and suite (validated like
a file), and `run --signals FILE.csv|FILE.parquet`."""

import json
import sys

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.cli.app import main as cli_main
from passive_haptic.cli.overrides import parse_sets
from passive_haptic.errors import ScenarioError
from passive_haptic.output.signals import column_names, read_csv
from passive_haptic.sim.recording import SIGNALS

SHORT = ["--set", "duration_s=0.2"]


@pytest.mark.parametrize(
    "items,expected",
    [
        (["device.ft_noise_N=0.1"], {"device.ft_noise_N": 0.1}),
        (["wall.center_m=[0.1,0.2]"], {"wall.center_m": [0.1, 0.2]}),
        (["controller.kind=direct"], {"controller.kind": "direct"}),  # a bare word is a string
        (["controller.kind='direct'", "seed=3"], {"controller.kind": "direct", "seed": 3}),
        (["expect.max_penetration_m={ max = 0.01 }"], {"expect.max_penetration_m": {"max": 0.01}}),
        (["seed=1", "seed=2"], {"seed": 2}),
        (["wall.side=inside"], {"wall.side": "inside"}),
    ],
)
def test_set_values_are_toml(items, expected):
    assert parse_sets(items) == expected


@pytest.mark.parametrize(
    "item,message",
    [
        ("seed", "expected KEY=VALUE"),
        ("=3", "expected KEY=VALUE"),
        ("seed=", "no value"),
        ("wall..x=1", "not a dotted scenario key"),
        ("wall.center_m=[0.1", "not a TOML value"),
        ("wall.center_m=0.1 0.2", "not a TOML value"),
    ],
)
def test_malformed_set_is_bad_input(item, message):
    with pytest.raises(ScenarioError, match=message):
        parse_sets([item])


def test_run_with_set_changes_the_scenario_and_json_says_so(tmp_path):
    out = tmp_path / "m.json"
    code = cli_main(["run", "plane_50hz", *SHORT, "--set", "controller.kind=direct", "--json", str(out)])
    assert code == 0
    metrics = json.loads(out.read_text())
    assert metrics["controller"] == "direct" and metrics["sim_time_s"] == pytest.approx(0.2)


@pytest.mark.parametrize("command", ["run", "compare", "check", "suite"])
@pytest.mark.parametrize(
    "item,key",
    [
        ("wall.stiffness_N_per_m=abc", "wall.stiffness_N_per_m"),
        ("wall.nope=1", "nope"),
        ("device.ft_noise_N=-1", "device.ft_noise_N"),
    ],
)
def test_every_command_rejects_a_bad_set_with_exit_2_naming_the_key(command, item, key, tmp_path, capsys):
    target = {
        "run": ["plane_50hz"],
        "compare": ["plane_50hz", "--plot", str(tmp_path / "c.png")],
        "check": [str(ph.load_scenario("plane_50hz").source)],
        "suite": ["--out", str(tmp_path / "r.csv")],
    }[command]
    code = cli_main([command, *target, "--set", item])
    assert code == 2
    err = capsys.readouterr().err
    assert key in err and "--set" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_check_applies_set_to_every_file(capsys):
    path = str(ph.load_scenario("plane_50hz").source)
    # a bound no run can meet, set from the command line: check fails (exit 1) on it
    code = cli_main(["check", path, *SHORT, "--set", "expect.max_penetration_m={ max = 0.0 }"])
    assert code == 1
    assert "FAIL" in capsys.readouterr().out


def test_signals_csv_has_every_signal_with_units_and_reads_back_exactly(tmp_path):
    out = tmp_path / "s.csv"
    assert cli_main(["run", "disc_convex", *SHORT, "--signals", str(out)]) == 0
    cols = read_csv(out)
    assert list(cols) == column_names()
    assert len(column_names()) == sum(w for _, w in SIGNALS)
    for name in (
        "t_s",
        "handle_pos_x_m",
        "brake_torque_brake2_N_m",
        "q_joint1_rad",
        "shaft_rate_est_brake1_rad_per_s",
        "hand_force_meas_y_N",
        "passivity_J",
    ):
        assert name in cols
    result = ph.run_scenario(ph.load_scenario("disc_convex").with_overrides({"duration_s": 0.2}))
    assert np.array_equal(cols["handle_pos_y_m"], result.recording["handle_pos_m"][:, 1])
    assert np.array_equal(cols["alpha"], result.recording["alpha"])


def test_signals_parquet_when_pyarrow_is_there(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "s.parquet"
    assert cli_main(["run", "plane_50hz", *SHORT, "--signals", str(out)]) == 0
    table = pq.read_table(out)
    assert table.column_names == column_names() and table.num_rows == 200


def test_signals_parquet_without_pyarrow_is_bad_input_before_the_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow → ImportError
    code = cli_main(["run", "plane_50hz", *SHORT, "--signals", str(tmp_path / "s.parquet")])
    assert code == 2
    err = capsys.readouterr().err
    assert "pyarrow" in err and ".csv" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["s.txt", "missing/s.csv"])
def test_signals_bad_name_is_bad_input_and_writes_nothing(tmp_path, capsys, name):
    code = cli_main(["run", "plane_50hz", *SHORT, "--signals", str(tmp_path / name)])
    assert code == 2
    assert name.split("/")[0] in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_list_long_prints_whole_descriptions(capsys):
    from passive_haptic import resources
    from passive_haptic.cli.app import main as cli_main

    assert cli_main(["list", "--long"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    import tomllib

    for name, path in resources.shipped_scenarios().items():
        description = " ".join(tomllib.loads(path.read_text(encoding="utf-8")).get("description", "").split())
        assert description in out, name  # whole, never cut with an ellipsis
