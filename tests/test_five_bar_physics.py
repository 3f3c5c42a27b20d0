"""Physics invariants of the five-bar (models/five_bar/), on raw mujoco: no runner needed.

Both scenes: `scene.xml` (two brakes on the base joints) and `scene_pter.xml` (four brakes,
P-TER's arrangement). The hand is a force on the handle site (through the site Jacobian, as the
runner applies it); brakes are the tendons' frictionloss held constant.
"""

import math
import pathlib

import mujoco
import numpy as np
import pytest

from passive_haptic.device.five_bar import FiveBarGeometry, brake_coupling

MODELS = pathlib.Path(__file__).resolve().parents[1] / "models" / "five_bar"
SCENES = ("scene.xml", "scene_pter.xml")
START_M = (0.055, 0.215)  # the plain-wall run's start pose, where the path is closest to its end
END_M = (0.175, 0.225)  # and where it ends (4 s at 0.03 m/s from x = 0.055 m)
PUSH_N = 3.0  # the operator's largest force
BRAKE_N_M = 1.0  # the brakes' torque limit
DIRECTIONS = [(math.cos(a), math.sin(a)) for a in np.arange(8) * math.pi / 4]


def _load(scene, **option):
    model = mujoco.MjModel.from_xml_path(str(MODELS / scene))
    for name, value in option.items():
        setattr(model.opt, name, value)
    return model


def _at(model, pose):
    data = mujoco.MjData(model)
    data.qpos[:] = FiveBarGeometry.from_model(model).qpos(model, pose)
    mujoco.mj_forward(model, data)
    return data


def _gap_m(model, data):
    return float(np.linalg.norm(data.site("handle").xpos - data.site("distal2_tip").xpos))


def _push(model, data, force_fn, seconds, on_step=None):
    """Steps `seconds` with the hand force force_fn(t) (2,) on the handle site."""
    site = model.site("handle").id
    jacp = np.zeros((3, model.nv))
    for k in range(int(round(seconds / model.opt.timestep))):
        f = force_fn(data.time)
        mujoco.mj_jacSite(model, data, jacp, None, site)
        data.qfrc_applied[:] = jacp.T @ np.array([f[0], f[1], 0.0])
        mujoco.mj_step(model, data)
        if on_step is not None:
            on_step(k)


def _creep(model, pose, direction, seconds=1.0):
    """All brakes at their limit against a constant 3 N push: (mean handle speed over the run,
    which includes the loop's static opening; speed over the second half; largest loop gap)."""
    model.tendon_frictionloss[:] = BRAKE_N_M
    data = _at(model, pose)
    start = data.site("handle").xpos.copy()
    marks, gaps = {}, [0.0]
    half = int(round(seconds / model.opt.timestep)) // 2

    def record(k):
        gaps.append(_gap_m(model, data))
        if k == half:
            marks["mid"] = data.site("handle").xpos.copy()

    _push(model, data, lambda t: PUSH_N * np.asarray(direction), seconds, record)
    end = data.site("handle").xpos
    return (
        float(np.linalg.norm(end - start)) / seconds,
        float(np.linalg.norm(end - marks["mid"])) / (seconds / 2),
        max(gaps),
    )


@pytest.mark.parametrize("scene", SCENES)
def test_scene_loads_and_steps_with_no_mujoco_warning(scene):
    model = _load(scene)
    model.tendon_frictionloss[:] = 0.2
    data = _at(model, START_M)
    _push(model, data, lambda t: (2.0 * math.cos(3 * t), 2.0 * math.sin(5 * t)), 1.0)
    assert all(w.number == 0 for w in data.warning)
    assert np.isfinite(data.qpos).all()


def test_brake_tendons_carry_the_couplings():
    """C read back from the compiled scenes: k I and P-TER's k [[1,0],[0,1],[1,-1],[1,1]]."""
    np.testing.assert_array_equal(brake_coupling(_load("scene.xml")), 4.0 * np.eye(2))
    np.testing.assert_array_equal(
        brake_coupling(_load("scene_pter.xml")), 4.0 * np.array([[1, 0], [0, 1], [1, -1], [1, 1]])
    )


def test_home_pose_is_closed_and_kinematics_match_mujoco():
    model = _load("scene.xml")
    geo = FiveBarGeometry.from_model(model)
    assert _gap_m(model, _at(model, geo.home_handle_m)) < 1e-9
    for pose in (START_M, END_M, (0.115, 0.24)):
        data = _at(model, pose)
        np.testing.assert_allclose(data.site("handle").xpos[:2], pose, atol=1e-12)
        assert _gap_m(model, data) < 1e-9
        q = geo.inverse(pose)
        step = 1e-7
        numeric = np.column_stack(
            [(geo.forward(q + step * e) - geo.forward(q - step * e)) / (2 * step) for e in np.eye(2)]
        )
        np.testing.assert_allclose(geo.jacobian(q), numeric, atol=1e-8)


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("brake_N_m", [0.0, 0.05, BRAKE_N_M], ids=["free", "slipping", "stuck"])
def test_loop_stays_closed_under_a_3N_push(scene, brake_N_m):
    """Closure error |handle − distal2_tip| < 1 µm while a 3 N push acts, free, slipping or
    stuck, for 50 ms: the free handle reaches ~0.5 m/s, 15× the plain wall's slide speed.

    The closure's error is dynamic: MuJoCo's constraint tracks the loop's velocity-product
    (centripetal) accelerations through its reference dynamics (timeconst 1 ms), so the gap grows
    with speed squared: measured ~0.2 µm at 50 ms and 1.4 µm at 100 ms (~1 m/s, 10 rad/s at the
    joints) in the worst direction (−y, the chains folding toward the base)."""
    model = _load(scene)
    for direction in DIRECTIONS:
        model.tendon_frictionloss[:] = brake_N_m
        data = _at(model, START_M)
        gaps = []
        _push(
            model,
            data,
            lambda t: PUSH_N * np.asarray(direction),
            0.05,
            lambda k: gaps.append(_gap_m(model, data)),
        )
        assert max(gaps) < 1e-6, (direction, max(gaps))


@pytest.mark.slow
@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("pose", [START_M, END_M], ids=["start", "end"])
def test_all_brakes_stuck_hold_the_handle_in_every_direction(scene, pose):
    """Creep < 10 µm/s in 8 directions with the loop closed (gap < 1 µm)."""
    model = _load(scene)
    for direction in DIRECTIONS:
        mean, late, gap = _creep(model, pose, direction)
        assert mean < 10e-6 and late < 10e-6, (direction, mean, late)
        assert gap < 1e-6, (direction, gap)


def test_default_brake_impedance_opens_the_loop_under_noslip():
    """Why the brakes carry solimpfriction 0.9999: with MuJoCo's default friction impedance the
    main solve lets the stuck brakes give, noslip then removes the give by changing the friction
    forces alone, and the loop closure (solved with the old forces) is left open by more than
    1 µm; with the model's impedance it stays below 0.1 µm. Measured at 0.5 ms (the step it was
    found at); at the shipped 0.125 ms the default impedance opens it by 0.11 µm only."""
    stiff = _load("scene.xml", timestep=0.0005)
    default = _load("scene.xml", timestep=0.0005)
    default.tendon_solimp_fri[:, :3] = (0.9, 0.95, 0.001)
    worst_default = max(_creep(default, START_M, d, 0.5)[2] for d in DIRECTIONS)
    worst_stiff = max(_creep(stiff, START_M, d, 0.5)[2] for d in DIRECTIONS)
    assert worst_default > 1e-6
    assert worst_stiff < 1e-7


@pytest.mark.slow
def test_with_default_friction_and_no_noslip_the_stuck_brakes_creep():
    """The other side of the creep bound (SPEC §2 trap): with MuJoCo's default friction
    impedance and reference and no noslip, 'stuck' brakes creep by millimetres per second."""
    model = _load("scene.xml", noslip_iterations=0)
    model.tendon_solimp_fri[:, :3] = (0.9, 0.95, 0.001)
    model.tendon_solref_fri[:] = (0.02, 1.0)
    assert max(_creep(model, START_M, d, 0.5)[1] for d in DIRECTIONS) > 1e-3


@pytest.mark.parametrize("scene", SCENES)
def test_free_handle_moves_along_the_push(scene):
    model = _load(scene)
    for direction in DIRECTIONS:
        model.tendon_frictionloss[:] = 0.0
        data = _at(model, START_M)
        start = data.site("handle").xpos[:2].copy()
        _push(model, data, lambda t: PUSH_N * np.asarray(direction), 0.05)
        moved = data.site("handle").xpos[:2] - start
        assert np.linalg.norm(moved) > 1e-3
        assert moved @ np.asarray(direction) > 0.5 * np.linalg.norm(moved)


def _friction_power_W(model, data):
    """Σ over the brake (tendon friction) rows of f_r · (J_r q̇): the brakes' power."""
    rates = np.zeros(data.nefc)
    mujoco.mj_mulJacVec(model, data, rates, data.qvel)
    rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON
    return float(data.efc_force[rows] @ rates[rows])


def _hand(data, center=(0.115, 0.215), radius_m=0.03, hz=1.0, stiffness_N_per_m=150.0):
    """A hand that drags the handle round a 3 cm circle inside the workspace (a spring to a
    moving target, at most 3 N): sustained stick and slip without leaving the workspace."""

    def force(t):
        target = np.asarray(center) + radius_m * np.array(
            [math.cos(2 * math.pi * hz * t), math.sin(2 * math.pi * hz * t)]
        )
        f = stiffness_N_per_m * (target - data.site("handle").xpos[:2])
        n = np.linalg.norm(f)
        return f if n <= PUSH_N else f * (PUSH_N / n)

    return force


@pytest.mark.slow
@pytest.mark.parametrize("scene", SCENES)
def test_brakes_never_produce_energy(scene):
    """The hand drags the handle round a circle against brakes whose torques vary, so they
    stick and slip: the brakes' energy is negative and their power never exceeds 1e-5 W.

    Why not ≤ 0 exactly: MuJoCo's friction row tracks a reference deceleration −b·v
    (b = 2/timeconst); when the hand decelerates a shaft faster than that, the regularized
    friction pushes along the motion. With the scenes' solreffriction (1 ms) the worst step
    measured 8e-7 W (P-TER; 1e-7 W two brakes); MuJoCo's default 20 ms gives 0.05 W
    (`test_default_brake_reference_makes_brakes_active`)."""
    model = _load(scene)
    data = _at(model, START_M)
    rng = np.random.default_rng(0)
    phases = rng.uniform(0, 2 * math.pi, size=len(model.tendon_frictionloss))
    powers = []

    def step(k):
        powers.append(_friction_power_W(model, data))
        model.tendon_frictionloss[:] = 0.02 + 0.02 * (1 + np.sin(7 * data.time + phases))

    _push(model, data, _hand(data), 2.0, step)
    powers = np.array(powers)
    assert powers.max() <= 1e-5
    assert powers.sum() * model.opt.timestep < -0.1


@pytest.mark.slow
def test_default_brake_reference_makes_brakes_active():
    """The other side: with MuJoCo's default solreffriction (20 ms) the same drag shows steps
    where the brakes deliver power (> 1 mW)."""
    model = _load("scene.xml")
    model.tendon_solref_fri[:] = (0.02, 1.0)
    data = _at(model, START_M)
    powers = []

    def step(k):
        powers.append(_friction_power_W(model, data))
        model.tendon_frictionloss[:] = 0.02 + 0.02 * (1 + np.sin(7 * data.time + np.arange(2)))

    _push(model, data, _hand(data), 2.0, step)
    assert max(powers) > 1e-3


@pytest.mark.parametrize("scene", SCENES)
def test_halving_the_timestep_keeps_a_1s_trajectory(scene):
    """A 1 s slipping-brake trajectory at 0.5 ms and 0.25 ms: the handle paths differ by less
    than 1% of the distance travelled."""
    paths = []
    for dt in (5e-4, 2.5e-4):
        model = _load(scene, timestep=dt)
        model.tendon_frictionloss[:] = 0.02  # slipping under the push: ~0.5 N at the handle
        data = _at(model, START_M)
        samples = []
        every = int(round(1e-3 / dt))
        _push(
            model,
            data,
            lambda t: (2.5, 1.0 * math.sin(6 * t)),
            1.0,
            lambda k: samples.append(data.site("handle").xpos[:2].copy()) if (k + 1) % every == 0 else None,
        )
        paths.append(np.array(samples))
    travelled = np.linalg.norm(paths[0][-1] - paths[0][0])
    assert travelled > 0.02
    assert np.abs(paths[0] - paths[1]).max() < 0.01 * travelled
