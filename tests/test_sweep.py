"""`passive-haptic sweep` and `passive_haptic.suite.sweep`: grid parsing, expansion, parallel runs that
give the same rows as serial ones, failed runs recorded as rows, CSV and plot, and the optional
Dask path against a LocalCluster. Throughput (2 workers vs 1) is measured by
benchmarks/sweep_scaling.py, not asserted here."""

import csv
import math

import pytest

import passive_haptic as ph
from passive_haptic import cli
from passive_haptic.suite import sweep
from passive_haptic.control.controllers import Controller, registry
from passive_haptic.errors import ScenarioError, SimulationError
from tests.conftest import SCENARIO_DIR

PLAIN = SCENARIO_DIR / "plain_wall_50hz.toml"


@pytest.fixture(scope="module")
def short():
    return ph.load_scenario(PLAIN).with_overrides({"duration_s": 0.4})


class FailsInContact(Controller):
    """Raises as soon as the held VE sample is inside the wall (a run that fails midway)."""

    name = "fails_in_contact"

    def alpha(self, s):
        if s.in_wall:
            raise SimulationError("test controller fails in contact", s.t_s)
        return 1.0


@pytest.fixture
def failing_controller():
    ph.register(FailsInContact)
    yield FailsInContact.name
    registry.unregister(FailsInContact.name)


def same_row(a: dict, b: dict, ignore=("wall_time_s",)) -> bool:
    if set(a) != set(b):
        return False
    for key in set(a) - set(ignore):
        x, y = a[key], b[key]
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
            continue
        if x != y:
            return False
    return True


def test_parse_grid_reads_toml_values():
    grid = sweep.parse_grid(
        [
            "wall.update_rate_hz=20,50",
            "device.brake_response_time_s=1e-2,0.02",
            "device.brake_response_reading=rise_10_90,time_constant",
            "operator.start_m=[0.06,0.215],[0.08, 0.215]",
            "device.noslip_iterations=10",
            "x.flag=true",
        ]
    )
    assert grid["wall.update_rate_hz"] == [20, 50]
    assert grid["device.brake_response_time_s"] == [0.01, 0.02]
    assert grid["device.brake_response_reading"] == ["rise_10_90", "time_constant"]
    assert grid["operator.start_m"] == [[0.06, 0.215], [0.08, 0.215]]
    assert grid["device.noslip_iterations"] == [10]
    assert grid["x.flag"] == [True]
    assert list(grid) == [
        "wall.update_rate_hz",
        "device.brake_response_time_s",
        "device.brake_response_reading",
        "operator.start_m",
        "device.noslip_iterations",
        "x.flag",
    ]


@pytest.mark.parametrize(
    "spec", ["wall.update_rate_hz", "=1,2", "wall.update_rate_hz=20,,50", "wall.update_rate_hz="]
)
def test_parse_grid_rejects_malformed_specs(spec):
    with pytest.raises(ScenarioError, match="--grid"):
        sweep.parse_grid([spec])


def test_parse_grid_rejects_a_key_given_twice():
    with pytest.raises(ScenarioError, match="twice"):
        sweep.parse_grid(["seed=1", "seed=2"])


def test_expand_is_the_cartesian_product_times_controllers(short):
    grid = sweep.parse_grid(["wall.update_rate_hz=20,50", "seed=0,1,2"])
    tasks = sweep.expand(short, grid, ["none", "direct"])
    assert len(tasks) == 2 * 3 * 2
    assert [t.index for t in tasks] == list(range(12))
    combos = {(t.params["wall.update_rate_hz"], t.params["seed"], t.controller) for t in tasks}
    assert len(combos) == 12
    t = tasks[-1]
    assert t.scenario.wall.update_rate_hz == 50 and t.scenario.seed == 2
    assert t.scenario.controller.kind == "direct"


def test_expand_defaults_to_the_scenarios_controller(short):
    tasks = sweep.expand(short, {"seed": [0, 1]})
    assert [t.controller for t in tasks] == [short.controller.kind] * 2


@pytest.mark.parametrize(
    "grid, controllers, match",
    [
        ({"wall.no_such_key": [1]}, None, "no_such_key"),
        ({"wall.update_rate_hz": [50, 7]}, None, "update_rate_hz=7"),  # 7 Hz does not divide 1 kHz
        ({"controller.kind": ["direct"]}, ["none"], "not both"),
        ({"seed": [0]}, ["nonesuch"], "unknown controller 'nonesuch'"),
    ],
)
def test_expand_rejects_bad_points_before_running(short, grid, controllers, match):
    with pytest.raises(ScenarioError, match=match):
        sweep.expand(short, grid, controllers)


@pytest.mark.slow
def test_two_workers_give_the_rows_of_one(short):
    tasks = sweep.expand(
        short, {"wall.update_rate_hz": [20, 50], "device.ft_noise_N": [0.0, 0.1]}, ["tdpc", "indirect"]
    )
    serial = sweep.run_sweep(tasks, workers=1)
    parallel = sweep.run_sweep(tasks, workers=2)
    assert [r["run"] for r in parallel] == list(range(len(tasks)))
    assert all(r["error"] == "" for r in serial)
    assert all(same_row(a, b) for a, b in zip(serial, parallel))
    # And the rows are the runs' own metrics.
    direct = ph.run_scenario(tasks[3].scenario)
    assert serial[3]["max_penetration_m"] == direct.metrics["max_penetration_m"]
    assert serial[3]["stick_fraction_brake2"] == direct.metrics["stick_fraction"][1]


@pytest.mark.slow
def test_failed_run_records_its_error_and_the_others_go_on(short, failing_controller):
    tasks = sweep.expand(short, {"seed": [0, 1]}, ["none", failing_controller])
    rows = sweep.run_sweep(tasks, workers=2)
    errors = {r["controller"]: r["error"] for r in rows}
    assert "test controller fails in contact" in errors[failing_controller]
    assert errors["none"] == ""
    good = [r for r in rows if r["controller"] == "none"]
    assert len(good) == 2 and all(r["max_penetration_m"] > 0.0 for r in good)


def test_progress_is_reported_for_every_run(short):
    calls = []
    tasks = sweep.expand(short, {"seed": [0, 1, 2]})
    sweep.run_sweep(tasks, workers=1, progress=lambda *a: calls.append(a))
    assert calls == [(1, 3, 0), (2, 3, 0), (3, 3, 0)]


def _read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_cli_writes_csv_and_plot(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    code = cli.main(
        [
            "sweep",
            str(PLAIN),
            "--grid",
            "wall.update_rate_hz=20,50",
            "--grid",
            "duration_s=0.3",
            "--controllers",
            "none,direct",
            "--workers",
            "2",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    rows = _read_csv(out)
    assert len(rows) == 4
    assert list(rows[0])[:4] == ["run", "wall.update_rate_hz", "duration_s", "controller"]
    assert list(rows[0])[-1] == "error"
    assert {"max_penetration_m", "passivity_min_J", "stick_fraction_brake1", "wall_time_s"} <= set(rows[0])
    assert [(r["wall.update_rate_hz"], r["controller"]) for r in rows] == [
        ("20", "none"),
        ("20", "direct"),
        ("50", "none"),
        ("50", "direct"),
    ]
    assert all(float(r["sim_time_s"]) == pytest.approx(0.3) and r["error"] == "" for r in rows)
    png = out.with_suffix(".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.csv", "sweep.png"]  # no temps
    assert "4/4 runs" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_csv_holds_exact_metrics(tmp_path, short):
    out = tmp_path / "s.csv"
    assert (
        cli.main(
            [
                "sweep",
                str(PLAIN),
                "--grid",
                "duration_s=0.4",
                "--controllers",
                "indirect",
                "--workers",
                "1",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    row = _read_csv(out)[0]
    direct = ph.run_scenario(short, controller="indirect").metrics
    assert float(row["passivity_min_J"]) == direct["passivity_min_J"]  # repr round-trips
    assert float(row["brake_energy_J"]) == direct["brake_energy_J"]


@pytest.mark.slow
def test_cli_exit_1_when_a_run_fails(tmp_path, failing_controller, capsys):
    out = tmp_path / "s.csv"
    code = cli.main(
        [
            "sweep",
            str(PLAIN),
            "--grid",
            "duration_s=0.4",
            "--controllers",
            f"none,{failing_controller}",
            "--workers",
            "1",
            "--out",
            str(out),
        ]
    )
    assert code == 1
    rows = _read_csv(out)
    assert [bool(r["error"]) for r in rows] == [False, True]
    assert rows[0]["max_penetration_m"] != "" and rows[1]["max_penetration_m"] == ""
    assert "fails in contact" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, match",
    [
        (["--grid", "wall.update_rate_hz"], "KEY=V1,V2"),
        (["--grid", "wall.nope=1"], "nope"),
        (["--grid", "seed=0", "--controllers", "none,bogus"], "bogus"),
        (["--grid", "seed=0", "--workers", "0"], "--workers"),
    ],
)
def test_cli_exit_2_for_bad_grid_input(tmp_path, capsys, args, match):
    out = tmp_path / "s.csv"
    assert cli.main(["sweep", str(PLAIN), *args, "--out", str(out)]) == 2
    assert match in capsys.readouterr().err
    assert not out.exists()


def test_cli_exit_2_for_a_non_csv_output(tmp_path, capsys):
    assert cli.main(["sweep", str(PLAIN), "--grid", "seed=0", "--out", str(tmp_path / "s.parquet")]) == 2
    assert ".csv" in capsys.readouterr().err


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_rows(short, tmp_path):
    import distributed  # the test extra installs it (pyproject [test]): missing is a defect

    tasks = sweep.expand(short, {"wall.update_rate_hz": [20, 50]}, ["none", "direct"])
    serial = sweep.run_sweep(tasks, workers=1)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        rows = sweep.run_sweep(tasks, scheduler=cluster.scheduler_address)
        assert all(same_row(a, b) for a, b in zip(serial, rows))
        out = tmp_path / "dask.csv"
        assert (
            cli.main(
                [
                    "sweep",
                    str(PLAIN),
                    "--grid",
                    "duration_s=0.3",
                    "--controllers",
                    "none,indirect",
                    "--scheduler",
                    cluster.scheduler_address,
                    "--out",
                    str(out),
                ]
            )
            == 0
        )
    assert len(_read_csv(out)) == 2


@pytest.mark.slow
def test_dask_unreachable_scheduler_is_bad_input(short):
    tasks = sweep.expand(short, {"seed": [0]})
    with pytest.raises(ScenarioError, match="cannot connect"):
        sweep.run_sweep(tasks, scheduler="tcp://127.0.0.1:1", connect_timeout_s=1.0)


class InterruptsThirdRun(Controller):
    """Simulates Ctrl-C (KeyboardInterrupt) midway through the third run it is used for."""

    name = "interrupts_third_run"
    runs = 0

    def reset(self):
        type(self).runs += 1

    def alpha(self, s):
        if type(self).runs == 3 and s.t_s > 0.1:
            raise KeyboardInterrupt
        return 1.0


@pytest.mark.slow
def test_cli_ctrl_c_writes_the_finished_runs_and_exits_130(tmp_path):
    ph.register(InterruptsThirdRun)
    InterruptsThirdRun.runs = 0
    try:
        out = tmp_path / "s.csv"
        code = cli.main(
            [
                "sweep",
                str(PLAIN),
                "--grid",
                "seed=0,1,2,3",
                "--grid",
                "duration_s=0.3",
                "--controllers",
                InterruptsThirdRun.name,
                "--workers",
                "1",
                "--out",
                str(out),
            ]
        )
    finally:
        registry.unregister(InterruptsThirdRun.name)
    assert code == 130
    rows = _read_csv(out)
    assert [r["seed"] for r in rows] == ["0", "1"]  # the interrupted run is not a row
    assert all(r["error"] == "" and r["completed"] == "true" for r in rows)


@pytest.mark.slow
def test_sigint_to_the_parent_alone_keeps_the_runs_that_finished(tmp_path):
    """`kill -INT` on the parent (a CI timeout, not a terminal's Ctrl-C): workers finish what
    they run, and every finished row is written."""
    import signal
    import subprocess
    import sys
    import time

    out, log = tmp_path / "s.csv", tmp_path / "stderr.txt"
    seeds = ",".join(str(i) for i in range(300))
    with open(log, "w") as err:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "passive_haptic.cli",
                "sweep",
                str(PLAIN),
                "--grid",
                f"seed={seeds}",
                "--grid",
                "duration_s=2.0",
                "--workers",
                "2",
                "--out",
                str(out),
            ],
            stdout=subprocess.DEVNULL,
            stderr=err,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and " 1/300 runs" not in log.read_text():
            time.sleep(0.05)  # poll the progress line the sweep prints (its readiness line)
        if " 1/300 runs" not in log.read_text():
            proc.kill()
            pytest.fail(f"no progress line within 60 s: {log.read_text()!r}")
        proc.send_signal(signal.SIGINT)  # the parent only
        proc.wait(timeout=120)
    assert proc.returncode == 130, log.read_text()
    rows = _read_csv(out)
    assert 1 <= len(rows) < 300
    assert all(r["error"] == "" for r in rows)
