"""The reproduction's two phases and shared rules: each claim module measures (data) and renders
(text) apart, claim 9's settling reads `masks.settled`, and the report's own FME figure places
its labels clear of each other and of the legend."""

from __future__ import annotations

import ast
import inspect
import math
import os
from types import SimpleNamespace

os.environ.setdefault("MUJOCO_GL", "disabled")

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from passive_haptic.analysis import masks
from passive_haptic.output.figures import labels
from passive_haptic_lab.reproduction import claims, figures, measures, series


@pytest.mark.parametrize("module", claims.MODULES, ids=lambda m: m.__name__.rsplit(".", 1)[-1])
def test_each_claim_renders_from_data_without_the_run_cache(module):
    render = getattr(module, "render", None)
    assert callable(render), f"{module.__name__} has no render()"
    tree = ast.parse(inspect.getsource(render))
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {"ctx", "Context"}, "render() must not start runs"
    params = [p.arg for p in tree.body[0].args.args]
    assert "ctx" not in params
    # measure() ends by handing its data to render().
    last = ast.parse(inspect.getsource(module.measure)).body[0].body[-1]
    assert isinstance(last, ast.Return) and isinstance(last.value, ast.Call)
    assert getattr(last.value.func, "id", None) == "render"


def _run(t_s, penetration_m, W_J):
    """A stand-in RunResult with the columns `passivity_trend` reads."""
    n = len(t_s)
    rec = {
        "t_s": np.asarray(t_s, float),
        "penetration_m": np.asarray(penetration_m, float),
        "passivity_J": np.asarray(W_J, float),
        "handle_vel_m_per_s": np.zeros((n, 2)),
    }
    return SimpleNamespace(recording=rec, scenario=SimpleNamespace(wall=SimpleNamespace(normal=(0.0, -1.0))))


def test_passivity_trend_leaves_out_the_tick_exactly_at_the_settling_time():
    assert masks.SETTLE_S == 0.3  # the times below put one tick exactly on t_first + 0.3 s
    t = [0.0, 0.15, 0.3, 0.45, 0.6]
    W = [0.0, 1.0, 2.0, 3.0, 5.0]
    trend = measures.passivity_trend(_run(t, [1e-3] * 5, W))
    # settled = t > 0 + 0.3: the ticks at 0.45 and 0.6 s (not the one at 0.3 s)
    assert trend == {"settled_J": 3.0, "final_J": 5.0, "growth_J": 2.0, "spread_J": 2.0}


def test_passivity_trend_falls_back_to_the_first_contact_when_nothing_settles():
    t = [0.0, 0.15, 0.3, 0.45, 0.6]
    trend = measures.passivity_trend(_run(t, [0, 0, 0, 1e-3, 1e-3], [0.0, 1.0, 2.0, 4.0, 7.0]))
    assert trend == {"settled_J": 4.0, "final_J": 7.0, "growth_J": 3.0, "spread_J": 3.0}
    never = measures.passivity_trend(_run(t, [0.0] * 5, [0.0, 1.0, 2.0, 4.0, 7.0]))
    assert never["final_J"] == 7.0 and math.isnan(never["growth_J"])


@pytest.mark.slow
def test_report_fme_figure_labels_clear_of_each_other_and_of_the_legend():
    fig = figures._fig3(series._fig3(None))
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    placed = [t for t in ax.texts if t.get_gid() == labels.GID]
    assert sorted(t.get_text() for t in placed) == ["R1+", "R1-", "R2+", "R2-", "v"]
    boxes = [t.get_window_extent(renderer) for t in placed]
    legend = ax.get_legend().get_window_extent(renderer)
    frame = ax.get_window_extent(renderer)
    for i, box in enumerate(boxes):
        assert not box.overlaps(legend), placed[i].get_text()
        assert frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1)
        for other in boxes[i + 1 :]:
            assert not box.overlaps(other)
