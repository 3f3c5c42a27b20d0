"""Wall kinds of passive_haptic.walls: signs, features, forces, validation (issue 11)."""

import copy
import math
import pathlib

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.world import walls as W

ROOT = pathlib.Path(__file__).resolve().parent.parent
SQUARE = [[0.09, 0.225], [0.13, 0.225], [0.13, 0.265], [0.09, 0.265]]
CHANNEL = [[0.06, 0.205], [0.17, 0.205], [0.17, 0.225], [0.06, 0.225]]
# A non-convex (L-shaped) obstacle: reflex vertex at (0.12, 0.24).
L_SHAPE = [[0.09, 0.225], [0.15, 0.225], [0.15, 0.24], [0.12, 0.24], [0.12, 0.27], [0.09, 0.27]]


def all_walls():
    return [
        W.Plane(point_m=(0.0, 0.225), normal=(0.0, -1.0)),
        W.Plane(point_m=(0.11, 0.225), normal=(math.sin(0.14), -math.cos(0.14))),
        W.Circle(center_m=(0.11, 0.255), radius_m=0.03, side="outside"),
        W.Circle(center_m=(0.11, 0.19), radius_m=0.035, side="inside"),
        W.Polygon(vertices_m=SQUARE, side="outside"),
        W.Polygon(vertices_m=CHANNEL, side="inside"),
        W.Polygon(vertices_m=L_SHAPE, side="outside"),
        W.Polygon(vertices_m=L_SHAPE, side="inside"),
    ]


def points(n=400, seed=1):
    rng = np.random.default_rng(seed)
    return np.column_stack((rng.uniform(0.03, 0.2, n), rng.uniform(0.14, 0.30, n)))


# -- sign conventions -------------------------------------------------------------------------
def test_plane_penetration_and_outward_normal():
    w = W.Plane(point_m=(0.0, 0.225), normal=(0.0, -1.0))
    assert w.evaluate(0.1, 0.22) == (0.0, 0.0, -1.0)
    delta, nx, ny = w.evaluate(0.1, 0.227)
    assert delta == pytest.approx(0.002) and (nx, ny) == (0.0, -1.0)
    fx, fy = w.desired_force(0.1, 0.227, 0.0, 0.0)
    assert fx == 0.0 and fy < 0.0  # pushes the handle back out (−y)


def test_plane_normal_is_normalized():
    w = W.Plane(point_m=(0.0, 0.0), normal=(0.0, -3.0))
    assert w.normal_vector == (0.0, -1.0)


@pytest.mark.parametrize(
    "side, inside_point, outside_point, n_expect",
    [
        ("outside", (0.11, 0.23), (0.11, 0.22), (0.0, -1.0)),  # disc: below its lowest point
        ("inside", (0.11, 0.29), (0.11, 0.28), (0.0, -1.0)),  # hole: beyond its top
    ],
)
def test_circle_sides(side, inside_point, outside_point, n_expect):
    w = W.Circle(center_m=(0.11, 0.255), radius_m=0.03, side=side)
    d_in, nx, ny = w.evaluate(*inside_point)
    assert d_in == pytest.approx(0.005) and (nx, ny) == pytest.approx(n_expect)
    d_out, nx, ny = w.evaluate(*outside_point)
    assert d_out == 0.0 and (nx, ny) == pytest.approx(n_expect)
    assert w.gap(*outside_point) == pytest.approx(0.005)


def test_circle_centre_is_deterministic():
    disc = W.Circle(center_m=(0.11, 0.255), radius_m=0.03, side="outside")
    assert disc.evaluate(0.11, 0.255) == (0.03, 1.0, 0.0)
    hole = W.Circle(center_m=(0.11, 0.255), radius_m=0.03, side="inside")
    assert hole.evaluate(0.11, 0.255) == (0.0, -1.0, 0.0)


def test_square_obstacle_outside_and_inside():
    w = W.Polygon(vertices_m=SQUARE, side="outside")
    assert w.evaluate(0.11, 0.22) == (0.0, 0.0, -1.0)  # below the lower face
    delta, nx, ny = w.evaluate(0.11, 0.228)  # 3 mm into the lower face
    assert delta == pytest.approx(0.003) and (nx, ny) == pytest.approx((0.0, -1.0))
    delta, nx, ny = w.evaluate(0.128, 0.245)  # 2 mm into the right face
    assert delta == pytest.approx(0.002) and (nx, ny) == pytest.approx((1.0, 0.0))


def test_channel_inside_rectangle():
    w = W.Polygon(vertices_m=CHANNEL, side="inside")
    assert w.evaluate(0.1, 0.215)[0] == 0.0  # mid-channel: free
    assert w.gap(0.1, 0.215) == pytest.approx(0.01)
    delta, nx, ny = w.evaluate(0.1, 0.227)  # through the upper wall
    assert delta == pytest.approx(0.002) and (nx, ny) == pytest.approx((0.0, -1.0))
    delta, nx, ny = w.evaluate(0.1, 0.203)  # through the lower wall
    assert delta == pytest.approx(0.002) and (nx, ny) == pytest.approx((0.0, 1.0))


def test_vertex_normal_points_from_the_vertex():
    w = W.Polygon(vertices_m=SQUARE, side="outside")
    # Outside the lower-right corner (0.13, 0.225), off both faces' slabs.
    g = w.gap(0.133, 0.221)
    assert g == pytest.approx(0.005)
    delta, nx, ny = w.evaluate(0.133, 0.221)
    assert delta == 0.0 and (nx, ny) == pytest.approx((0.6, -0.8))
    # Exactly on the vertex: the bisector of the two faces' normals.
    assert w.evaluate(0.13, 0.225)[1:] == pytest.approx((math.sqrt(0.5), -math.sqrt(0.5)))
    # Inside a channel, past its convex corner: δ is the distance to the vertex and n_d points
    # from the handle back to the vertex (= the sum of the two half-plane walls' penalties).
    c = W.Polygon(vertices_m=CHANNEL, side="inside")
    delta, nx, ny = c.evaluate(0.173, 0.229)
    assert delta == pytest.approx(0.005) and (nx, ny) == pytest.approx((-0.6, -0.8))
    fx, fy = c.desired_force(0.173, 0.229, 0.0, 0.0)
    k = c.stiffness_N_per_m
    assert (fx, fy) == pytest.approx((-k * 0.003, -k * 0.004))


def test_reflex_vertex_penetration_normal_points_to_the_vertex():
    w = W.Polygon(vertices_m=L_SHAPE, side="outside")
    # Inside the L, nearest to the reflex vertex (0.12, 0.24): out through the notch.
    delta, nx, ny = w.evaluate(0.117, 0.236)
    # Both faces at the notch end before the foot of the perpendicular: the vertex is nearest.
    assert delta == pytest.approx(0.005)
    assert (nx, ny) == pytest.approx((0.6, 0.8))
    # In the notch (free space), diagonal from the reflex vertex: nearest is an edge, gap > 0.
    assert w.gap(0.125, 0.245) == pytest.approx(0.005)


def test_inside_corner_bisector_tie_goes_to_the_first_edge():
    # Exact binary fractions so the two distances tie exactly.
    sq = W.Polygon(vertices_m=[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], side="outside")
    assert sq.evaluate(0.75, 0.25) == (0.25, 0.0, -1.0)  # edge 0 (lower) wins over edge 1
    assert sq.evaluate(0.75, 0.25 + 1e-9)[1:] == (1.0, 0.0)  # just off the bisector: right face
    box = W.Polygon(vertices_m=[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], side="inside")
    assert box.evaluate(0.75, 0.25)[1:] == (0.0, 1.0)
    assert box.gap(0.75, 0.25) == 0.25


@pytest.mark.parametrize("wall", all_walls(), ids=lambda w: f"{w.kind}-{getattr(w, 'side', '')}")
def test_both_sides_of_the_boundary(wall):
    # Walk from surface points a hair outward and inward along n_d (off the vertices, where
    # −n_d of the outgoing edge runs along the incoming one).
    for s in np.linspace(0.003, 0.113, 12):
        x, y, _tx, _ty, nx, ny = wall.surface_point(float(s))
        eps = 1e-7
        assert wall.evaluate(x + eps * nx, y + eps * ny)[0] == 0.0
        delta = wall.evaluate(x - eps * nx, y - eps * ny)[0]
        assert 0.0 < delta < 2e-7


@pytest.mark.parametrize("wall", all_walls(), ids=lambda w: f"{w.kind}-{getattr(w, 'side', '')}")
def test_scalar_and_vectorized_agree(wall):
    xy = points()
    g = wall.signed_gap(xy)
    n = wall.normal(xy)
    scalar = np.array([wall.evaluate(x, y) for x, y in xy])
    assert np.array_equal(scalar[:, 0], np.maximum(0.0, -g))
    assert np.allclose(scalar[:, 1:], n, rtol=0, atol=1e-12)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.allclose([wall.gap(x, y) for x, y in xy], g, rtol=0, atol=1e-15)
    assert np.array_equal(wall.penetration(xy), np.maximum(0.0, -g))
    assert np.all(wall.penetration(xy) >= 0.0)
    t = wall.tangent(xy)
    assert np.allclose(np.einsum("ij,ij->i", t, n), 0.0)


@pytest.mark.parametrize("wall", all_walls(), ids=lambda w: f"{w.kind}-{getattr(w, 'side', '')}")
def test_surface_point_frame_and_arc_length(wall):
    # Off the vertices: around a convex vertex the arc length stays at the vertex's value.
    for s in np.linspace(0.003, 0.113, 12):
        x, y, tx, ty, nx, ny = wall.surface_point(float(s))
        assert abs(wall.gap(x, y)) < 1e-12
        assert wall.arc_length([[x, y]], unwrap=False)[0] == pytest.approx(
            s
            if wall.kind == "plane"
            else (s + math.pi * wall.radius_m) % (2 * math.pi * wall.radius_m) - math.pi * wall.radius_m
            if wall.kind == "circle"
            else s % wall.perimeter_m,
            abs=1e-12,
        )
        # Moving along the ccw tangent increases the arc length; cw flips the tangent.
        a0, a1 = wall.arc_length([[x, y], [x + 1e-5 * tx, y + 1e-5 * ty]])
        assert a1 > a0
        assert wall.surface_point(float(s), "cw")[2:4] == pytest.approx((-tx, -ty))
        assert (tx * nx + ty * ny) == pytest.approx(0.0, abs=1e-12)


def test_arc_length_unwraps_a_full_turn():
    disc = W.Circle(center_m=(0.11, 0.255), radius_m=0.03)
    a = np.linspace(0, 4 * math.pi, 200)
    ring = np.column_stack((0.11 + 0.04 * np.cos(a), 0.255 + 0.04 * np.sin(a)))
    s = disc.arc_length(ring)
    assert s[-1] - s[0] == pytest.approx(2 * 2 * math.pi * 0.03)
    sq = W.Polygon(vertices_m=SQUARE)
    loop = np.array([sq.surface_point(float(v))[:2] for v in np.linspace(0, 0.32, 321)])
    s = sq.arc_length(loop)
    assert s[-1] - s[0] == pytest.approx(0.32) and np.all(np.diff(s) > 0)


# -- the plane reproduces the runner ----------------------------------------------------------
def _runner_formula(k, nx, ny, px, py, xm, ym):
    # passive_haptic/runner.py, _loop, virtual environment block (same grouping).
    delta = -(nx * (xm - px) + ny * (ym - py))
    if delta > 0.0:
        return k * delta * nx, k * delta * ny, delta
    return 0.0, 0.0, 0.0


def test_plane_bit_for_bit_with_runner_formula():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        a = rng.uniform(-math.pi, math.pi)
        scenario_normal = (math.cos(a), math.sin(a))
        px, py = rng.uniform(-0.1, 0.2, 2)
        k = float(rng.uniform(1e3, 1e8))
        w = W.Plane(point_m=(px, py), normal=scenario_normal, stiffness_N_per_m=k)
        nx, ny = w.normal_vector
        x, y = float(px + rng.normal(0, 0.01)), float(py + rng.normal(0, 0.01))
        fx, fy, delta = _runner_formula(k, nx, ny, px, py, x, y)
        assert w.desired_force(x, y, float(rng.normal()), 0.3) == (fx, fy)
        assert w.evaluate(x, y)[0] == delta


def test_plane_bit_for_bit_with_a_run():
    s = ph.load_scenario(ROOT / "scenarios" / "plain_wall_50hz.toml")
    r = ph.run_scenario(s.with_overrides({"duration_s": 0.6}), controller="none")
    rec = r.recording
    w = W.make_wall(s.wall)
    xm, fd = rec["handle_pos_meas_m"], rec["desired_force_N"]
    updates = range(0, rec.n, s.ticks_per_update)
    got = np.array([w.desired_force(float(xm[k, 0]), float(xm[k, 1]), 0.0, 0.0) for k in updates])
    assert np.array_equal(got, fd[list(updates)])
    assert np.any(got[:, 1] < 0.0)  # the run did touch the wall
    true_pen = w.penetration(rec["handle_pos_m"])
    assert np.array_equal(true_pen, rec["penetration_m"])


# -- damping and friction ---------------------------------------------------------------------
def test_friction_opposes_tangential_motion_and_is_bounded():
    mu = 0.3
    for wall in all_walls():
        wall.friction_coefficient = mu
        xy = points(200, seed=3)
        rng = np.random.default_rng(4)
        checked = 0
        for (x, y), (vx, vy) in zip(xy, rng.normal(0, 0.05, (200, 2))):
            delta, nx, ny = wall.evaluate(x, y)
            if delta <= 0.0:
                assert wall.desired_force(x, y, vx, vy) == (0.0, 0.0)
                continue
            fx, fy = wall.desired_force(x, y, vx, vy)
            fn = fx * nx + fy * ny
            ftx, fty = fx - fn * nx, fy - fn * ny
            vn = vx * nx + vy * ny
            vtx, vty = vx - vn * nx, vy - vn * ny
            assert fn == pytest.approx(wall.stiffness_N_per_m * delta)
            assert ftx * vtx + fty * vty < 0.0
            assert math.hypot(ftx, fty) <= mu * fn * (1 + 1e-12)
            checked += 1
        assert checked > 10


def test_friction_regularized_at_zero_speed():
    w = W.Plane(
        point_m=(0.0, 0.225),
        normal=(0.0, -1.0),
        friction_coefficient=0.5,
        friction_regularization_m_per_s=1e-3,
    )
    fn = w.stiffness_N_per_m * 0.001
    assert w.desired_force(0.1, 0.226, 0.0, 0.0) == pytest.approx((0.0, -fn))
    assert w.desired_force(0.1, 0.226, 5e-4, 0.0)[0] == pytest.approx(-0.5 * fn * 0.5)  # viscous
    assert w.desired_force(0.1, 0.226, 0.02, 0.0)[0] == pytest.approx(-0.5 * fn)  # Coulomb


def test_damping_only_inside_and_never_pulls_inward():
    w = W.Circle(center_m=(0.11, 0.255), radius_m=0.03, damping_N_s_per_m=5e4)
    k = w.stiffness_N_per_m
    assert w.desired_force(0.11, 0.222, 0.0, 1.0) == (0.0, 0.0)  # outside, moving in: nothing
    # Inside, moving inward (+y at the lowest point): more push.
    fx, fy = w.desired_force(0.11, 0.226, 0.0, 0.01)
    assert fy == pytest.approx(-(k * 0.001 + 5e4 * 0.01))
    # Inside, leaving fast: k δ − b v_n < 0 is clamped to 0, never an inward pull.
    assert w.desired_force(0.11, 0.226, 0.0, -1.0) == (0.0, 0.0)
    fx, fy = w.desired_force(0.11, 0.226, 0.0, -0.1)  # leaving slowly: less push, still out
    assert -k * 0.001 < fy < 0.0


# -- validation -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "section, key",
    [
        ({"kind": "circle", "radius_m": 0.0}, "wall.radius_m"),
        ({"kind": "circle", "radius_m": -0.01}, "wall.radius_m"),
        ({"kind": "circle", "side": "both"}, "wall.side"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [1, 0]]}, "wall.vertices_m"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [1, 1], [1, 0], [0, 1]]}, "wall.vertices_m"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [0, 1], [1, 1], [1, 0]]}, "wall.vertices_m"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [1, 0], [1, 0], [1, 1]]}, "wall.vertices_m"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [2, 0], [1, 0], [1, 1]]}, "wall.vertices_m"),
        ({"kind": "polygon", "vertices_m": [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0]]}, "wall.vertices_m"),
        ({"kind": "plane", "normal": [0.0, 0.0]}, "wall.normal"),
        ({"kind": "plane", "stiffness_N_per_m": 0.0}, "wall.stiffness_N_per_m"),
        ({"kind": "plane", "friction_coefficient": -0.1}, "wall.friction_coefficient"),
        ({"kind": "plane", "damping_N_s_per_m": -1.0}, "wall.damping_N_s_per_m"),
        ({"kind": "plane", "friction_regularization_m_per_s": 0.0}, "wall.friction_regularization_m_per_s"),
        ({"kind": "sphere"}, "wall.kind"),
    ],
)
def test_validation_names_the_key(section, key):
    with pytest.raises(ValueError, match=f"'{key}'"):
        W.make_wall(section)


def test_validation_messages_say_what_is_wrong():
    with pytest.raises(ValueError, match="crosses edge"):
        W.make_wall({"kind": "polygon", "vertices_m": [[0, 0], [1, 1], [1, 0], [0, 1]]})
    with pytest.raises(ValueError, match="counter-clockwise"):
        W.make_wall({"kind": "polygon", "vertices_m": [[0, 0], [0, 1], [1, 1], [1, 0]]})
    with pytest.raises(ValueError, match="repeat"):
        W.make_wall({"kind": "polygon", "vertices_m": [[0, 0], [1, 0], [1, 1], [1, 0.0]]})


def test_start_inside_any_wall_is_rejected():
    disc = W.Circle(center_m=(0.11, 0.255), radius_m=0.03)
    square = W.Polygon(vertices_m=SQUARE)
    W.check_start([disc, square], (0.055, 0.215))
    with pytest.raises(ValueError, match="'operator.start_m'.*circle"):
        W.check_start([square, disc], (0.11, 0.28))  # in the disc, above the square
    assert square.contains(0.09, 0.23) and square.contains(0.10, 0.24)  # on the surface, inside
    assert not square.contains(0.089, 0.23)


def test_make_wall_reads_a_scenario_section():
    s = ph.load_scenario(ROOT / "scenarios" / "plain_wall_50hz.toml")
    w = W.make_wall(s.wall)
    assert isinstance(w, W.Plane) and w.update_rate_hz == 50
    assert w.damping_N_s_per_m == 0.0 and w.friction_coefficient == 0.0


def test_a_plane_by_its_angle():
    """`[wall] angle_deg` turns the paper's wall (normal (0, −1)) counter-clockwise: the −8°
    scenario's hand-computed normal is what the angle gives; normal and angle are exclusive,
    and an override of one replaces the other."""
    import math

    import passive_haptic as ph

    tilted = ph.load_scenario("plain_wall_m8_50hz")
    assert tilted.wall.angle_deg == pytest.approx(-8.0)
    by_angle = ph.load_scenario("plain_wall_50hz").with_overrides({"wall.angle_deg": -8.0})
    assert by_angle.wall.normal == pytest.approx(tilted.wall.normal, abs=1e-15)
    assert by_angle.wall.normal == pytest.approx((math.sin(math.radians(-8)), -math.cos(math.radians(-8))))
    back = by_angle.with_overrides({"wall.normal": [0.0, -1.0]})
    assert back.wall.angle_deg == 0.0
    doc = copy.deepcopy(by_angle.document)
    doc["wall"]["normal"] = [0.0, -1.0]
    with pytest.raises(ph.ScenarioError, match="'wall.angle_deg' and 'wall.normal' both set"):
        ph.scenario_from_dict(doc)
