"""Faults during a run, interruption, half-written files and determinism (issue 6, items 2, 3, 5).

* A fault (NaN, divergence, a MuJoCo bad-state warning, a numerical error in a controller) is
  reported at the tick it happens, with the simulated time and the state; exit 1.
* Brake commands beyond the torque limit are clipped and counted (a metric), never an error.
* Ctrl-C (SIGINT) stops a run cleanly: JSON marked "completed": false (and a valid trace), exit 130.
* A failed or interrupted write leaves nothing under the requested name and no temporary file.
* The same scenario and seed give identical metrics and signals; another seed other noise.
"""

import json
import math
import os
import pathlib
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control import force_approximation
from passive_haptic import cli
from passive_haptic.world import hand
from passive_haptic.output import files as output
from passive_haptic.control.controllers import Controller, registry
from tests.test_validation import document, toml_text

FAULT_S = 0.03  # when the injected faults start


def _files(folder: pathlib.Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


# A device so light (0.1 g per link, no rotor inertia) that a 1000 N hand force, switched on at
# t = 0.1 s, accelerates the handle to thousands of m/s within one control tick.
DIVERGING = document(
    duration_s=0.3,
    **{
        "device.link1_mass_kg": 1e-4,
        "device.link2_mass_kg": 1e-4,
        "device.handle_mass_kg": 1e-4,
        "device.brake_armature_kg_m2": 0.0,
        "operator.kind": "profile",
        "operator.max_force_N": 1000.0,
        "operator.damping_N_s_per_m": 0.0,
        "operator.times_s": [0.0, 0.1, 0.1001],
        "operator.force_N": [[0.0, 0.0], [0.0, 0.0], [0.0, 1000.0]],
    },
)


# --- faults are reported with the simulated time and the state, exit 1 ----------------------


@pytest.mark.slow
def test_diverging_physics_is_reported_at_its_time_by_the_console_script(tmp_path):
    path = tmp_path / "diverging.toml"
    path.write_text(toml_text(DIVERGING))
    target = tmp_path / "m.json"
    proc = subprocess.run(
        ["passive-haptic", "run", str(path), "--json", str(target)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    # The 1000 N force arrives in the tick at t = 0.101 s; by the next tick the handle is
    # thousands of m/s fast (or MuJoCo has flagged the acceleration within the tick itself).
    assert re.search(
        r"passive-haptic: run failed: (divergence: handle speed above 100 m/s|"
        r"MuJoCo warning mjWARN_BADQACC).* at t = 0\.10[12]0 s \((v|q) = \(",
        proc.stderr,
    ), proc.stderr
    # Nothing half-written: no JSON, no temporary file left beside it.
    assert _files(tmp_path) == {"diverging.toml"}


def test_a_failed_run_leaves_an_earlier_output_untouched(tmp_path, capsys):
    path = tmp_path / "diverging.toml"
    path.write_text(toml_text(DIVERGING))
    target = tmp_path / "m.json"
    target.write_text('{"earlier": true}\n')
    assert cli.main(["run", str(path), "--json", str(target)]) == 1
    assert json.loads(target.read_text()) == {"earlier": True}
    assert _files(tmp_path) == {"diverging.toml", "m.json"}


class NanAlpha(Controller):
    """α = NaN from FAULT_S on: MuJoCo ignores a NaN frictionloss, so only a check finds it."""

    name = "test_nan_alpha"

    def alpha(self, s):
        return math.nan if s.t_s >= FAULT_S else 1.0


class NanForce(Controller):
    """A NaN desired force from FAULT_S on (the passive constraint would silently release)."""

    name = "test_nan_force"

    def desired_force(self, s):
        return (math.nan, math.nan) if s.t_s >= FAULT_S else (s.fd_x, s.fd_y)


class Dividing(Controller):
    """A controller bug: a division by zero from FAULT_S on."""

    name = "test_dividing"

    def alpha(self, s):
        return min(1.0, 1.0 / (FAULT_S - s.t_s)) if s.t_s < FAULT_S else 1.0 / 0.0


@pytest.fixture
def faulty_controllers():
    for cls in (NanAlpha, NanForce, Dividing):
        ph.register(cls)
    yield
    for cls in (NanAlpha, NanForce, Dividing):
        registry.unregister(cls.name)


@pytest.mark.parametrize(
    "kind, message",
    [
        ("test_nan_alpha", "non-finite command_force_N"),
        ("test_nan_force", "non-finite controller_desired_force_N"),
        ("test_dividing", "numerical fault in the control loop (ZeroDivisionError"),
    ],
)
def test_injected_controller_fault_is_reported_at_its_tick(
    faulty_controllers, tmp_path, capsys, kind, message
):
    path = tmp_path / "s.toml"
    path.write_text(toml_text(document(duration_s=0.5)))
    target = tmp_path / "m.json"
    code = cli.main(["run", str(path), "--controller", kind, "--json", str(target)])
    out, err = capsys.readouterr()
    assert code == 1
    assert err.startswith("passive-haptic: run failed: ") and message in err, err
    assert f"at t = {FAULT_S:.4f} s" in err and "tick 30" in err and "q = (" in err
    assert not target.exists() and _files(tmp_path) == {"s.toml"}


def test_fault_time_is_an_attribute_of_the_error(faulty_controllers):
    scenario = ph.scenario_from_dict(document(duration_s=0.5))
    with pytest.raises(ph.SimulationError) as info:
        ph.run_scenario(scenario, controller="test_nan_alpha")
    assert info.value.sim_time_s == pytest.approx(FAULT_S)
    assert "alpha = nan" in info.value.state


def test_non_finite_hand_force_is_reported_at_its_tick(monkeypatch):
    # Monkeypatch the operator: from FAULT_S on the hand pushes with an infinite force.
    make = hand.make

    def broken(scenario, wall=None):
        op = make(scenario, wall)
        force = op.force
        op.force = lambda t, *state: (math.inf, 0.0) if t >= FAULT_S else force(t, *state)
        return op

    monkeypatch.setattr(hand, "make", broken)
    scenario = ph.scenario_from_dict(document(duration_s=0.5))
    with pytest.raises(ph.SimulationError) as info:
        ph.run_scenario(scenario)
    assert info.value.sim_time_s == pytest.approx(FAULT_S)
    assert "MuJoCo warning mjWARN_BADQACC" in str(info.value)


def test_divergence_check_fires_at_the_first_tick_beyond_the_threshold(monkeypatch):
    # Lower the divergence threshold below the slide's speed: the check must fire mid-run, at
    # the first tick whose (recorded, unpatched) handle speed exceeds it, and report the velocity.
    scenario = ph.scenario_from_dict(document(duration_s=0.5))
    free = ph.run_scenario(scenario)
    speed = np.hypot(*free.recording["handle_vel_m_per_s"].T)
    first = int(np.argmax(speed > 0.01))
    assert 0 < first < free.recording.n - 1
    from passive_haptic.sim import core

    monkeypatch.setattr(core, "DIVERGENCE_SPEED_M_PER_S", 0.01)
    with pytest.raises(ph.SimulationError, match=r"divergence: handle speed above 0.01 m/s") as info:
        ph.run_scenario(scenario)
    assert info.value.sim_time_s == pytest.approx(free.recording["t_s"][first])
    assert info.value.state.startswith("v = (")


# --- saturation is a metric, never an error --------------------------------------------------


def test_brake_saturation_is_a_metric_not_an_error():
    # The paper's wall (k = 1e7 N/m) asks for ~1e4 N at a millimetre: far beyond what 1 N·m
    # brakes make. The run completes; the commands are clipped; the share is reported.
    scenario = ph.scenario_from_dict(document(duration_s=0.3, **{"operator.start_m": [0.055, 0.2245]}))
    result = ph.run_scenario(scenario)
    assert result.completed
    limit = scenario.device.brake_max_torque_N_m
    commands = result.recording["brake_command_N_m"]
    assert commands.max() == limit
    assert np.abs(result.recording["desired_force_N"]).max() > 1e3
    saturation = result.metrics["brake_saturation_fraction"]
    assert len(saturation) == 2 and max(saturation) > 0.1
    assert saturation == [float((commands[:, i] >= limit).mean()) for i in range(2)]


# --- Ctrl-C ----------------------------------------------------------------------------------


def _default_sigint():
    # A child started from a non-interactive shell's background job inherits SIGINT ignored;
    # restore the default so Python installs its KeyboardInterrupt handler, as in a terminal.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


READY_TIMEOUT_S = 120.0  # import, compile and the first progress update, on a loaded machine


def wait_for_line(proc: subprocess.Popen, needle: str, timeout_s: float = READY_TIMEOUT_S) -> str:
    """Reads proc's stderr (text, line-buffered) until a line holds `needle`; returns what it
    read. Fails if the process ends or the timeout passes first."""
    import selectors

    seen = []
    deadline = time.monotonic() + timeout_s
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stderr, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
                continue
            line = proc.stderr.readline()
            if not line:  # EOF: the process ended before it was ready
                pytest.fail(f"ended before '{needle}': {''.join(seen)!r}")
            seen.append(line)
            if needle in line:
                return "".join(seen)
    pytest.fail(f"no '{needle}' within {timeout_s:g} s: {''.join(seen)!r}")


def _interrupt(tmp_path, extra=()):
    """Starts a long `passive-haptic run --progress`, sends SIGINT once its first progress line
    shows the control loop running."""
    path = tmp_path / "long.toml"
    # 100 physics steps per tick and 120 s simulated: the run lasts far longer than the test.
    path.write_text(toml_text(document(duration_s=120.0, **{"device.timestep_s": 1e-5})))
    target = tmp_path / "m.json"
    proc = subprocess.Popen(
        ["passive-haptic", "run", str(path), "--json", str(target), "--progress", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        bufsize=1,
        preexec_fn=_default_sigint,
    )
    try:
        before = wait_for_line(proc, "s simulated")
    except BaseException:
        proc.kill()
        proc.communicate()
        raise
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, out, before + err, target


@pytest.mark.slow
def test_sigint_leaves_a_json_marked_incomplete_and_exits_130(tmp_path):
    code, out, err, target = _interrupt(tmp_path)
    assert code == 130
    assert "Traceback" not in err
    assert "interrupted: metrics cover the part that ran" in err
    metrics = json.loads(target.read_text())
    assert metrics["completed"] is False
    assert 0.0 < metrics["sim_time_s"] < 120.0
    assert f"{metrics['sim_time_s']:.3f} s simulated" in out  # the summary of the same part
    assert _files(tmp_path) == {"long.toml", "m.json"}


@pytest.mark.slow
def test_sigint_leaves_a_valid_trace(tmp_path):
    trace = tmp_path / "t.rrd"
    code, out, err, target = _interrupt(tmp_path, ("--rrd", str(trace)))
    assert code == 130, err
    metrics = json.loads(target.read_text())
    assert metrics["completed"] is False
    assert trace.is_file() and _files(tmp_path) == {"long.toml", "m.json", "t.rrd"}
    verify = subprocess.run(
        [str(pathlib.Path(sys.executable).parent / "rerun"), "rrd", "verify", str(trace)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert verify.returncode == 0, verify.stdout + verify.stderr
    # The trace holds what was reached: one value per recorded tick, up to the interrupt.
    from passive_haptic.output import trace as trace_mod

    times_ns, _ = trace_mod.read_scalars(trace)["controller/alpha"]
    ticks = round(metrics["sim_time_s"] * 1000)
    assert len(times_ns) == ticks and times_ns[-1] == pytest.approx((ticks - 1) * 1e6)


def test_interrupted_run_in_process_reports_the_part_that_ran(monkeypatch):
    # KeyboardInterrupt raised inside the loop (as SIGINT does): completed = False, the
    # recording and the metrics cover the ticks that ran.
    scenario = ph.scenario_from_dict(document(duration_s=1.0))

    def progress(fraction):
        if fraction >= 0.5:
            raise KeyboardInterrupt

    result = ph.run_scenario(scenario, progress=progress, chunk_ticks=100)
    assert result.completed is False and result.metrics["completed"] is False
    n = result.recording.n
    assert n in (499, 500)  # the tick in flight when the interrupt came may be dropped
    assert result.metrics["sim_time_s"] == pytest.approx(n * scenario.control_period_s)
    assert result.metrics["max_penetration_m"] >= 0.0
    assert np.isfinite(result.recording.table[:n]).all()


def test_a_second_ctrl_c_while_writing_leaves_no_file(tmp_path, capsys, monkeypatch):
    # The first Ctrl-C ended the run; a second one arrives half-way through writing the JSON.
    path = tmp_path / "s.toml"
    path.write_text(toml_text(document(duration_s=0.1)))
    target = tmp_path / "m.json"

    def half_write(self, text, *args, **kwargs):
        with open(self, "w", encoding="utf-8") as f:
            f.write(text[: len(text) // 2])
        raise KeyboardInterrupt

    monkeypatch.setattr(pathlib.Path, "write_text", half_write)
    assert cli.main(["run", str(path), "--json", str(target)]) == 130
    assert "passive-haptic: interrupted" in capsys.readouterr().err
    assert _files(tmp_path) == {"s.toml"}


def test_atomic_path_renames_only_on_success(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError):
        with output.atomic_path(target) as tmp:
            tmp.write_text("partial")
            assert tmp.parent == tmp_path and tmp != target
            raise RuntimeError("writer failed")
    assert _files(tmp_path) == set()
    with output.atomic_path(target) as tmp:
        tmp.write_text("whole")
        assert not target.exists()
    assert target.read_text() == "whole" and _files(tmp_path) == {"out.txt"}


# --- determinism -----------------------------------------------------------------------------

NOISY = document(
    duration_s=0.6,
    **{
        "device.velocity_noise_rad_per_s": 0.02,
        "device.ft_noise_N": 0.1,
        "operator.start_m": [0.055, 0.222],
        "controller.kind": "indirect",
    },
)


def _without_wall_time(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k != "wall_time_s"}


def test_same_seed_gives_identical_metrics_and_signals():
    scenario = ph.scenario_from_dict(NOISY)
    a, b = ph.run_scenario(scenario), ph.run_scenario(scenario)
    assert a.metrics["contact_count"] >= 1  # the run reaches the wall: the controller acts
    assert json.dumps(_without_wall_time(a.metrics)) == json.dumps(_without_wall_time(b.metrics))
    assert a.recording.n == b.recording.n == 600
    assert np.array_equal(a.recording.table[:600], b.recording.table[:600])


def test_different_seed_changes_the_sensor_noise():
    a = ph.run_scenario(ph.scenario_from_dict(NOISY))
    b = ph.run_scenario(ph.scenario_from_dict(NOISY | {"seed": 1}))
    ft_a = a.recording["hand_force_meas_N"] - a.recording["hand_force_N"]
    ft_b = b.recording["hand_force_meas_N"] - b.recording["hand_force_N"]
    assert not np.allclose(ft_a, ft_b)
    assert np.std(ft_a) == pytest.approx(0.1, rel=0.1) and np.std(ft_b) == pytest.approx(0.1, rel=0.1)
    assert not np.array_equal(
        a.recording["shaft_rate_est_rad_per_s"], b.recording["shaft_rate_est_rad_per_s"]
    )


@pytest.mark.slow
def test_runs_in_separate_processes_write_identical_json(tmp_path):
    path = tmp_path / "noisy.toml"
    path.write_text(toml_text(NOISY))
    results = []
    for i in range(2):
        target = tmp_path / f"m{i}.json"
        env = dict(os.environ, PYTHONHASHSEED=str(i))  # hash order must not matter
        proc = subprocess.run(
            ["passive-haptic", "run", str(path), "--json", str(target)],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
        )
        assert proc.returncode == 0, proc.stderr
        results.append(_without_wall_time(json.loads(target.read_text())))
    assert results[0] == results[1]


class _AlphaOutOfRange(ph.Controller):
    name = "test_alpha_out_of_range"

    def alpha(self, state):
        return -3.0 if state.t_s > 0.2 else 1.0


@pytest.mark.parametrize("name", ["plain_wall_50hz", "five_bar_plain_wall"])
def test_alpha_outside_0_1_stops_the_run_naming_the_controller_and_time(name):
    ph.register(_AlphaOutOfRange)
    try:
        with pytest.raises(
            ph.SimulationError,
            match=r"'test_alpha_out_of_range' returned alpha = -3.0, outside \[0, 1\].*t = 0\.20",
        ):
            ph.run_scenario(ph.load_scenario(name), controller="test_alpha_out_of_range")
    finally:
        from passive_haptic.control.controllers import registry

        registry.unregister("test_alpha_out_of_range")


def test_an_encoder_reading_at_a_singular_pose_releases_the_brakes():
    """Found by the speed benchmark's 16 s run: under `direct` the arm stretches until the
    encoders read q2 = 0 exactly (t = 7.206 s); G is singular there, and the tick releases every
    brake for that tick (nothing is displayable) instead of dividing by zero."""
    scenario = ph.load_scenario("plain_wall_50hz").with_overrides({"duration_s": 7.3})
    result = ph.run_scenario(scenario, controller="direct")
    assert result.completed
    k = int(round(7.206 / scenario.control_period_s))
    assert result.recording["region"][k] in (
        force_approximation.REGION_NONE,
        force_approximation.REGION_ACTIVE,
    )
    assert np.all(result.recording["control_force_N"][k] == 0.0)
