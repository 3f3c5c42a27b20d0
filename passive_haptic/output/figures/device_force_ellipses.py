r"""The passive FMEs of any shipped device at a handle position, with all 2m reference forces
(`passive-haptic fme --model NAME --at X Y`).

For m brakes with coupling C (m × 2) and loop-closed handle Jacobian J at the pose, brake i
alone at a unit torque gives the handle force R_i+ = J⁻ᵀ c_iᵀ (R_i− = −R_i+;
`passive_haptic.control.force_approximation.reference_forces`). With |τ_i| ≤ 1 N·m the reachable handle
forces F = Σ τ_i R_i+ form the FME, here a zonogon (the Minkowski sum of the segments
[R_i−, R_i+]; for m = 2 the parallelogram of the box, the paper's ellipse being the 2-norm
ball instead of the box). A passive FME is the part one sign pattern s reaches: the zonogon of
the segments [0, s_i R_i+]. With a handle velocity v, the passive constraint allows each brake
only the sign against its shaft rate θ̇B = C J⁻¹ v: that pattern's passive FME is the available
set (shaded), the cone of `force_approximation` being its directions.
"""

from __future__ import annotations

import dataclasses
import itertools

import mujoco
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from passive_haptic import resources
from passive_haptic.control import force_approximation
from passive_haptic.device import kinematics
from passive_haptic.output.figures import labels as arrow_labels

MODELS = {
    name: path.relative_to(resources.models_dir()).as_posix()
    for name, path in resources.shipped_models().items()
}  # coupled_tendon_arm, five_bar, five_bar_pter
BRAKE_COLORS = ("#4285f4", "#ea4335", "#34a853", "#fbbc05", "#9c27b0", "#00acc1")


@dataclasses.dataclass(frozen=True)
class DevicePose:
    """A shipped device at a handle position.

    Attributes:
      name: the device name (`MODELS`).
      handle_m: the handle position.
      J: loop-closed handle Jacobian ∂P/∂q (2×2).
      C: coupling (m × 2).
      R: reference forces R_i+ (m × 2), N per N·m.
      bodies_m: (k, 2) body origins (for the pose sketch) and the segments between them.
    """

    name: str
    handle_m: np.ndarray
    J: np.ndarray
    C: np.ndarray
    R: np.ndarray
    segments_m: tuple


def device_pose(name: str, handle_m) -> DevicePose:
    """The device `name` with its handle at `handle_m`.

    Raises:
      ValueError: unknown device, or the position is out of its workspace.
    """
    if name not in MODELS:
        raise ValueError(f"unknown device '{name}' (known: {', '.join(MODELS)})")
    model = mujoco.MjModel.from_xml_path(str(resources.models_dir() / MODELS[name]))
    kin = kinematics.for_model(model)
    data = mujoco.MjData(model)
    data.qpos[:] = kin.qpos_at(tuple(float(v) for v in handle_m))  # ValueError: out of reach
    mujoco.mj_kinematics(model, data)
    q = data.qpos[list(kin.qpos_adr)]
    x, y, j11, j12, j21, j22 = kin.forward_jacobian(*q)
    J = np.array([[j11, j12], [j21, j22]])
    segments = []
    for b in range(1, model.nbody):
        parent = model.body_parentid[b]
        if parent > 0:
            segments.append((data.xpos[parent][:2].copy(), data.xpos[b][:2].copy()))
    site = data.site("handle").xpos[:2]
    for b in range(1, model.nbody):  # a chain's last body to the handle (closure side)
        if not any(model.body_parentid[c] == b for c in range(model.nbody)):
            segments.append((data.xpos[b][:2].copy(), site.copy()))
    return DevicePose(
        name,
        np.array([x, y]),
        J,
        kin.coupling,
        force_approximation.reference_forces(J, kin.coupling),
        tuple(segments),
    )


def shaft_rates(pose: DevicePose, velocity_m_per_s) -> np.ndarray:
    """θ̇B = C J⁻¹ v."""
    return pose.C @ np.linalg.solve(pose.J, np.asarray(velocity_m_per_s, float))


def zonogon(generators) -> np.ndarray:
    """Vertices (counter-clockwise) of Σ [0, g_i]: the hull of all subset sums."""
    g = np.atleast_2d(np.asarray(generators, float))
    points = [
        np.sum([g[i] for i in range(len(g)) if mask[i]], axis=0) if any(mask) else np.zeros(2)
        for mask in itertools.product((0, 1), repeat=len(g))
    ]
    return _hull(np.array(points))


def _cross2(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _hull(p: np.ndarray) -> np.ndarray:
    p = np.unique(np.round(p, 15), axis=0)
    if len(p) < 3:
        return p
    p = p[np.lexsort((p[:, 1], p[:, 0]))]

    def half(points):
        out = []
        for q in points:
            while len(out) >= 2 and _cross2(out[-1] - out[-2], q - out[-2]) <= 0:
                out.pop()
            out.append(q)
        return out[:-1]

    return np.array(half(p) + half(p[::-1]))


def figure(pose: DevicePose, velocity_m_per_s=None) -> Figure:
    """(a) the FME with the 2m reference forces and, with a velocity, the available passive
    FME shaded; (b) the pose."""
    fig = Figure(figsize=(10, 5.6))
    ax, ax_pose = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.4, 1]})
    R = pose.R
    m = len(R)
    full = zonogon(2.0 * R) - R.sum(axis=0)  # Σ [−R_i, R_i]
    pending: list[arrow_labels.ArrowLabel] = []  # placed once the layout is final
    ax.add_patch(Polygon(full, closed=True, fill=False, ec="0.4", lw=1.0, label="FME (|τB_i| ≤ 1 N·m)"))
    if velocity_m_per_s is not None:
        signs = -np.sign(shaft_rates(pose, velocity_m_per_s))
        if np.any(signs):
            avail = zonogon(R * signs[:, None])
            ax.add_patch(
                Polygon(
                    avail, closed=True, alpha=0.3, fc="#34a853", ec="#34a853", label="available passive FME"
                )
            )
        v = np.asarray(velocity_m_per_s, float)
        scale = 0.5 * np.abs(full).max() / np.linalg.norm(v)
        ax.annotate(
            "", xy=v * scale, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="k", lw=1.2, ls="--")
        )
        pending.append(arrow_labels.ArrowLabel("v", v * scale, np.zeros(2), {"fontsize": 9}))
    # With a velocity, the reference forces the passive constraint allows (the brake's torque
    # against its shaft's motion) are drawn bold; the others thin and pale.
    allowed = -np.sign(shaft_rates(pose, velocity_m_per_s)) if velocity_m_per_s is not None else None
    for i in range(m):
        color = BRAKE_COLORS[i % len(BRAKE_COLORS)]
        for sign, style in ((1.0, "-"), (-1.0, ":")):
            tip = sign * R[i]
            ok = allowed is None or allowed[i] == 0.0 or allowed[i] == sign
            ax.annotate(
                "",
                xy=tip,
                xytext=(0, 0),
                arrowprops=dict(
                    arrowstyle="->", color=color, lw=2.0 if ok else 0.9, ls=style, alpha=1.0 if ok else 0.45
                ),
            )
            style_text = {
                "color": color,
                "fontsize": 9,
                "fontweight": "bold" if ok and allowed is not None else "normal",
            }
            pending.append(
                arrow_labels.ArrowLabel(f"R{i + 1}{'+' if sign > 0 else '−'}", tip, np.zeros(2), style_text)
            )
    lim = 1.2 * np.abs(full).max()
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axhline(0, color="0.85", lw=0.6)
    ax.axvline(0, color="0.85", lw=0.6)
    ax.set_xlabel("Fx [N]")
    ax.set_ylabel("Fy [N]")
    ax.set_title(f"{pose.name}: passive FMEs, {m} brakes ({2 * m} reference forces)")
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="0.3", lw=1.4, ls="-", label="R_i+ (brake i torque > 0)"),
        Line2D([], [], color="0.3", lw=1.4, ls=":", label="R_i− (brake i torque < 0)"),
    ]
    if velocity_m_per_s is not None:
        handles.append(Line2D([], [], color="0.3", lw=2.4, label="bold: allowed at this velocity"))
    # Below the panel, so it never covers the FME.
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8, frameon=False
    )
    for a, b in pose.segments_m:
        ax_pose.plot([a[0], b[0]], [a[1], b[1]], color="0.3", lw=2)
    ax_pose.plot(*pose.handle_m, "o", color="#e67c13")
    ax_pose.set_aspect("equal")
    ax_pose.set_xlabel("x [m]")
    ax_pose.set_ylabel("y [m]")
    ax_pose.set_title(f"pose, handle at ({pose.handle_m[0]:.3f}, {pose.handle_m[1]:.3f}) m")
    fig.tight_layout()
    arrow_labels.place(ax, pending, obstacles=[ax.get_legend()])
    return fig
