"""Rerun traces: `run --rrd` writes a verified trace whose scalar series are the recorded arrays."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from passive_haptic import cli


from passive_haptic.sim import runner

from passive_haptic.output import trace
from passive_haptic.errors import SimulationError
from tests.conftest import SCENARIO_DIR

RERUN = shutil.which("rerun") or os.path.join(os.path.dirname(sys.executable), "rerun")
ARCHITECTURE_PATHS = (
    "world/arm",
    "world/wall",
    "world/handle",
    "world/handle/force/desired",
    "world/handle/force/control",
    "world/handle/force/hand",
    "world/handle/fme/quadrants",
    "world/handle/fme/available",
    "world/handle/fme/reference",
    *(f"device/brake{i}/{s}" for i in (1, 2) for s in ("torque_N_m", "shaft_speed_rad_per_s", "stuck")),
    "controller/alpha",
    "controller/passivity_J",
    "controller/approx_angle_deg",
    "wall/penetration_m",
    "operator/hand_force_N",
)


def _scenario_file(tmp_path, duration_s=1.0):
    text = (SCENARIO_DIR / "plain_wall_50hz.toml").read_text()
    assert "duration_s = 4.0" in text
    path = tmp_path / "short.toml"
    path.write_text(text.replace("duration_s = 4.0", f"duration_s = {duration_s}"))
    return path


def _verify(path):
    return subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def short_run(plain_wall_50hz):
    scenario = plain_wall_50hz.with_overrides({"duration_s": 1.0})
    return runner.run_scenario(scenario, controller="none")


@pytest.fixture(scope="module")
def short_trace(short_run, tmp_path_factory):
    path = tmp_path_factory.mktemp("trace") / "run.rrd"
    trace.write_trace(path, short_run)
    return path


@pytest.mark.slow
def test_run_rrd_writes_a_verified_trace_with_the_architecture_paths(tmp_path, capsys):
    out = tmp_path / "run.rrd"
    assert cli.main(["run", str(_scenario_file(tmp_path)), "--controller", "direct", "--rrd", str(out)]) == 0
    assert "rerun " + str(out) in capsys.readouterr().out
    check = _verify(out)
    assert check.returncode == 0, check.stderr
    missing = set(ARCHITECTURE_PATHS) - trace.entity_paths(out)
    assert not missing
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd", "short.toml"]  # no temp left


def test_scalar_series_equal_the_recorded_arrays(short_run, short_trace):
    rec, scenario = short_run.recording, short_run.scenario
    series = trace.read_scalars(short_trace)
    assert set(series) == set(trace.SCALARS) | set(trace.DERIVED)
    expected_ns = np.round(rec["t_s"] * 1e9).astype(np.int64)
    # entity: (recorded array, its series names in the trace's column order)
    direct = {
        "controller/alpha": (rec["alpha"], ("α",)),
        "controller/passivity_J": (rec["passivity_J"], ("passivity W [J]",)),
        "wall/penetration_m": (rec["penetration_m"], ("δ [m]",)),
        "operator/hand_force_N": (rec["hand_force_N"], ("Fhx [N]", "Fhy [N]")),
        "device/brake2/shaft_speed_rad_per_s": (
            np.column_stack([rec["shaft_rate_rad_per_s"][:, 1], rec["shaft_rate_est_rad_per_s"][:, 1]]),
            ("ωB2 [rad/s]", "ωB2 est. [rad/s]"),
        ),
        "device/brake1/torque_N_m": (
            np.column_stack([rec["brake_command_N_m"][:, 0], rec["brake_torque_N_m"][:, 0]]),
            ("commanded τ1 [N·m]", "actual τ1 [N·m]"),
        ),
        "device/brake2/torque_N_m": (
            np.column_stack([rec["brake_command_N_m"][:, 1], rec["brake_torque_N_m"][:, 1]]),
            ("commanded τ2 [N·m]", "actual τ2 [N·m]"),
        ),
    }
    for entity, (values, names) in direct.items():
        times, got = series[entity]
        assert got.shape == values.shape and len(got) == rec.n == 1000, entity
        assert trace.series_names(entity) == names, entity
        np.testing.assert_array_equal(times, expected_ns, err_msg=entity)
        np.testing.assert_array_equal(got, values, err_msg=entity)
    for entity, values in trace.scalar_series(rec, scenario).items():
        finite = np.isfinite(values) if values.ndim == 1 else np.isfinite(values).all(axis=1)
        np.testing.assert_array_equal(series[entity][0], expected_ns[finite], err_msg=entity)
        np.testing.assert_array_equal(series[entity][1], values[finite], err_msg=entity)  # NaN rows left out
        assert (1 if values.ndim == 1 else values.shape[1]) == len(trace.series_names(entity))


def test_series_styles_are_static_and_name_every_series(short_trace):
    styles = {}
    for chunk in trace.rr.chunk.RrdReader(str(short_trace)).stream():
        batch = chunk.to_record_batch()
        if chunk.is_static and "SeriesLines:names" in batch.schema.names:
            styles[chunk.entity_path.lstrip("/")] = batch.column("SeriesLines:names").to_pylist()[0]
    assert set(styles) == set(trace.SCALARS) | set(trace.DERIVED)
    for entity, names in styles.items():
        assert tuple(names) == trace.series_names(entity), entity


def test_stuck_series_follows_the_metrics_definition(short_run, short_trace):
    series = trace.read_scalars(short_trace)
    contact = short_run.recording["penetration_m"] > 0.0
    assert contact.any()
    for i in (1, 2):
        stuck = series[f"device/brake{i}/stuck"][1]
        assert set(np.unique(stuck)) <= {0.0, 1.0}
        assert stuck[contact].mean() == pytest.approx(short_run.metrics["stick_fraction"][i - 1])


def test_spatial_entities_are_decimated_and_the_file_stays_small(short_run, short_trace):
    counts = {}
    for chunk in trace.rr.chunk.RrdReader(str(short_trace)).stream():
        if not chunk.is_static:
            path = chunk.entity_path.lstrip("/")
            counts[path] = counts.get(path, 0) + chunk.num_rows
    n = short_run.recording.n
    assert counts["world/arm"] == n // 20  # 50 Hz of a 1 kHz run
    assert counts["world/handle/fme/quadrants"] == n // 100  # 10 Hz
    assert counts["controller/alpha"] == n
    assert trace.rr.chunk.RrdReader(str(short_trace)).blueprints()


@pytest.mark.slow
def test_a_four_second_trace_stays_under_20_mb(plain_wall_50hz, tmp_path):
    assert plain_wall_50hz.duration_s == 4.0
    result = runner.run_scenario(plain_wall_50hz, controller="direct")
    path = tmp_path / "four.rrd"
    trace.write_trace(path, result)
    assert os.path.getsize(path) < 20e6
    assert len(trace.read_scalars(path)["wall/penetration_m"][1]) == 4000


@pytest.mark.slow
def test_an_interrupted_run_still_writes_a_valid_trace_of_what_ran(tmp_path, monkeypatch):
    real = runner.run_scenario

    def interrupted(scenario, controller=None, progress=None, **kwargs):
        def stop(fraction):
            if fraction >= 0.5:
                raise KeyboardInterrupt

        return real(scenario, controller, progress=stop, **kwargs)

    monkeypatch.setattr(runner, "run_scenario", interrupted)
    out = tmp_path / "partial.rrd"
    assert cli.main(["run", str(_scenario_file(tmp_path)), "--rrd", str(out)]) == 130
    assert _verify(out).returncode == 0
    times, alpha = trace.read_scalars(out)["controller/alpha"]
    assert 0 < len(alpha) < 1000
    assert np.all(np.diff(times) == 1_000_000)


def test_a_failed_run_leaves_no_trace(tmp_path, monkeypatch):
    def failing(*args, **kwargs):
        raise SimulationError("divergence", 0.5, "test")

    monkeypatch.setattr(runner, "run_scenario", failing)
    scenario = _scenario_file(tmp_path)
    assert cli.main(["run", str(scenario), "--rrd", str(tmp_path / "x.rrd")]) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["short.toml"]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _complete(path, counts: dict) -> bool:
    """The saved stream holds `counts[entity]` values of every scalar entity (readable now)."""
    try:
        series = trace.read_scalars(path)
    except Exception:  # not written yet, or a chunk half-written
        return False
    return {entity: len(values) for entity, (_, values) in series.items()} == counts


@pytest.mark.slow
def test_live_stream_and_file_hold_the_same_data(tmp_path):
    # rerun-sdk (a dependency) ships the `rerun` CLI: its absence is a broken install.
    assert os.path.exists(RERUN), f"rerun CLI missing at {RERUN}"
    port = _free_port()
    saved = tmp_path / "stream.rrd"
    viewer = subprocess.Popen(
        [RERUN, "--port", str(port), "--save", str(saved)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        deadline = time.monotonic() + 20
        for line in viewer.stdout:  # headless: a gRPC server that saves what it receives
            if "Saving incoming log stream" in line or time.monotonic() > deadline:
                break
        out = tmp_path / "file.rrd"
        assert (
            cli.main(
                [
                    "run",
                    str(_scenario_file(tmp_path, 0.6)),
                    "--rrd",
                    str(out),
                    "--connect",
                    f"rerun+http://127.0.0.1:{port}/proxy",
                ]
            )
            == 0
        )
        counts = {entity: len(values) for entity, (_, values) in trace.read_scalars(out).items()}
        deadline = time.monotonic() + 30  # the viewer writes what it receives as it comes
        while not _complete(saved, counts) and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        viewer.send_signal(signal.SIGINT)
        viewer.wait(timeout=20)
    from_file, from_stream = trace.read_scalars(out), trace.read_scalars(saved)
    assert set(from_file) == set(from_stream) == set(trace.SCALARS) | set(trace.DERIVED)
    for entity, (times, values) in from_file.items():
        # Every tick, but γ only where it is defined (no NaN is logged).
        assert len(values) == 600 or (entity == "controller/approx_angle_deg" and 0 < len(values) < 600)
        np.testing.assert_array_equal(from_stream[entity][0], times, err_msg=entity)
        np.testing.assert_array_equal(from_stream[entity][1], values, err_msg=entity)


@pytest.mark.slow
def test_no_viewer_at_the_url_is_a_warning_with_a_file_and_bad_input_without(tmp_path, capsys):
    url = f"rerun+http://127.0.0.1:{_free_port()}/proxy"  # nothing listens there
    scenario = str(_scenario_file(tmp_path, 0.3))
    out = tmp_path / "file.rrd"
    assert cli.main(["run", scenario, "--rrd", str(out), "--connect", url]) == 0
    assert "no Rerun viewer listening" in capsys.readouterr().err
    assert _verify(out).returncode == 0
    assert cli.main(["run", scenario, "--connect", url]) == 2
    assert "no Rerun viewer listening" in capsys.readouterr().err
