"""The five-bar runs (the one tick, sim/core.py): the physics battery of tests/test_physics.py
for both shipped scenes and every built-in controller, determinism, timestep convergence, the
Jacobian the runner uses, and the generic runner against the arm's fast loop."""

from __future__ import annotations

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.control.controllers import registry
from passive_haptic.device import kinematics
from passive_haptic.errors import ScenarioError

SCENES = ("five_bar_plain_wall", "five_bar_pter_plain_wall")
# The laws (the privileged `oracle` plans on the tick; its five-bar runs: tests/test_oracle.py).
CONTROLLERS = tuple(n for n in registry.names() if n not in registry.PRIVILEGED)
# Measured: the brake energy's per-tick increment f·q̇_after reads up to +1.4e-8 J on ~12 of
# 4000 ticks, each the first tick a brake engages on a slipping shaft (0 → 0.48 N·m in one
# tick; the stiff friction reference of the scenes, 1 ms = 2 timesteps, stops the light shaft
# within the step; with the step's midpoint velocity the same steps read ≤ 9.5e-10 J: MuJoCo's
# regularized friction is slightly active there); at half the timestep they read ≤ 2.1e-12 J
# (test below). Net work never > 0.
ENGAGEMENT_BOUND_J = 3e-8


@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(name, kind, overrides=None):
        key = (name, kind, tuple(sorted((overrides or {}).items())))
        if key not in cache:
            s = ph.load_scenario(name)
            cache[key] = ph.run_scenario(s.with_overrides(overrides) if overrides else s, controller=kind)
        return cache[key]

    return get


def _n_brakes(name):
    return ph.load_scenario(name) and (4 if "pter" in name else 2)


def _supported(kind, n_brakes):
    sup = registry.get(kind).supported_brakes
    return sup is None or n_brakes in sup


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("kind", CONTROLLERS)
def test_every_controller_runs_passive_brakes_without_warning(runs, name, kind):
    n_brakes = _n_brakes(name)
    if not _supported(kind, n_brakes):
        with pytest.raises(ScenarioError, match=f"controller '{kind}' supports only"):
            runs(name, kind)
        return
    result = runs(name, kind)
    assert result.completed
    rec = result.recording
    assert rec["brake_torque_N_m"].shape == (rec.n, n_brakes)
    assert np.all(np.isfinite(rec.table[: rec.n]))
    energy = rec["brake_energy_J"]
    assert np.all(energy <= 0.0), "the brakes' net work must never be positive"
    assert np.diff(energy).max() <= ENGAGEMENT_BOUND_J
    assert result.metrics["brake_energy_J"] < 0.0
    assert rec["brake_command_N_m"].max() <= ph.load_scenario(name).device.brake_max_torque_N_m


@pytest.mark.parametrize("name", SCENES)
def test_halving_the_timestep_removes_the_positive_engagement_ticks(runs, name):
    """At 0.25 ms the worst tick reads +2.1e-12 J (P-TER; 0 with two brakes), the arm's
    measurement-discretization level (tests/test_physics.py bounds it at 1e-11 J)."""
    result = runs(name, "none", {"device.timestep_s": 0.00025})
    assert np.diff(result.recording["brake_energy_J"]).max() <= 1e-11


def test_same_seed_same_trace_other_seed_other_trace(runs):
    name = "five_bar_pter_plain_wall"
    a = runs(name, "direct").recording
    b = ph.run_scenario(ph.load_scenario(name), controller="direct").recording
    c = runs(name, "direct", {"seed": 1}).recording
    assert np.array_equal(a.table[: a.n], b.table[: b.n])
    assert not np.array_equal(a["hand_force_meas_N"], c["hand_force_meas_N"])


@pytest.mark.parametrize(
    "name,kind",
    [
        ("five_bar_plain_wall", "none"),
        ("five_bar_plain_wall", "direct"),
        ("five_bar_pter_plain_wall", "indirect_robust"),
    ],
)
def test_a_finer_timestep_does_not_change_the_answer_materially(runs, name, kind):
    """0.5 ms vs 0.25 ms. (Not P-TER's `none`: whether its brakes jam the slide is decided by
    effects at the noise level, and differs between timesteps as between seeds.)"""
    a, b = runs(name, kind).metrics, runs(name, kind, {"device.timestep_s": 0.00025}).metrics
    assert b["max_penetration_m"] == pytest.approx(a["max_penetration_m"], rel=0.25)
    assert b["tangential_distance_m"] == pytest.approx(a["tangential_distance_m"], rel=0.03)
    assert b["mean_tangential_hand_force_N"] == pytest.approx(a["mean_tangential_hand_force_N"], rel=0.15)
    assert abs(b["contact_count"] - a["contact_count"]) <= 2


@pytest.mark.parametrize("name", SCENES)
def test_loop_closed_jacobian_matches_mujoco_site_velocity(runs, name):
    """The runner's analytic J(q) (kinematics.for_model) maps the true base rates to the handle
    velocity MuJoCo's mj_jacSite gives over all dofs: J C⁺ (C q̇) = J_site q̇."""
    result = runs(name, "none")
    rec = result.recording
    kin = kinematics.for_model(result.physics.model.ptr)
    Cp = np.linalg.pinv(kin.coupling)
    worst = 0.0
    for k in range(0, rec.n, 97):
        _, _, j11, j12, j21, j22 = kin.forward_jacobian(*rec["q_rad"][k])
        qdot = Cp @ rec["shaft_rate_rad_per_s"][k]
        v = np.array([[j11, j12], [j21, j22]]) @ qdot
        v_site = rec["handle_vel_m_per_s"][k]
        worst = max(worst, float(np.abs(v - v_site).max() / (np.linalg.norm(v_site) + 1e-3)))
    # measured 3e-4: the soft closure lets the chains' velocities disagree slightly
    assert worst < 2e-3
    x, y, *_ = kin.forward_jacobian(*rec["q_rad"][-1])
    assert np.allclose((x, y), rec["handle_pos_m"][-1], atol=1e-6)


@pytest.mark.parametrize(
    "overrides,key",
    [({"operator.start_m": [0.40, 0.30]}, "operator.start_m"), ({"duration_s": 12.0}, "'operator'")],
)
def test_start_or_path_outside_the_workspace_is_a_clear_error(overrides, key):
    with pytest.raises(ScenarioError, match=key) as err:
        ph.load_scenario("five_bar_plain_wall").with_overrides(overrides)
    assert "workspace of the five-bar" in str(err.value)


def test_start_inside_the_workspace_loads():
    ph.load_scenario("five_bar_plain_wall").with_overrides({"operator.start_m": [0.12, 0.21]})


def test_trace_of_four_brakes_holds_every_brake(tmp_path):
    from passive_haptic.output import trace, trace_read

    path = tmp_path / "pter.rrd"
    trace.run_traced(
        ph.load_scenario("five_bar_pter_plain_wall").with_overrides({"duration_s": 0.5}),
        "direct",
        rrd_path=path,
    )
    entities = trace_read.entity_paths(path)
    for i in range(1, 5):
        assert f"device/brake{i}/torque_N_m" in entities
        assert f"device/brake{i}/stuck" in entities
    assert "device/brake5/torque_N_m" not in entities
    assert "world/handle/fme/reference" in entities


@pytest.mark.parametrize("model,n_refs", [("coupled_tendon_arm", 2), ("five_bar", 2), ("five_bar_pter", 4)])
def test_fme_command_draws_every_shipped_device(tmp_path, capsys, model, n_refs):
    from passive_haptic.cli.app import main

    plot = tmp_path / "fme.png"
    assert main(["fme", "--model", model, "--velocity", "0.03", "0", "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    assert plot.is_file()
    assert sum(line.strip().startswith("R") for line in out.splitlines()) == n_refs
    assert f"R{n_refs}±" in out and f"R{n_refs + 1}±" not in out


def test_fme_command_outside_the_workspace_is_a_clear_error(tmp_path, capsys):
    from passive_haptic.cli.app import main

    plot = tmp_path / "fme.png"
    assert main(["fme", "--model", "five_bar", "--at", "0.5", "0.5", "--plot", str(plot)]) == 2
    assert "--at" in capsys.readouterr().err
    assert not plot.exists()


@pytest.mark.parametrize(
    "kind, message",
    [
        ("test_nan_alpha", "non-finite command_force_N"),
        ("test_nan_force", "non-finite controller_desired_force_N"),
        ("test_dividing", "numerical fault in the control loop (ZeroDivisionError"),
    ],
)
def test_faults_on_four_brakes_are_reported_like_the_arms(kind, message):
    from tests.test_faults import FAULT_S, Dividing, NanAlpha, NanForce

    for cls in (NanAlpha, NanForce, Dividing):
        ph.register(cls)
    try:
        s = ph.load_scenario("five_bar_pter_plain_wall").with_overrides({"duration_s": 0.5})
        with pytest.raises(ph.SimulationError) as info:
            ph.run_scenario(s, controller=kind)
    finally:
        for cls in (NanAlpha, NanForce, Dividing):
            registry.unregister(cls.name)
    assert message in str(info.value)
    assert info.value.sim_time_s == pytest.approx(FAULT_S)


def test_arm_geometry_key_on_the_five_bar_is_refused_naming_the_key():
    with pytest.raises(ScenarioError, match="'device.link1_length_m': this key edits the coupled"):
        ph.load_scenario("five_bar_plain_wall").with_overrides({"device.link1_length_m": 0.2})


def test_band_over_m_brakes_agrees_with_its_two_brake_rule():
    """`band`'s m-brake path, fed a 2-brake state, picks the same force as the 2-brake path."""
    from types import SimpleNamespace

    from passive_haptic.control.controllers import ControlState
    from passive_haptic.control.controllers.band import Band

    rng = np.random.default_rng(3)
    ctrl = Band(SimpleNamespace(band_depth_m=1e-3), 1e-3, 0.02)
    for _ in range(50):
        s = ControlState(1e-3)
        C = rng.normal(size=(2, 2)) + 3 * np.eye(2)
        J = rng.normal(size=(2, 2)) + 2 * np.eye(2)
        s.G[:] = J @ np.linalg.inv(C)
        s.coupling[:] = C
        s.nd_x, s.nd_y = 0.0, -1.0
        s.in_wall, s.gap_m = True, -5e-4
        s.fd_x, s.fd_y = rng.normal(size=2) * 100
        two = ctrl.desired_force(s)
        m_path = ctrl._one_of_m(s)
        assert np.allclose(two, m_path, rtol=1e-9, atol=1e-9)
