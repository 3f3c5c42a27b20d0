"""Figures: `compare` (Fig. 8-like) and `fme` (Figs. 2-3) write PNGs of the computed values."""

import subprocess
import sys

import numpy as np
import pytest

from passive_haptic import cli

from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r

from passive_haptic.output.figures import paper_force_ellipses as fme_plot

from passive_haptic.output.figures import compare as plots

from passive_haptic.sim import runner

from passive_haptic.output import trace
from passive_haptic.control.controllers import BUILTIN
from tests.conftest import SCENARIO_DIR

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _scenario_file(tmp_path, duration_s=1.0):
    text = (SCENARIO_DIR / "plain_wall_50hz.toml").read_text()
    path = tmp_path / "short.toml"
    path.write_text(text.replace("duration_s = 4.0", f"duration_s = {duration_s}"))
    return path


def _is_png(path):
    data = path.read_bytes()
    return len(data) > 10_000 and data.startswith(PNG_SIGNATURE)


@pytest.fixture(scope="module")
def two_runs(plain_wall_50hz):
    scenario = plain_wall_50hz.with_overrides({"duration_s": 1.0})
    return {name: runner.run_scenario(scenario, controller=name) for name in ("none", "direct")}


@pytest.mark.slow
def test_compare_runs_every_controller_and_writes_one_png(tmp_path, capsys):
    out = tmp_path / "cmp.png"
    assert cli.main(["compare", str(_scenario_file(tmp_path)), "--plot", str(out)]) == 0
    captured = capsys.readouterr()
    header = captured.out.splitlines()[0].split()
    assert header == list(BUILTIN)  # the metrics table, one column per controller
    assert "max_penetration_m [mm]" in captured.out
    for name in BUILTIN:
        assert f"{name}" in captured.err and "done" in captured.err  # progress
    assert _is_png(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cmp.png", "short.toml"]


@pytest.mark.slow
def test_compare_figure_has_fig8_rows_and_shared_scales(two_runs):
    fig = plots.compare_figure(two_runs)
    axes = np.array(fig.axes[: len(plots.ROWS) * 2]).reshape(len(plots.ROWS), 2)
    for row, key in enumerate(plots.ROWS):
        assert axes[row, 0].get_ylim() == axes[row, 1].get_ylim(), key
        assert "[" in axes[row, 0].get_ylabel(), key  # units on every row
    assert axes[-1, 0].get_xlabel() == "sim time t [s]"
    assert fig.legends and len(fig.legends[0].get_texts()) >= 4
    # Row 1 draws the path in mm, row 2 the recorded penetration in mm, the last row every
    # brake's shaft speed.
    rec = two_runs["direct"].recording
    np.testing.assert_array_equal(axes[0, 1].lines[0].get_ydata(), rec["handle_pos_m"][:, 1] * 1e3)
    np.testing.assert_array_equal(axes[1, 1].lines[0].get_ydata(), rec["penetration_m"] * 1e3)
    speed = axes[plots.ROWS.index("brake_speed"), 1]
    for b in range(plots.brake_count(rec)):
        assert any(
            np.array_equal(line.get_ydata(), rec["shaft_rate_rad_per_s"][:, b]) for line in speed.lines
        ), b


@pytest.mark.slow
def test_brake_torque_row_draws_command_and_torque_of_every_brake_and_shades_saturation(two_runs):
    fig = plots.compare_figure(two_runs)
    axes = np.array(fig.axes[: len(plots.ROWS) * 2]).reshape(len(plots.ROWS), 2)
    result = two_runs["none"]
    rec, limit = result.recording, result.scenario.device.brake_max_torque_N_m
    ax = axes[plots.ROWS.index("brake_torque"), 0]
    ys = [line.get_ydata() for line in ax.lines]
    for b in range(plots.brake_count(rec)):
        assert any(np.array_equal(y, rec["brake_command_N_m"][:, b]) for y in ys), b
        assert any(np.array_equal(y, rec["brake_torque_N_m"][:, b]) for y in ys), b
    assert any(np.allclose(y, limit) for y in ys)  # the limit line
    # Saturated = the command at the limit (derived here, not with the figure's helpers): one
    # shaded span per run of saturated ticks, covering exactly those ticks.
    dt = result.scenario.control_period_s
    sat = rec["brake_command_N_m"] >= limit * (1.0 - 1e-9)
    assert sat.sum() > 0  # no control saturates brake 2 at every contact
    runs = sum(
        int(np.count_nonzero(np.diff(np.r_[0, sat[:, b].astype(int)]) == 1)) for b in range(sat.shape[1])
    )
    assert len(ax.patches) == runs
    widths = [p.get_width() for p in ax.patches]
    assert sum(widths) == pytest.approx(sat.sum() * dt)
    # The legend names every brake in the colour its lines are drawn in.
    legend = {t.get_text(): h for t, h in zip(fig.legends[0].get_texts(), fig.legends[0].legend_handles)}
    for b in range(plots.brake_count(rec)):
        assert legend[f"brake {b + 1}"].get_color() == plots.BRAKE_COLORS[b]
        assert any(line.get_color() == plots.BRAKE_COLORS[b] for line in ax.lines)


@pytest.mark.slow
def test_compare_y_labels_do_not_overlap(two_runs):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = plots.compare_figure(two_runs)
    renderer = FigureCanvasAgg(fig).get_renderer()
    boxes = [ax.yaxis.label.get_window_extent(renderer) for ax in fig.axes[::2]]
    for a, b in zip(boxes, boxes[1:]):
        assert not a.overlaps(b)


def test_stuck_shading_follows_the_metrics_definition(two_runs):
    for result in two_runs.values():
        rec = result.recording
        stuck = plots.brake_stuck(rec, result.scenario, 1)
        contact = rec["penetration_m"] > 0
        assert stuck[contact].mean() == pytest.approx(result.metrics["stick_fraction"][1])
        spans = plots.stuck_intervals(rec["t_s"], stuck, result.scenario.control_period_s)
        covered = sum(b - a for a, b in spans)
        assert covered == pytest.approx(stuck.sum() * result.scenario.control_period_s)


def test_stuck_intervals_are_the_contiguous_runs():
    t = np.arange(8) * 0.5
    spans = plots.stuck_intervals(t, [0, 1, 1, 0, 0, 1, 0, 1], 0.5)
    assert spans == [(0.5, 1.5), (2.5, 3.0), (3.5, 4.0)]
    assert plots.stuck_intervals(t, np.zeros(8, bool), 0.5) == []


@pytest.mark.slow
def test_compare_rrd_holds_one_recording_per_controller(tmp_path):
    out, rrd = tmp_path / "cmp.png", tmp_path / "cmp.rrd"
    assert (
        cli.main(
            [
                "compare",
                str(_scenario_file(tmp_path, 0.5)),
                "--plot",
                str(out),
                "--controllers",
                "none,direct",
                "--rrd",
                str(rrd),
            ]
        )
        == 0
    )
    verify = subprocess.run(
        [sys.executable, "-m", "rerun_cli", "rrd", "verify", str(rrd)], capture_output=True, text=True
    )
    assert verify.returncode == 0, verify.stderr
    assert len(trace.rr.chunk.RrdReader(str(rrd)).recordings()) == 2


@pytest.mark.slow
def test_a_figure_that_fails_to_write_leaves_nothing(tmp_path, two_runs, monkeypatch):
    fig = plots.compare_figure(two_runs)

    def broken(path, **kwargs):
        with open(path, "wb") as f:
            f.write(PNG_SIGNATURE)  # half a file, then the failure
        raise OSError("disk full")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(OSError):
        plots.save_figure(fig, tmp_path / "x.png")
    assert list(tmp_path.iterdir()) == []


def test_bad_figure_names_are_bad_input(tmp_path):
    scenario = str(_scenario_file(tmp_path))
    assert cli.main(["compare", scenario, "--plot", str(tmp_path / "x.pdf")]) == 2
    assert cli.main(["compare", scenario, "--plot", str(tmp_path / "no" / "x.png")]) == 2
    assert (
        cli.main(["compare", scenario, "--plot", str(tmp_path / "x.png"), "--controllers", "none,nope"]) == 2
    )
    assert (
        cli.main(["fme", "--theta1-deg", "45", "--theta2-deg", "0", "--plot", str(tmp_path / "x.png")]) == 2
    )  # stretched arm: singular


@pytest.mark.slow
def test_fme_fig2_writes_a_png(tmp_path, capsys):
    out = tmp_path / "fig2.png"
    assert cli.main(["fme", "--theta1-deg", "45", "--theta2-deg", "90", "--plot", str(out)]) == 0
    assert _is_png(out)
    printed = capsys.readouterr().out
    for name in ("R1+", "R1-", "R2+", "R2-"):
        assert name in printed


@pytest.mark.slow
def test_fme_fig2_labels_the_four_reference_forces():
    case = fme_plot.make_case(45, 90, "identity")
    fig, samples = fme_plot.figure(case)
    texts = {t.get_text() for t in fig.axes[1].texts}
    assert {"R1+", "R1-", "R2+", "R2-"} <= texts and samples == []
    # The drawn arrows end at the reference forces fme computes.
    tips = [tuple(np.round(a.xy, 12)) for a in fig.axes[1].texts if hasattr(a, "xy")]
    for r in force_approximation.reference_forces_two(case.G).values():
        assert tuple(np.round(r, 12)) in tips


@pytest.mark.slow
def test_fme_fig3_labels_the_samples_with_the_regions_fme_computes(tmp_path, capsys):
    velocity = (0.0, -0.05)  # the paper: the handle moving -y
    case = fme_plot.make_case(45, 90, "identity")
    fig, samples = fme_plot.figure(case, velocity)
    rates = np.linalg.solve(arm_2r.jacobian(np.radians([45, 90]), 0.2, 0.2), velocity)
    drawn = " ".join(t.get_text() for t in fig.axes[1].texts)
    for s in samples:
        region, Fc, _ = force_approximation.approximate_two(s.desired_N, case.G, rates, -s.desired_N, 0.0)
        assert s.region == region
        np.testing.assert_allclose(s.control_N, Fc)
        words = {
            force_approximation.REGION_I: "region I",
            force_approximation.REGION_II: "region II",
            force_approximation.REGION_ACTIVE: "active",
        }[region]
        assert f"{s.label} → {words}" in drawn
    # The paper's reading of Fig. 3: Fd1 region I, Fd2 region II, Fd3 active; FME 2 available.
    assert [s.region for s in samples] == [
        force_approximation.REGION_I,
        force_approximation.REGION_II,
        force_approximation.REGION_ACTIVE,
    ]
    assert fme_plot.available_quadrant(rates) == 1
    out = tmp_path / "fig3.png"
    assert (
        cli.main(
            [
                "fme",
                "--theta1-deg",
                "45",
                "--theta2-deg",
                "90",
                "--velocity",
                "0",
                "-0.05",
                "--plot",
                str(out),
            ]
        )
        == 0
    )
    assert _is_png(out)
    printed = capsys.readouterr().out
    assert "Fd1" in printed and "region I" in printed and "region II" in printed
    assert "active" in printed and "passive FME 2 available" in printed


@pytest.mark.slow
def test_fme_tendon_coupling_uses_the_model_geometry(tmp_path):
    case = fme_plot.make_case(80, -110, "tendon")
    assert (case.link1_m, case.link2_m) == (0.23, 0.16)
    np.testing.assert_array_equal(case.coupling, [[4.0, 0.0], [4.0, 4.0]])
    # Brake 2 alone (τB = (0, 1)) pushes along link 1 (SPEC §2).
    r2 = force_approximation.reference_forces_two(case.G)["R2+"]
    link1 = np.array([np.cos(case.q_rad[0]), np.sin(case.q_rad[0])])
    assert abs(r2[0] * link1[1] - r2[1] * link1[0]) < 1e-9 * np.linalg.norm(r2)
    out = tmp_path / "t.png"
    assert (
        cli.main(
            [
                "fme",
                "--theta1-deg",
                "80",
                "--theta2-deg",
                "-110",
                "--coupling",
                "tendon",
                "--velocity",
                "0.03",
                "0",
                "--plot",
                str(out),
            ]
        )
        == 0
    )
    assert _is_png(out)
