"""Kinematics and the coupling matrix, checked against MuJoCo's own quantities."""

import math

import mujoco
import numpy as np
import pytest


def cross2(a, b):
    """z of the 2-D cross product."""
    return a[0] * b[1] - a[1] * b[0]


import passive_haptic as ph
from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r
from passive_haptic.device.model import DeviceGeometry, build_physics
from tests.conftest import ROOT, minimal_document


@pytest.fixture(scope="module")
def physics():
    return build_physics(ph.scenario_from_dict(minimal_document()))


def _set(physics, q):
    m, d = physics.model.ptr, physics.data.ptr
    d.qpos[:] = q
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("q", [(1.52, -1.55), (1.0, -0.8), (0.3, 1.2), (2.0, -2.5)])
def test_jacobian_matches_finite_differences_and_mujoco(physics, q):
    geo = DeviceGeometry.from_model(physics.model.ptr)
    q = np.array(q)
    J = arm_2r.jacobian(q, geo.link1_m, geo.link2_m)
    eps = 1e-6
    fd = np.column_stack(
        [
            (
                arm_2r.forward(q + eps * e, geo.base_m, geo.link1_m, geo.link2_m)
                - arm_2r.forward(q - eps * e, geo.base_m, geo.link1_m, geo.link2_m)
            )
            / (2 * eps)
            for e in np.eye(2)
        ]
    )
    np.testing.assert_allclose(J, fd, atol=1e-8)
    _set(physics, q)
    jacp = np.zeros((3, 2))
    mujoco.mj_jacSite(physics.model.ptr, physics.data.ptr, jacp, None, physics.model.ptr.site("handle").id)
    np.testing.assert_allclose(J, jacp[:2], atol=1e-12)
    np.testing.assert_allclose(
        arm_2r.forward(q, geo.base_m, geo.link1_m, geo.link2_m), physics.handle_position(), atol=1e-12
    )


def test_coupling_read_from_model_equals_documented_ratios(physics):
    C = DeviceGeometry.from_model(physics.model.ptr).coupling
    np.testing.assert_array_equal(C, [[4.0, 0.0], [4.0, 4.0]])  # models/coupled_tendon_arm/README.md
    # Independently of the wrap arrays: tendon lengths are C q.
    q0 = np.array([0.7, -0.4])
    cols = []
    for e in np.eye(2):
        _set(physics, q0 + 1e-3 * e)
        plus = physics.brake_angles()
        _set(physics, q0 - 1e-3 * e)
        cols.append((plus - physics.brake_angles()) / 2e-3)
    np.testing.assert_allclose(np.column_stack(cols), C, atol=1e-9)


def test_coupling_follows_device_overrides():
    doc = minimal_document(device={"reduction_ratio_1": 3.0, "reduction_ratio_2": 5.5})
    physics = build_physics(ph.scenario_from_dict(doc))
    C = DeviceGeometry.from_model(physics.model.ptr).coupling
    np.testing.assert_array_equal(C, [[3.0, 0.0], [5.5, 5.5]])


@pytest.mark.parametrize("q", [(1.52, -1.55), (1.0, -0.8), (1.2, -1.0)])
def test_single_brake_forces_lie_along_the_other_link(physics, q):
    """Brake 2 alone gives joint torques (k2 τ, k2 τ): a handle force along link 1; brake 1 alone
    a force along link 2 (SPEC §2)."""
    m, d = physics.model.ptr, physics.data.ptr
    _set(physics, q)
    geo = DeviceGeometry.from_model(m)
    jacp = np.zeros((3, 2))
    mujoco.mj_jacSite(m, d, jacp, None, m.site("handle").id)
    J = jacp[:2]
    link1 = (physics.named.data.xpos["link2"] - physics.named.data.xpos["base"])[:2]
    link2 = (physics.named.data.xpos["handle"] - physics.named.data.xpos["link2"])[:2]
    for brake, along in ((1, link2), (0, link1)):
        tau_joint = geo.coupling.T @ np.eye(2)[1 - brake]  # brake (2 - brake) alone, unit torque
        F = np.linalg.solve(J.T, tau_joint)
        cross = F[0] * along[1] - F[1] * along[0]
        assert abs(cross) < 1e-9 * np.linalg.norm(F) * np.linalg.norm(along)
    R = force_approximation.reference_forces_two(
        force_approximation.force_map(np.array(q), geo.link1_m, geo.link2_m, geo.coupling)
    )
    assert abs(cross2(R["R2+"], link1)) < 1e-9 * np.linalg.norm(R["R2+"]) * np.linalg.norm(link1)
    assert abs(cross2(R["R1+"], link2)) < 1e-9 * np.linalg.norm(R["R1+"]) * np.linalg.norm(link2)


def test_calibrated_geometry_gives_the_papers_approximation_angles():
    """Along y = 0.225 m, elbow down, R2- makes about 3° with Fd at x = 0.06 m and about 33° at
    x = 0.17 m, and link 1 stays tilted toward +x (θ1 < 90°) from x = 0.055 m on (SPEC §2)."""
    geo = DeviceGeometry.from_model(build_physics(ph.scenario_from_dict(minimal_document())).model.ptr)
    Fd = np.array([0.0, -1.0])

    def gamma(x):
        q = arm_2r.inverse((x, 0.225), geo.base_m, geo.link1_m, geo.link2_m, elbow_sign=-1.0)
        R = force_approximation.reference_forces_two(
            force_approximation.force_map(q, geo.link1_m, geo.link2_m, geo.coupling)
        )["R2-"]
        return float(force_approximation.approximation_angle_deg(Fd, R)), q

    g06, _ = gamma(0.06)
    g17, _ = gamma(0.17)
    assert 2.0 < g06 < 4.0
    assert 32.0 < g17 < 34.0
    for x in np.linspace(0.055, 0.18, 30):
        _, q = gamma(x)
        assert q[1] < 0 and q[0] < math.pi / 2


def test_the_model_file_is_the_source_of_what_a_scenario_leaves_out(tmp_path):
    """A model with other ratios and lengths: the scenario reads them from the file, and a
    [device] key the scenario sets edits the tree (SPEC §2: C is never typed twice)."""
    src = ROOT / "models" / "coupled_tendon_arm"
    xml = (src / "coupled_tendon_arm.xml").read_text()
    xml = xml.replace('coef="4"', 'coef="5"').replace("0 0 0 0.23 0 0", "0 0 0 0.25 0 0")
    xml = xml.replace('<body name="link2" pos="0.23 0 0">', '<body name="link2" pos="0.25 0 0">')
    (tmp_path / "coupled_tendon_arm.xml").write_text(xml)
    (tmp_path / "scene.xml").write_text((src / "scene.xml").read_text())
    doc = minimal_document(device={"model": str(tmp_path / "scene.xml")})
    scenario = ph.scenario_from_dict(doc)
    assert scenario.device.reduction_ratio_1 == 5.0 and scenario.device.reduction_ratio_2 == 5.0
    assert scenario.device.link1_length_m == pytest.approx(0.25)
    geo = DeviceGeometry.from_model(build_physics(scenario).model.ptr)
    np.testing.assert_array_equal(geo.coupling, [[5.0, 0.0], [5.0, 5.0]])
    doc["device"]["reduction_ratio_2"] = 3.0
    geo = DeviceGeometry.from_model(build_physics(ph.scenario_from_dict(doc)).model.ptr)
    np.testing.assert_array_equal(geo.coupling, [[5.0, 0.0], [3.0, 3.0]])


def test_a_model_lacking_a_device_element_is_bad_input(tmp_path):
    src = ROOT / "models" / "coupled_tendon_arm"
    xml = (src / "coupled_tendon_arm.xml").read_text().replace('name="brake2"', 'name="shaft2"')
    (tmp_path / "coupled_tendon_arm.xml").write_text(xml)
    (tmp_path / "scene.xml").write_text((src / "scene.xml").read_text())
    with pytest.raises(ph.ScenarioError, match="brake2"):
        ph.scenario_from_dict(minimal_document(device={"model": str(tmp_path / "scene.xml")}))
