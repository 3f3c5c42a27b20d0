"""The compare figure with all eight laws: no path clipped (the path row to scale, limits from
every run's whole path), and no text under 9 pt at the saved size."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import same_color
from matplotlib.text import Text

from passive_haptic.cli import overrides
from passive_haptic.control.controllers import BUILTIN
from passive_haptic.output.figures import compare as plots
from passive_haptic.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # eight runs and an 8 × 8 figure drawn: ~15 s


@pytest.fixture(scope="module")
def eight_runs():
    """Every built-in law on P-TER's four-brake five-bar (the scenario whose `sdof` path the
    figure used to clip)."""
    scenario = overrides.load("five_bar_pter_plain_wall", ["duration_s=1.0"])
    return {name: run_scenario(scenario, controller=name) for name in BUILTIN}


@pytest.fixture(scope="module")
def eight_drawn(eight_runs):
    return _drawn(eight_runs)


def _drawn(results):
    fig = plots.compare_figure(results, title="a title long enough to wrap " * 6)
    FigureCanvasAgg(fig).draw()
    return fig, fig.axes[: len(results)]  # the first row: one path panel per controller


def _path_lines(ax):
    return [line for line in ax.get_lines() if same_color(line.get_color(), plots.COLORS["path"])]


def _inside(ax, xy) -> bool:
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return bool(np.all((xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)))


def test_every_path_lies_within_its_axes_with_eight_laws(eight_runs, eight_drawn):
    assert len(eight_runs) == 8
    fig, path_axes = eight_drawn
    for ax, (name, result) in zip(path_axes, eight_runs.items()):
        (line,) = _path_lines(ax)
        xy = np.column_stack(line.get_data())
        np.testing.assert_array_equal(xy, result.recording["handle_pos_m"] * 1e3, err_msg=name)
        assert _inside(ax, xy), f"{name}: path outside {ax.get_xlim()}, {ax.get_ylim()}"
        assert ax.get_aspect() == 1.0  # to scale: equal x and y scales


def test_a_path_far_from_the_wall_widens_every_panel(eight_runs):
    """A run that leaves the wall by 10 cm is still drawn whole, and the other columns share
    its scale."""
    far = copy.deepcopy(eight_runs["none"])
    far.recording["handle_pos_m"][-200:, 1] -= 0.1
    fig, path_axes = _drawn({"direct": eight_runs["direct"], "far": far})
    lowest = 1e3 * far.recording["handle_pos_m"][:, 1].min()
    assert lowest < 1e3 * eight_runs["none"].recording["handle_pos_m"][:, 1].min() - 50.0  # it left
    for ax in path_axes:
        assert ax.get_ylim()[0] <= lowest
        for line in _path_lines(ax):
            assert _inside(ax, np.column_stack(line.get_data()))


def test_no_text_is_under_9_pt_at_the_saved_size(eight_drawn):
    fig, _ = eight_drawn
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    assert len(texts) > 100  # tick labels, titles, labels and the legend all counted
    small = sorted({(t.get_text(), t.get_fontsize()) for t in texts if t.get_fontsize() < 9.0})
    assert not small, small[:10]
    # And the figure is saved at its own size: the points are points of the PNG at its dpi.
    assert fig.get_figwidth() >= 8 * plots.COLUMN_WIDTH_IN
