"""A device built from scratch runs with no code added to the package (docs/devices.md): a 2R
arm with three brakes (shoulder, coupled, elbow: C = 4 [[1, 0], [1, 1], [0, 1]]), its bodies
named unlike the shipped arm's, in `tests/models/three_brake_arm.xml`. Its kinematics come from
MuJoCo (`device/kinematics.py`, `serial`)."""

import math
import pathlib

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.analysis import criteria
from passive_haptic.control.controllers import BUILTIN
from passive_haptic.device import kinematics

MODEL = pathlib.Path(__file__).parent / "models" / "three_brake_arm.xml"


@pytest.fixture(scope="module")
def scenario():
    return ph.load_scenario("plain_wall_50hz").with_overrides({"device.model": str(MODEL), "duration_s": 2.0})


def test_the_device_is_read_from_its_model(scenario):
    physics = ph.build_physics(scenario)
    kin = kinematics.for_model(physics.model.ptr)
    assert kin.kind == kinematics.SERIAL and kin.n_brakes == 3
    np.testing.assert_array_equal(kin.coupling, 4.0 * np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    # MuJoCo's site Jacobian is the 2R arm's analytic one (l1 = 0.23 m, l2 = 0.16 m; the elbow's
    # `ref` = -1.5 rad is where the model was drawn, so the geometric elbow angle is q2 + 1.5).
    for q1, q2_model in ((0.3, -1.2), (1.4, -0.4), (-0.2, -2.0)):
        x, y, j11, j12, j21, j22 = kin.forward_jacobian(q1, q2_model)
        l1, l2, q2 = 0.23, 0.16, q2_model + 1.5
        assert (x, y) == pytest.approx(
            (-0.112 + l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l1 * math.sin(q1) + l2 * math.sin(q1 + q2)),
            abs=1e-12,
        )
        expected = (
            -l1 * math.sin(q1) - l2 * math.sin(q1 + q2),
            -l2 * math.sin(q1 + q2),
            l1 * math.cos(q1) + l2 * math.cos(q1 + q2),
            l2 * math.cos(q1 + q2),
        )
        assert (j11, j12, j21, j22) == pytest.approx(expected, abs=1e-12)
    q = kin.qpos_at(scenario.operator.start_m)
    assert kin.forward_jacobian(*q[:2])[:2] == pytest.approx(tuple(scenario.operator.start_m), abs=1e-9)


@pytest.mark.parametrize("kind", BUILTIN)
def test_every_builtin_law_runs_on_it_passively(scenario, kind):
    result = ph.run_scenario(scenario, controller=kind)
    assert result.completed
    assert result.recording.n_brakes == 3 and len(result.metrics["stick_fraction"]) == 3
    energy = result.recording["brake_energy_J"]
    assert np.all(energy <= 0.0) and np.diff(energy).max() <= 1e-10
    assert result.metrics["max_penetration_m"] > 0.0 or kind == "sdof"
    assert set(ph.judge(result)) == set(criteria.KEYS)


def test_its_tick_is_the_reference_bit_for_bit(scenario):
    from passive_haptic.sim.reference import run_reference

    short = scenario.with_overrides({"duration_s": 0.5})
    np.testing.assert_array_equal(
        ph.run_scenario(short, "direct").recording.table, run_reference(short, "direct").table
    )


def test_a_model_that_is_no_device_is_refused_by_name(tmp_path):
    bad = tmp_path / "three_joints.xml"
    bad.write_text(
        MODEL.read_text().replace(
            '<site name="handle"/>',
            '<site name="handle"/><body name="x"><joint name="j3" type="hinge" axis="0 0 1"/><geom type="sphere" size="0.01" mass="0.01" contype="0" conaffinity="0"/></body>',
        )
    )
    with pytest.raises(ph.ScenarioError, match="serial device whose only joints are j1 and j2"):
        ph.load_scenario("plain_wall_50hz").with_overrides({"device.model": str(bad)})


def test_joint_friction_beside_the_brakes_is_not_booked_as_brake_work(tmp_path):
    """A device with friction on a joint too (bearing friction, `frictionloss` on j1): its
    friction rows are not all brakes', so the tick scans them by type (`substeps.scan_brake_rows`).
    The brakes' work stays ≤ 0 and the run is the plain reference's bit for bit."""
    from passive_haptic.sim.reference import run_reference

    text = MODEL.read_text(encoding="utf-8")
    assert '<joint name="j1" class="link"/>' in text
    model = tmp_path / "three_brake_arm_bearing.xml"
    model.write_text(
        text.replace('<joint name="j1" class="link"/>', '<joint name="j1" class="link" frictionloss="0.02"/>')
    )
    short = ph.load_scenario("plain_wall_50hz").with_overrides(
        {"device.model": str(model), "duration_s": 0.5}
    )
    result = ph.run_scenario(short, "direct")
    assert result.data.model.dof_frictionloss.any()
    energy = result.recording["brake_energy_J"]
    assert energy[-1] < 0.0 and np.all(energy <= 0.0)
    np.testing.assert_array_equal(result.recording.table, run_reference(short, "direct").table)


def test_a_tendon_limit_beside_the_brakes_is_not_booked_as_brake_work(tmp_path):
    """A device with a limited tendon too: a cable stop on j2 whose upper limit starts 10 mrad
    below the start, so its row acts from the first step. Its force is in qfrc_constraint, so
    the tick must not take qfrc_constraint for the brakes' (the arm's shortcut): it reads the
    brakes' friction rows one by one (`substeps.substeps_tendon_rows`). The brakes' work stays
    ≤ 0, the stop really acts, and the run is the plain reference's bit for bit."""
    from passive_haptic.device.model import build_model
    from passive_haptic.sim.core import Core
    from passive_haptic.sim.reference import run_reference

    start = ph.load_scenario("plain_wall_50hz").with_overrides({"device.model": str(MODEL)})
    q2 = float(kinematics.for_model(build_model(start)[0]).qpos_at(start.operator.start_m)[1])
    text = MODEL.read_text(encoding="utf-8")
    stop = (
        f'    <fixed name="stop" limited="true" range="{q2 - 1.0} {q2 - 0.01}">'
        '<joint joint="j2" coef="1"/></fixed>\n  </tendon>'
    )
    model = tmp_path / "three_brake_arm_stop.xml"
    model.write_text(text.replace("  </tendon>", stop, 1))
    short = start.with_overrides({"device.model": str(model), "duration_s": 0.5})
    core = Core(short, "direct")
    assert core.model.tendon_limited.any()
    assert not core._brake_rows_only  # noqa: SLF001 (the shortcut would book the stop as a brake)
    core.advance(10**6)
    rec = core.recording
    q = rec["q_rad"][:, 1]
    assert q[0] > q2 - 0.01 > q[-1]  # the stop pushed the elbow into its range
    energy = rec["brake_energy_J"]
    assert energy[-1] < 0.0 and np.all(energy <= 0.0)
    np.testing.assert_array_equal(rec.table, run_reference(short, "direct").table)
