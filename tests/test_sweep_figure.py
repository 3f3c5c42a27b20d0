"""The sweep figure (output/figures/sweep.py) from plain rows, and the library's plotting rule:
no pyplot and no backend switch anywhere in the package."""

import os
import pathlib
import re

os.environ.setdefault("MUJOCO_GL", "disabled")

import matplotlib.colors as mcolors
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from passive_haptic.output.figures import sweep as sweep_fig

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "passive_haptic"


def _rows(rates=(20, 50), responses=(0.01, 0.02), controllers=("direct", "indirect"), failed_run=None):
    rows = []
    for rate in rates:
        for resp in responses:
            for c in controllers:
                run = len(rows)
                rows.append(
                    {
                        "run": run,
                        "wall.update_rate_hz": rate,
                        "device.brake_response_time_s": resp,
                        "seed": 0,
                        "controller": c,
                        "max_penetration_m": 0.001 * (1 + run),
                        "contact_count": run,
                        "passivity_min_J": -float(run),
                        "mean_tangential_hand_force_N": 0.3,
                        "error": "SimulationError: x" if run == failed_run else "",
                    }
                )
    return rows


KEYS = ["wall.update_rate_hz", "device.brake_response_time_s", "seed"]


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if len(ln.get_xdata())]


def test_colour_encodes_the_controller_and_line_style_the_next_varying_key():
    fig = sweep_fig.sweep_figure(_rows(), KEYS, "plain_wall_50hz")
    lines = _data_lines(fig.axes[0])
    assert len(lines) == 4  # 2 controllers × 2 response times, x = update rate
    colours = {mcolors.to_hex(ln.get_color()) for ln in lines}
    styles = {str(ln.get_linestyle()) for ln in lines}
    assert len(colours) == 2 and len(styles) == 2
    # Same colour ⇔ same controller: the two lines of one colour hold different styles.
    by_colour: dict[str, set] = {}
    for ln in lines:
        by_colour.setdefault(mcolors.to_hex(ln.get_color()), set()).add(str(ln.get_linestyle()))
    assert all(len(s) == 2 for s in by_colour.values())


def test_title_names_the_scenario_and_the_constant_keys_and_axes_carry_units():
    fig = sweep_fig.sweep_figure(_rows(), KEYS, "plain_wall_50hz")
    assert "plain_wall_50hz" in fig.get_suptitle() and "8 runs" in fig.get_suptitle()
    texts = [t.get_text() for t in fig.texts]
    assert any("seed = 0" in t for t in texts)  # held constant, neither axis nor legend
    ax = fig.axes[0]
    assert ax.get_xlabel() == "wall.update_rate_hz [Hz]"
    assert ax.get_ylabel() == "max δ [mm]"
    assert max(max(ln.get_ydata()) for ln in _data_lines(ax)) == pytest.approx(8.0)  # mm


@pytest.mark.slow
def test_legend_lies_outside_every_panel():
    fig = sweep_fig.sweep_figure(_rows(), KEYS, "s")
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    box = fig.legends[0].get_window_extent(renderer)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "direct" in labels and "device.brake_response_time_s = 0.02" in labels
    for ax in fig.axes:
        assert not box.overlaps(ax.get_tightbbox(renderer)), ax.get_title()


def test_failed_runs_are_left_out_and_counted():
    fig = sweep_fig.sweep_figure(_rows(failed_run=0), KEYS, "s")
    assert "1 failed (not shown)" in fig.get_suptitle()
    assert sum(len(ln.get_xdata()) for ln in _data_lines(fig.axes[0])) == 7


def test_a_categorical_key_gets_its_values_as_ticks():
    rows = _rows(rates=("rise_10_90", "step"), responses=(0.01,), controllers=("direct",))
    fig = sweep_fig.sweep_figure(rows, KEYS, "s")
    ticks = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert ticks == ["rise_10_90", "step"]
    assert fig.legends == []  # one line: nothing to tell apart


def test_units_come_from_the_schema():
    assert sweep_fig.key_unit("wall.stiffness_N_per_m") == "N/m"
    assert sweep_fig.key_unit("controller.K") == "W·J"  # an explicit unit, not a suffix
    assert sweep_fig.key_unit("seed") == ""
    assert sweep_fig.axis_label("seed") == "seed"


_PYPLOT = re.compile(
    r"matplotlib\.use\(|import matplotlib\.pyplot|from matplotlib import pyplot"
    r"|\bpyplot\."
)


def _pyplot_uses(root: pathlib.Path) -> list[str]:
    offenders = []
    for path in root.rglob("*.py"):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if _PYPLOT.search(line.split("#", 1)[0]):
                offenders.append(f"{path.relative_to(root)}:{n}: {line.strip()}")
    return offenders


def test_the_library_never_uses_pyplot_or_switches_the_backend():
    assert _pyplot_uses(PACKAGE) == []


def test_the_pyplot_check_finds_a_backend_switch_and_a_pyplot_import(tmp_path):
    (tmp_path / "a.py").write_text('import matplotlib\nmatplotlib.use("Agg")\n')
    (tmp_path / "b.py").write_text("import matplotlib.pyplot as plt  \n# pyplot.figure() in a comment\n")
    (tmp_path / "c.py").write_text("from matplotlib.figure import Figure\n")
    assert sorted(_pyplot_uses(tmp_path)) == [
        'a.py:2: matplotlib.use("Agg")',
        "b.py:1: import matplotlib.pyplot as plt",
    ]
