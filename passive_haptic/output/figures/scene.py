r"""An animation of a run's 2-D scene for slides (`passive-haptic run SCENARIO --gif FILE`).

Each frame shows, in the world x-y plane (mm, equal scales): the wall (its surface, the inside
shaded, drawn from the wall's signed gap g(x) for every kind: plane, circle, polygon), the
device's links at that instant, the handle path so far (the whole path faint behind it), and
two force arrows at the handle: the desired force Fd of the virtual wall and the force the
brakes display, `displayed_force_N`. Arrows are on a log scale, as in the Rerun trace:

    length = ARROW_MM_PER_DECADE · log10(1 + |F| / 1 N)   along F,

so 1 N and 1 kN both show. The links come from the run's own MuJoCo model: the handle position
of the frame sets the joints (`kinematics.qpos_at`, the branch the run starts on), MuJoCo's
forward kinematics gives every body's origin, and the links are drawn from each body to its
parent and from each chain's end to the handle: the same for the arm and the five-bar.

Frames are taken every 1/fps of simulated time, so the GIF plays in real time (at most
`MAX_FRAMES`; a longer run plays faster, and the caption says how much). Drawn on a
`matplotlib.figure.Figure` (no pyplot) and written by matplotlib's `PillowWriter`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import mujoco
import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from passive_haptic.device import kinematics
from passive_haptic.world import walls
from passive_haptic.output.files import atomic_path

GIF_FPS = 25.0  # PillowWriter takes whole frames per second
MAX_FRAMES = 500  # 20 s of real-time playback; a longer run is sped up to fit
ARROW_MM_PER_DECADE = 20.0
FIGURE_SIZE_IN = (6.0, 5.4)
GIF_DPI = 80
WALL_GRID = 240  # samples per side of the signed-gap grid the wall is drawn from
COLORS = {
    "link": "0.2",
    "path": "tab:blue",
    "wall": "0.25",
    "inside": "0.85",
    "desired": "tab:orange",
    "displayed": "tab:green",
}


@dataclasses.dataclass(frozen=True)
class SceneFrames:
    """What the animation draws, sampled at its frames.

    Attributes:
      rows: (k,) recording rows of the frames.
      t_s: (k,) their simulated times.
      links_mm: per frame, an (s, 2, 2) array of link segments (start, end), mm.
      handle_mm: (n, 2) the whole handle path, mm.
      desired_mm, displayed_mm: (k, 2) the arrows' vectors (log scale), mm.
      speedup: simulated seconds per second of playback (1 is real time).
    """

    rows: np.ndarray
    t_s: np.ndarray
    links_mm: list[np.ndarray]
    handle_mm: np.ndarray
    desired_mm: np.ndarray
    displayed_mm: np.ndarray
    speedup: float


def frame_rows(
    t_s: np.ndarray, fps: float = GIF_FPS, max_frames: int = MAX_FRAMES
) -> tuple[np.ndarray, float]:
    """Recording rows at every 1/fps of simulated time (the last row always included), and the
    speed-up that keeps them within `max_frames`.

    Returns:
      (rows, speedup): increasing row indices; simulated seconds per second of playback.
    """
    n = len(t_s)
    if n == 0:
        return np.zeros(0, int), 1.0
    span = float(t_s[-1] - t_s[0])
    speedup = max(1.0, span * fps / max(1, max_frames - 1))
    step_s = speedup / fps
    targets = t_s[0] + step_s * np.arange(int(math.floor(span / step_s)) + 1)
    rows = np.searchsorted(t_s, targets - 1e-12)
    rows = np.unique(np.append(np.clip(rows, 0, n - 1), n - 1))
    return rows, speedup


def arrow_vectors_mm(force_N: np.ndarray) -> np.ndarray:
    """(k, 2) forces → display vectors along F, ARROW_MM_PER_DECADE·log10(1 + |F|/1 N) long."""
    force_N = np.asarray(force_N, float).reshape(-1, 2)
    mag = np.linalg.norm(force_N, axis=1)
    length = ARROW_MM_PER_DECADE * np.log10(1.0 + np.where(np.isfinite(mag), mag, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(mag[:, None] > 0.0, force_N / mag[:, None], 0.0)
    return np.nan_to_num(unit * length[:, None])


def link_segments_m(model: mujoco.MjModel, handle_m: np.ndarray) -> list[np.ndarray]:
    """Per handle position, the device's links as (s, 2, 2) segments (m): body to parent body
    (bodies on the world excluded), and each chain's end body to the handle site; links of zero
    length (a body at the handle site) left out. The count is the same for every position."""
    kin = kinematics.for_model(model)
    data = mujoco.MjData(model)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "handle")
    parents = np.asarray(model.body_parentid)
    pairs = [(int(parents[b]), b) for b in range(1, model.nbody) if parents[b] > 0]
    ends = [b for b in range(1, model.nbody) if not np.any(parents == b)]
    out = []
    for p in np.asarray(handle_m, float):
        data.qpos[:] = kin.qpos_at((float(p[0]), float(p[1])))
        mujoco.mj_kinematics(model, data)
        xy = data.xpos[:, :2]
        tip = data.site_xpos[site, :2] if site >= 0 else p
        segs = np.array([(xy[a], xy[b]) for a, b in pairs] + [(xy[b], tip) for b in ends], float)
        out.append(segs[np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) > 1e-9])  # no zero links
    return out


def scene_frames(result, fps: float = GIF_FPS, max_frames: int = MAX_FRAMES) -> SceneFrames:
    """The frames of `result` (a `RunResult`): rows, links, path and arrows."""
    rec = result.recording
    t = np.asarray(rec["t_s"], float)
    rows, speedup = frame_rows(t, fps, max_frames)
    handle = np.asarray(rec["handle_pos_m"], float)
    links = link_segments_m(result.physics.model.ptr, handle[rows])
    return SceneFrames(
        rows=rows,
        t_s=t[rows],
        links_mm=[1e3 * s for s in links],
        handle_mm=1e3 * handle,
        desired_mm=arrow_vectors_mm(rec["desired_force_N"][rows]),
        displayed_mm=arrow_vectors_mm(rec["displayed_force_N"][rows]),
        speedup=speedup,
    )


def _limits_mm(frames: SceneFrames) -> tuple[tuple[float, float], tuple[float, float]]:
    """x and y limits holding every link, the path and the arrows, with a margin."""
    points = [frames.handle_mm] + [s.reshape(-1, 2) for s in frames.links_mm]
    tips = frames.handle_mm[frames.rows]
    points += [tips + frames.desired_mm, tips + frames.displayed_mm]
    allp = np.concatenate([p for p in points if len(p)])
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(max(hi - lo)) + 5.0
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)


def scene_figure(result, frames: SceneFrames, title: str | None = None):
    """The figure and an `update(i)` that draws frame i on it.

    Returns:
      (fig, update): a `Figure` and a function of the frame index.
    """
    scenario = result.scenario
    fig = Figure(figsize=FIGURE_SIZE_IN)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    (x0, x1), (y0, y1) = _limits_mm(frames)
    # The wall from its signed gap g on a grid: g = 0 the surface, g < 0 inside.
    wall = walls.make_wall(scenario.wall)
    gx, gy = np.linspace(x0, x1, WALL_GRID), np.linspace(y0, y1, WALL_GRID)
    X, Y = np.meshgrid(gx, gy)
    gap = wall.signed_gap(np.column_stack([X.ravel(), Y.ravel()]) * 1e-3).reshape(X.shape)
    if np.any(gap < 0):
        ax.contourf(X, Y, gap, levels=[gap.min() - 1.0, 0.0], colors=[COLORS["inside"]], zorder=0)
    if gap.min() < 0 < gap.max():
        ax.contour(X, Y, gap, levels=[0.0], colors=[COLORS["wall"]], linewidths=2, zorder=1)
    ax.plot(frames.handle_mm[:, 0], frames.handle_mm[:, 1], color=COLORS["path"], lw=0.8, alpha=0.25)
    (trail,) = ax.plot([], [], color=COLORS["path"], lw=1.4)
    links = [
        ax.plot([], [], color=COLORS["link"], lw=3, solid_capstyle="round", marker="o", ms=4)[0]
        for _ in range(len(frames.links_mm[0]) if frames.links_mm else 0)
    ]
    (handle_dot,) = ax.plot([], [], "o", color="black", ms=6, zorder=5)
    arrow_kw: dict[str, Any] = dict(angles="xy", scale_units="xy", scale=1.0, width=0.006, zorder=6)
    desired = ax.quiver([0.0], [0.0], [0.0], [0.0], color=COLORS["desired"], **arrow_kw)
    displayed = ax.quiver([0.0], [0.0], [0.0], [0.0], color=COLORS["displayed"], **arrow_kw)
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=10)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [mm]", fontsize=10)
    ax.set_ylabel("y [mm]", fontsize=10)
    ax.tick_params(labelsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    handles = [
        Line2D([], [], color=COLORS["link"], lw=3, label="device links"),
        Line2D([], [], color=COLORS["path"], label="handle path"),
        Line2D([], [], color=COLORS["wall"], lw=2, label="wall surface"),
        Patch(color=COLORS["inside"], label="inside the wall"),
        Line2D([], [], color=COLORS["desired"], lw=3, label="desired force Fd (log)"),
        Line2D([], [], color=COLORS["displayed"], lw=3, label="displayed force (log)"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False, fontsize=9)
    fig.suptitle(title or f"{scenario.name}: {result.controller}", fontsize=11)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    speed = "" if frames.speedup <= 1.0 else f" (×{frames.speedup:.3g} speed)"

    def update(i: int) -> None:
        row = int(frames.rows[i])
        path = frames.handle_mm[: row + 1]
        trail.set_data(path[:, 0], path[:, 1])
        for line, (a, b) in zip(links, frames.links_mm[i]):
            line.set_data([a[0], b[0]], [a[1], b[1]])
        hx, hy = frames.handle_mm[row]
        handle_dot.set_data([hx], [hy])
        for arrow, vec in ((desired, frames.desired_mm[i]), (displayed, frames.displayed_mm[i])):
            arrow.set_offsets([[hx, hy]])
            arrow.set_UVC([vec[0]], [vec[1]])
        clock.set_text(f"t = {frames.t_s[i]:.2f} s{speed}")

    return fig, update


def write_gif(result, path, fps: float = GIF_FPS, max_frames: int = MAX_FRAMES, dpi: int = GIF_DPI) -> int:
    """Writes the scene animation of `result` as a GIF, atomically.

    Args:
      result: a `RunResult` (an interrupted run animates what ran).
      path: the .gif file.
      fps: frames per second of playback (and of simulated time, unless sped up).
      max_frames: the most frames written.
      dpi: pixels per inch of the frames (the figure is FIGURE_SIZE_IN inches).

    Returns:
      The number of frames written.

    Raises:
      ValueError: a run with no recorded tick.
    """
    if result.recording.n == 0:
        raise ValueError("the run recorded no tick; nothing to animate")
    frames = scene_frames(result, fps, max_frames)
    fig, update = scene_figure(result, frames)
    writer = PillowWriter(fps=int(round(fps)))
    with atomic_path(path) as tmp:
        with writer.saving(fig, str(tmp), dpi):
            for i in range(len(frames.rows)):
                update(i)
                writer.grab_frame()
    return len(frames.rows)


__all__ = [
    "GIF_FPS",
    "SceneFrames",
    "arrow_vectors_mm",
    "frame_rows",
    "scene_figure",
    "scene_frames",
    "write_gif",
]
