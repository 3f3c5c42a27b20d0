"""Contour and replay operators and the workspace reach check (issue 11)."""

import math
import pathlib
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest

from passive_haptic.device import arm_2r

from passive_haptic.world import operators
from passive_haptic.world import surface_operators as O
from passive_haptic.world import walls as W

ROOT = pathlib.Path(__file__).resolve().parent.parent
SUITE = ROOT / "scenarios" / "suite"
BASE, L1, L2 = (-0.112, 0.0), 0.23, 0.16  # the coupled tendon arm's file values
SQUARE = [[0.09, 0.225], [0.13, 0.225], [0.13, 0.265], [0.09, 0.265]]
CHANNEL = [[0.06, 0.205], [0.17, 0.205], [0.17, 0.225], [0.06, 0.225]]


def op(**kw):
    values = dict(
        kind="contour",
        max_force_N=3.0,
        damping_N_s_per_m=20.0,
        stiffness_N_per_m=300.0,
        speed_m_per_s=0.03,
        depth_m=0.005,
        sense="ccw",
        start_m=(0.1, 0.215),
        direction=(1.0, 0.0),
    )
    values.update(kw)
    return SimpleNamespace(**values)


# -- contour ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "wall, start",
    [
        (W.Plane(point_m=(0.0, 0.225), normal=(0.0, -1.0)), (0.06, 0.215)),
        (W.Plane(point_m=(0.11, 0.225), normal=(math.sin(0.14), -math.cos(0.14))), (0.06, 0.205)),
        (W.Circle(center_m=(0.11, 0.255), radius_m=0.03), (0.09, 0.215)),
        (W.Circle(center_m=(0.11, 0.19), radius_m=0.035, side="inside"), (0.09, 0.19)),
        (W.Polygon(vertices_m=CHANNEL, side="inside"), (0.07, 0.217)),
    ],
    ids=["plane", "tilted", "disc", "hole", "channel"],
)
@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_contour_reference_stays_depth_beyond_the_surface(wall, start, sense):
    c = O.Contour(op(start_m=start, sense=sense), wall)
    refs = np.array([c.reference(t) for t in np.linspace(0.0, 8.0, 801)])
    assert np.allclose(wall.signed_gap(refs), -0.005, rtol=0, atol=1e-12)


def test_contour_starts_at_the_nearest_surface_point_and_moves_at_speed():
    disc = W.Circle(center_m=(0.11, 0.255), radius_m=0.03)
    c = O.Contour(op(start_m=(0.11, 0.215)), disc)
    assert c.surface_frame(0.0)[:2] == pytest.approx((0.11, 0.225))
    assert c.reference(0.0) == pytest.approx((0.11, 0.230))
    # Surface point speed: arc 0.03 m/s × 1 s; ccw under the disc is +x.
    s = disc.arc_length([c.surface_frame(t)[:2] for t in (0.0, 1.0)])
    assert s[1] - s[0] == pytest.approx(0.03)
    assert c.surface_frame(0.1)[0] > 0.11
    cw = O.Contour(op(start_m=(0.11, 0.215), sense="cw"), disc)
    assert cw.surface_frame(0.1)[0] < 0.11


def test_contour_on_plane_matches_slide():
    wall_section = SimpleNamespace(point_m=(0.0, 0.225), normal=(0.0, -1.0))
    slide = operators.Slide(op(kind="slide", start_m=(0.055, 0.215)), wall_section)
    contour = O.Contour(op(start_m=(0.055, 0.215)), W.make_wall(wall_section.__dict__))
    for t in (0.0, 0.5, 2.0):
        assert contour.reference(t) == pytest.approx(slide.reference(t), abs=1e-15)
        assert contour.force(t, 0.07, 0.22, 0.01, 0.0) == pytest.approx(
            slide.force(t, 0.07, 0.22, 0.01, 0.0), abs=1e-12
        )


def test_contour_goes_round_square_corners_continuously():
    square = W.Polygon(vertices_m=SQUARE)
    c = O.Contour(op(start_m=(0.1, 0.215)), square)
    ts = np.linspace(0.0, 7.0, 7001)
    refs = np.array([c.reference(t) for t in ts])
    frames = np.array([c.surface_frame(t) for t in ts])
    # Continuous at reference speed (the corner sweeps too): no step above speed × dt.
    steps = np.linalg.norm(np.diff(refs, axis=0), axis=1)
    assert steps.max() <= 0.03 * 1e-3 * (1 + 1e-6)
    # Always depth_m from its own surface point, and inside the obstacle.
    assert np.allclose(np.linalg.norm(refs - frames[:, :2], axis=1), 0.005)
    assert np.all(square.signed_gap(refs) <= 1e-12)
    # Off the corners' depth × depth squares (farther than √2 depth from every vertex)
    # exactly depth_m deep; inside them nearer the other face, as documented.
    near = np.min(np.linalg.norm(refs[:, None, :] - np.array(SQUARE)[None], axis=2), axis=1)
    far = near > 0.005 * math.sqrt(2) + 1e-9
    assert np.allclose(square.signed_gap(refs[far]), -0.005, atol=1e-12)
    # It visits every face: the surface point's normal takes all four directions.
    normals = {tuple(np.round(n, 6)) for n in frames[:, 2:]}
    assert {(0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)} <= normals
    # One lap: perimeter + four quarter sweeps of radius depth_m.
    assert c._length == pytest.approx(0.16 + 4 * 0.005 * math.pi / 2)


def test_contour_starting_off_a_corner_presses_toward_it():
    square = W.Polygon(vertices_m=SQUARE)
    c = O.Contour(op(start_m=(0.14, 0.215)), square)  # beyond the lower-right corner, diagonal
    qx, qy, nx, ny = c.surface_frame(0.0)
    assert (qx, qy) == pytest.approx((0.13, 0.225))
    assert (nx, ny) == pytest.approx((math.sqrt(0.5), -math.sqrt(0.5)))


# -- replay -----------------------------------------------------------------------------------
def write(tmp_path, text, name="hand.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_replay_path_through_the_hand_impedance(tmp_path):
    write(tmp_path, "# a comment\nt_s, x_m, y_m\n0.0, 0.06, 0.21\n1.0, 0.08, 0.23\n")
    r = O.Replay(op(kind="replay", file="hand.csv"), None, base_dir=tmp_path)
    assert r.kind == "path"
    assert r.reference(0.5) == pytest.approx((0.07, 0.22))
    assert r.reference(-1.0) == (0.06, 0.21) and r.reference(5.0) == (0.08, 0.23)
    assert r.force(0.5, 0.07, 0.219, 0.0, 0.0) == pytest.approx((0.0, 0.3))  # 300 N/m × 1 mm
    fx, fy = r.force(0.5, 0.0, 0.0, 0.0, 0.0)
    assert math.hypot(fx, fy) == pytest.approx(3.0)  # bounded


def test_replay_force(tmp_path):
    write(tmp_path, "t_s,fx_N,fy_N\n0,0,0\n2,0,4\n")
    r = O.Replay(op(kind="replay", file=str(tmp_path / "hand.csv")), None)
    assert r.kind == "force" and O.reference_of(r) is None
    assert r.force(1.0, 0.1, 0.2, 0.0, 0.0) == pytest.approx((0.0, 2.0))
    assert r.force(1.0, 0.1, 0.2, 0.0, 0.01) == pytest.approx((0.0, 2.0 - 0.2))
    assert r.force(3.0, 0.1, 0.2, 0.0, 0.0) == pytest.approx((0.0, 3.0))  # held, saturated


@pytest.mark.parametrize(
    "text, match",
    [
        ("", r"hand\.csv: missing header"),
        ("0.0, 0.06, 0.21\n", r"hand\.csv: line 1: missing header"),
        ("# c\ntime, x, y\n0, 1, 2\n", r"hand\.csv: line 2: unknown header"),
        ("t_s, x_m, y_m\n", r"hand\.csv: no data rows"),
        ("t_s, x_m, y_m\n0, 0.06, 0.21\n0.1, 0.06\n", r"line 3: expected 3 columns"),
        ("t_s, x_m, y_m\n0, 0.06, 0.21\n0.1, abc, 0.2\n", r"line 3, column 2 \(x_m\): not a number"),
        ("t_s, fx_N, fy_N\n0, 0, 0\n0.1, 1, nan\n", r"line 3, column 3 \(fy_N\): not finite"),
        (
            "t_s, x_m, y_m\n0, 0.06, 0.21\n0.2, 0.06, 0.21\n0.2, 0.07, 0.21\n",
            r"line 4, column 1 \(t_s\): time 0.2 s is not greater",
        ),
        ("t_s, x_m, y_m\n0.3, 0.06, 0.21\n0.1, 0.06, 0.21\n", r"line 3, column 1 \(t_s\)"),
    ],
)
def test_replay_csv_errors_name_file_line_and_column(tmp_path, text, match):
    write(tmp_path, text)
    with pytest.raises(ValueError, match=match):
        O.read_replay_csv(tmp_path / "hand.csv")


def test_replay_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match=r"nope\.csv: cannot read"):
        O.Replay(op(kind="replay", file="nope.csv"), None, base_dir=tmp_path)


def test_shipped_replay_example_parses_and_is_reproducible(tmp_path):
    kind, times, values = O.read_replay_csv(SUITE / "data" / "reach_tremor.csv")
    assert kind == "path" and times[0] == 0.0 and times[-1] == pytest.approx(4.0)
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_replay", SUITE / "data" / "make_replay.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rows = module.make()
    assert np.allclose(rows[:, 1:], np.array(values), atol=5e-7)


# -- workspace --------------------------------------------------------------------------------
def test_path_leaves_workspace_finds_the_first_time():
    def slide(t):  # +x along y = 0.225 at 0.04 m/s from x = 0.055
        return 0.055 + 0.04 * t, 0.225

    t_out = O.path_leaves_workspace(slide, 300.0, BASE, L1, L2)
    # |r − base| = l1 + l2 at x = −0.112 + sqrt(0.39² − 0.225²).
    expect = (-0.112 + math.sqrt(0.39**2 - 0.225**2) - 0.055) / 0.04
    assert t_out == pytest.approx(expect, abs=1e-5)
    with pytest.raises(ValueError):  # agrees with arm_2r.inverse just past it
        arm_2r.inverse(slide(t_out + 1e-4), BASE, L1, L2)
    arm_2r.inverse(slide(t_out - 1e-4), BASE, L1, L2)
    assert t_out == pytest.approx(3.789, abs=1e-3)  # a 4 s slide at 0.04 m/s runs out of reach
    assert O.path_leaves_workspace(slide, 3.7, BASE, L1, L2) is None
    message = O.workspace_message(slide, t_out, BASE, L1, L2)
    assert f"t = {t_out:.3f} s" in message and "reach 0.0700..0.3900 m" in message


def test_path_too_close_to_the_base_leaves_the_workspace():
    def inward(t):
        return 0.1 - 0.05 * t, 0.0  # straight toward the base, into the inner hole

    t_out = O.path_leaves_workspace(inward, 10.0, BASE, L1, L2)
    x, y = inward(t_out)
    assert math.hypot(x - BASE[0], y - BASE[1]) == pytest.approx(0.07, abs=1e-6)
    assert t_out == pytest.approx((0.212 - 0.07) / 0.05, abs=1e-5)
    assert O.path_leaves_workspace(lambda t: (1.0, 1.0), 1.0, BASE, L1, L2) == 0.0


# -- the suite drafts -------------------------------------------------------------------------
def suite_operator(path):
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    wall = W.make_wall(doc["wall"])
    section = op(**doc["operator"])
    if section.kind == "slide":
        o = operators.Slide(section, SimpleNamespace(point_m=wall.point_m, normal=wall.normal_vector))
    else:
        o = O.make(section, wall, path.parent)
    return doc, wall, section, o


SUITE_FILES = sorted(SUITE.glob("*.toml"))


def test_suite_has_the_nine_tasks():
    assert {p.stem for p in SUITE_FILES} == {
        "plane_50hz",
        "plane_20hz",
        "tilted_plane_50hz",
        "disc_convex",
        "hole_concave",
        "square_corners",
        "channel",
        "friction_wall",
        "replay_hand",
    }


@pytest.mark.parametrize("path", SUITE_FILES, ids=lambda p: p.stem)
def test_suite_geometry_in_reach_and_link1_never_vertical(path):
    doc, wall, section, o = suite_operator(path)
    # [expect] bounds are set from measured runs (tests/test_suite.py checks their shape)
    W.check_start(wall, section.start_m)
    reference = O.reference_of(o)
    duration = doc["duration_s"]
    assert O.path_leaves_workspace(reference, duration, BASE, L1, L2, margin_m=0.005) is None
    # Link 1 stays tilted toward +x (θ1 < 90°, README of the arm) with the elbow θ2 < 0,
    # along the reference and along the surface point it follows.
    ts = np.linspace(0.0, duration, 201)
    pts = [reference(t) for t in ts] + [tuple(section.start_m)]
    if hasattr(o, "surface_frame"):
        pts += [o.surface_frame(t)[:2] for t in ts]
    for p in pts:
        q1, q2 = arm_2r.inverse(p, BASE, L1, L2)
        assert math.degrees(q1) < 89.0 and q2 < 0.0, (p, math.degrees(q1))


@pytest.mark.slow
def test_a_jammed_contour_is_warned_about_and_a_free_one_is_not():
    import passive_haptic as ph
    from passive_haptic.analysis.run_warnings import jam_warning

    jammed = ph.run_scenario(ph.load_scenario("disc_convex"), controller="none")
    assert jammed.metrics["tangential_distance_m"] < 0.2 * 0.12
    assert "jammed" in jam_warning(jammed.scenario, jammed.metrics)
    free = ph.run_scenario(ph.load_scenario("hole_concave"), controller="none")
    assert jam_warning(free.scenario, free.metrics) is None
