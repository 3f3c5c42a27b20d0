"""The FME figure's arrow labels (R1±, R2±, Fd1-3, Fc2) never overlap each other or the fixed
texts, stay inside the panel, and sit next to their own arrow; the placer itself avoids a box."""

import os

os.environ.setdefault("MUJOCO_GL", "disabled")

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from passive_haptic.output.figures import paper_force_ellipses as fme_plot
from passive_haptic.output.figures import labels

CASES = [
    (45, 90, "identity", None),
    (45, 90, "identity", (0.05, 0.02)),
    (45, 90, "identity", (0.0, -0.05)),
    (30, 60, "tendon", (-0.05, 0.03)),
    (60, 40, "identity", (0.03, 0.03)),
    (20, 120, "tendon", (0.02, -0.04)),
]


def _boxes(fig, texts):
    renderer = fig.canvas.get_renderer()
    return [t.get_window_extent(renderer) for t in texts]


@pytest.mark.slow
@pytest.mark.parametrize("theta1,theta2,coupling,velocity", CASES)
def test_fme_labels_do_not_overlap(theta1, theta2, coupling, velocity):
    fig, samples = fme_plot.figure(fme_plot.make_case(theta1, theta2, coupling), velocity)
    ax = fig.axes[1]
    FigureCanvasAgg(fig).draw()
    placed = [t for t in ax.texts if t.get_gid() == labels.GID]
    names = {t.get_text() for t in placed}
    assert {"R1+", "R1-", "R2+", "R2-"} <= names
    assert {s.label for s in samples} <= names
    fixed = [t for t in ax.texts if t.get_gid() != labels.GID and t.get_text()]
    boxes, fixed_boxes = _boxes(fig, placed), _boxes(fig, fixed)
    frame = ax.get_window_extent(fig.canvas.get_renderer())
    for i, (t, b) in enumerate(zip(placed, boxes)):
        assert frame.contains(b.x0, b.y0) and frame.contains(b.x1, b.y1), t.get_text()
        for other, ob in zip(placed[i + 1 :], boxes[i + 1 :]):
            assert not b.overlaps(ob), (t.get_text(), other.get_text())
        for other, ob in zip(fixed, fixed_boxes):
            assert not b.overlaps(ob), (t.get_text(), other.get_text())


@pytest.mark.slow
def test_each_label_is_nearer_its_own_arrow_tip_than_any_other_tip():
    case = fme_plot.make_case(45, 90, "identity")
    fig, samples = fme_plot.figure(case, (0.05, 0.02))
    ax = fig.axes[1]
    FigureCanvasAgg(fig).draw()
    from passive_haptic.control import force_approximation

    tips = dict(force_approximation.reference_forces_two(case.G))
    for s in samples:
        tips[s.label] = s.desired_N
        if s.region == force_approximation.REGION_II:
            tips["Fc" + s.label[2:]] = s.control_N
    to_px = ax.transData.transform
    for t in (t for t in ax.texts if t.get_gid() == labels.GID):
        centre = to_px(np.asarray(t.get_position()))
        dist = {k: np.linalg.norm(centre - to_px(np.asarray(v, float))) for k, v in tips.items()}
        assert min(dist, key=dist.get) == t.get_text()


def test_the_placer_moves_a_label_off_an_obstacle():
    fig = Figure(figsize=(4, 4))
    ax = fig.subplots()
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.annotate("", xy=(0.5, 0.0), xytext=(0, 0), arrowprops=dict(arrowstyle="->"))
    # A fixed text just beyond the tip, where the first candidate would go.
    blocker = ax.text(0.62, 0.0, "XXXX", ha="center", va="center")
    [label] = labels.place(
        ax, [labels.ArrowLabel("F", np.array([0.5, 0.0]), np.zeros(2))], obstacles=[blocker]
    )
    renderer = fig.canvas.get_renderer()
    assert not label.get_window_extent(renderer).overlaps(blocker.get_window_extent(renderer))
    # Without the blocker the label goes beyond the tip (the first candidate).
    blocker.remove()
    [free] = labels.place(ax, [labels.ArrowLabel("G", np.array([0.5, 0.0]), np.zeros(2))])
    x, y = free.get_position()
    assert x > 0.5 and abs(y) < 1e-9
