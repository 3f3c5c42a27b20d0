"""The paper's Fig. 2 (a set of passive FMEs) and Fig. 3 (force approximation), from `fme`.

Fig. 2: (a) the brake-torque plane (joint torques when C = I) split into the four quadrants a
brake pair can produce, ‖τ‖ ≤ 1 N·m; (b) their images in task space, F = G⁻ᵀ τ: the four passive
FMEs, delimited by the reference forces R1±, R2± (the handle force of brake i alone at ±1 N·m);
(c) the arm pose.

Fig. 3 (with a handle velocity): the passive constraint allows one sign per brake (opposite to its
shaft rate), so one passive FME is available; three sample desired forces are placed like the
paper's Fd1, Fd2, Fd3 relative to it and labelled with the region `force_approximation.approximate_two` computes
(with Fc for region II). A brake whose shaft rate is exactly zero is in stick mode; the figure
then takes the hand force as −Fd (the operator pushes against the displayed force).

Quadrant numbering (sign of τ1, sign of τ2): 1 = (−, −) and 2 = (+, −), as the paper's text
states; 3 = (+, +) and 4 = (−, +) continue counter-clockwise (our choice; the text names only 1, 2).

Couplings: `identity` is the paper's case (brakes on the joints, G = J, l1 = l2 = PAPER_LINK_M,
base at the origin); `tendon` is the device's own (l1, l2, base and C read from the default MJCF
model, G = J C⁻¹).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from passive_haptic.control.force_approximation import QUADRANT_SIGNS
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from passive_haptic.control import force_approximation
from passive_haptic.device import arm_2r
from passive_haptic.output.figures import labels as arrow_labels

PAPER_LINK_M = 0.2  # l1 = l2 = l in Figs. 2-3; the shapes do not depend on l, the force scale does
QUADRANT_COLORS = ("#4285f4", "#34a853", "#fbbc05", "#ea4335")
ARC_POINTS = 48
STICK_THRESHOLD_RAD_PER_S = 0.0  # the figure: any non-zero shaft rate is slip
COUPLINGS = ("identity", "tendon")


@dataclasses.dataclass(frozen=True)
class FmeCase:
    """A pose and device for the figures.

    Attributes:
      q_rad: joint angles (θ1, θ2).
      link1_m, link2_m, base_m: the arm.
      coupling: C (θB = C q); `name` "identity" or "tendon".
    """

    name: str
    q_rad: np.ndarray
    link1_m: float
    link2_m: float
    base_m: tuple[float, float]
    coupling: np.ndarray

    @property
    def G(self) -> np.ndarray:
        return force_approximation.force_map(self.q_rad, self.link1_m, self.link2_m, self.coupling)

    @property
    def torque_name(self) -> str:
        return "joint torque τ" if self.name == "identity" else "brake torque τB"


@dataclasses.dataclass(frozen=True)
class Sample:
    """A sample desired force and what the passive constraint makes of it."""

    label: str
    desired_N: np.ndarray
    region: int
    control_N: np.ndarray

    @property
    def region_name(self) -> str:
        return {
            force_approximation.REGION_I: "region I",
            force_approximation.REGION_II: "region II",
            force_approximation.REGION_ACTIVE: "active",
            force_approximation.REGION_NONE: "none",
        }[self.region]


def make_case(theta1_deg: float, theta2_deg: float, coupling: str = "identity") -> FmeCase:
    """The paper's case (`identity`) or the device's (`tendon`, geometry from the default model)."""
    q = np.radians([theta1_deg, theta2_deg])
    if coupling == "identity":
        return FmeCase("identity", q, PAPER_LINK_M, PAPER_LINK_M, (0.0, 0.0), np.eye(2))
    if coupling == "tendon":
        geometry = default_geometry()
        return FmeCase("tendon", q, geometry.link1_m, geometry.link2_m, geometry.base_m, geometry.coupling)
    raise ValueError(f"coupling must be one of {', '.join(COUPLINGS)}, got '{coupling}'")


def default_geometry():
    """DeviceGeometry of the default MJCF model (no scenario overrides)."""
    import mujoco

    from passive_haptic.config import schema
    from passive_haptic.device.model import DeviceGeometry
    from passive_haptic import resources

    default_model = next(k.default for k in schema.DEVICE if k.name == "model")
    model = mujoco.MjModel.from_xml_path(str(resources.models_dir() / default_model))
    return DeviceGeometry.from_model(model)


def shaft_rates(case: FmeCase, velocity_m_per_s) -> np.ndarray:
    """θ̇B = G⁻¹ v for a handle velocity."""
    return np.linalg.solve(case.G, np.asarray(velocity_m_per_s, float))


def available_quadrant(rates: np.ndarray) -> int:
    """Index into QUADRANT_SIGNS of the passive FME the shaft rates allow (slip: τ_i θ̇_i < 0)."""
    signs = tuple(-1.0 if r > 0 else 1.0 for r in rates)
    return QUADRANT_SIGNS.index(signs)


def sample_forces(case: FmeCase, velocity_m_per_s) -> list[Sample]:
    """Fd1 inside the available passive FME, Fd2 needing the forbidden sign of brake 1 (mostly
    brake 2), Fd3 opposite to Fd1; each classified by `force_approximation.approximate_two`."""
    G = case.G
    rates = shaft_rates(case, velocity_m_per_s)
    s1, s2 = QUADRANT_SIGNS[available_quadrant(rates)]
    Ginv_T = np.linalg.inv(G).T
    r1, r2 = s1 * Ginv_T[:, 0], s2 * Ginv_T[:, 1]  # the available R1, R2
    candidates = {"Fd1": 0.6 * r1 + 0.3 * r2, "Fd2": 0.5 * r2 - 0.2 * r1, "Fd3": -(0.6 * r1 + 0.3 * r2)}
    out = []
    for label, Fd in candidates.items():
        region, Fc, _ = force_approximation.approximate_two(Fd, G, rates, -Fd, STICK_THRESHOLD_RAD_PER_S)
        out.append(Sample(label, Fd, region, Fc))
    return out


def quadrant_polygon(Ginv_T: np.ndarray, signs, tau_max: float = 1.0) -> np.ndarray:
    """Outline (m, 2) of one passive FME: origin, arc of ‖τ‖ = tau_max in the quadrant, origin."""
    phi = np.linspace(0.0, math.pi / 2, ARC_POINTS)
    tau = tau_max * np.column_stack([signs[0] * np.cos(phi), signs[1] * np.sin(phi)])
    return np.vstack([[0.0, 0.0], tau @ Ginv_T.T, [0.0, 0.0]])


def figure(case: FmeCase, velocity_m_per_s=None):
    """Fig. 2 (and Fig. 3 with a velocity). Returns (Figure, samples: list[Sample] or [])."""
    G = case.G
    Ginv_T = np.linalg.inv(G).T
    refs = force_approximation.reference_forces_two(G)
    fig = Figure(figsize=(15.5, 5.2))
    ax_t, ax_f, ax_arm = fig.subplots(1, 3, gridspec_kw={"width_ratios": [1, 1.6, 0.9]})
    available = samples = None
    if velocity_m_per_s is not None:
        rates = shaft_rates(case, velocity_m_per_s)
        available = available_quadrant(rates)
        samples = sample_forces(case, velocity_m_per_s)
    _torque_panel(ax_t, case, available, rates if available is not None else None)
    pending, fixed = _force_panel(ax_f, case, Ginv_T, refs, available, samples)
    _arm_panel(ax_arm, case, velocity_m_per_s)
    deg = np.degrees(case.q_rad)
    what = "Fig. 3: force approximation" if samples else "Fig. 2: a set of passive FMEs"
    fig.suptitle(
        f"{what} — θ1 = {deg[0]:g}°, θ2 = {deg[1]:g}°, {case.name} coupling "
        f"(l1 = {case.link1_m:g} m, l2 = {case.link2_m:g} m)"
    )
    fig.tight_layout()
    arrow_labels.place(ax_f, pending, obstacles=fixed)  # R1±, R2±, Fd, Fc clear of each other
    return fig, samples or []


def _torque_panel(ax, case, available, rates):
    sym = "τ" if case.name == "identity" else "τB"
    for i, signs in enumerate(QUADRANT_SIGNS):
        phi = np.linspace(0.0, math.pi / 2, ARC_POINTS)
        pts = np.vstack([[0, 0], np.column_stack([signs[0] * np.cos(phi), signs[1] * np.sin(phi)]), [0, 0]])
        faded = available is not None and i != available
        ax.add_patch(
            Polygon(
                pts,
                closed=True,
                facecolor=QUADRANT_COLORS[i],
                alpha=0.15 if faded else 0.45,
                edgecolor="k",
                lw=0.6,
            )
        )
        c = 0.55 * np.array(signs) / math.sqrt(2)
        ax.text(
            c[0],
            c[1],
            f"{i + 1}\n{sym}1 {'>' if signs[0] > 0 else '<'} 0\n{sym}2 {'>' if signs[1] > 0 else '<'} 0",
            ha="center",
            va="center",
            fontsize=8,
        )
    if rates is not None:
        ax.set_title(
            f"(a) {case.torque_name} space; shaft rates "
            f"({rates[0]:+.3g}, {rates[1]:+.3g}) rad/s:\nonly quadrant {available + 1} "
            "satisfies the passive constraint",
            fontsize=9,
        )
    else:
        ax.set_title(f"(a) {case.torque_name} space, ‖{sym}‖ ≤ 1 N·m", fontsize=9)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlim(-1.2, 1.2)
    ax.set_ylim(-1.2, 1.2)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{sym}1 [N·m]")
    ax.set_ylabel(f"{sym}2 [N·m]")


def _force_panel(ax, case, Ginv_T, refs, available, samples):
    """Draws panel (b); returns (arrow labels to place once the layout is final, the fixed
    texts they must not cover)."""
    extent = 0.0
    pending = []  # arrow_labels.ArrowLabel
    fixed = []
    for i, signs in enumerate(QUADRANT_SIGNS):
        poly = quadrant_polygon(Ginv_T, signs)
        extent = max(extent, np.abs(poly).max())
        faded = available is not None and i != available
        ax.add_patch(
            Polygon(
                poly,
                closed=True,
                facecolor=QUADRANT_COLORS[i],
                alpha=0.12 if faded else 0.4,
                edgecolor="k",
                lw=1.8 if (available == i) else 0.6,
                label=f"passive FME {i + 1}" + (" (available)" if available == i else ""),
            )
        )
        tag = Ginv_T @ (0.85 * np.array(signs) / math.sqrt(2))  # mid-arc, inside the outline
        fixed.append(
            ax.text(
                tag[0],
                tag[1],
                str(i + 1),
                ha="center",
                va="center",
                fontsize=11,
                fontweight="bold",
                color="0.3",
            )
        )
    origin = np.zeros(2)
    for name, r in refs.items():
        ax.annotate("", xy=r, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color="k", lw=1.2))
        pending.append(
            arrow_labels.ArrowLabel(name, np.asarray(r, float), origin, dict(fontsize=10, fontweight="bold"))
        )
    if samples:
        extent = max([extent] + [np.abs(x).max() for smp in samples for x in (smp.desired_N, smp.control_N)])
        colors = ("tab:green", "tab:orange", "tab:red")
        for smp, color in zip(samples, colors):
            pending += _sample_arrows(ax, smp, color)
        lines = []
        for smp in samples:
            line = f"{smp.label} → {smp.region_name}"
            if smp.region == force_approximation.REGION_II:
                gamma = force_approximation.approximation_angle_deg(smp.desired_N, smp.control_N)
                line += f" (Fc{smp.label[2:]}: force approximation, γ = {gamma:.0f}°)"
            lines.append(line)
        for k, (line, color) in enumerate(zip(lines, colors)):
            fixed.append(
                ax.text(
                    0.02,
                    0.03 + 0.055 * (len(lines) - 1 - k),
                    line,
                    transform=ax.transAxes,
                    color=color,
                    fontsize=8,
                    fontweight="bold",
                    va="bottom",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8),
                )
            )
    lim = 1.25 * extent
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal", adjustable="datalim")  # fill the panel's width, keep 1:1
    ax.axhline(0, color="k", lw=0.4)
    ax.axvline(0, color="k", lw=0.4)
    ax.set_xlabel("handle force Fx [N]")
    ax.set_ylabel("handle force Fy [N]")
    ax.set_title(
        "(b) passive FMEs in task space, F = G⁻ᵀ τ, ‖τ‖ ≤ 1 N·m"
        + (
            "\nsample desired forces, labelled with force_approximation.approximate_two's region"
            if samples
            else ""
        ),
        fontsize=9,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
    return pending, fixed


def _sample_arrows(ax, smp, color) -> list[arrow_labels.ArrowLabel]:
    """Draws a sample Fd (and its Fc in region II); returns their tip labels to place."""
    fd, fc = smp.desired_N, smp.control_N
    origin = np.zeros(2)
    out = [
        arrow_labels.ArrowLabel(
            smp.label, np.asarray(fd, float), origin, dict(color=color, fontsize=9, fontweight="bold")
        )
    ]
    if smp.region == force_approximation.REGION_II:
        ax.annotate("", xy=fc, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=color, lw=1.2, ls="--"))
        out.append(
            arrow_labels.ArrowLabel(
                f"Fc{smp.label[2:]}", np.asarray(fc, float), origin, dict(color=color, fontsize=8)
            )
        )
    ax.annotate("", xy=fd, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=color, lw=2.0))
    return out


def _arm_panel(ax, case, velocity):
    bx, by = case.base_m
    q1, q2 = case.q_rad
    elbow = (bx + case.link1_m * math.cos(q1), by + case.link1_m * math.sin(q1))
    hand = arm_2r.forward(case.q_rad, case.base_m, case.link1_m, case.link2_m)
    ax.plot([bx, elbow[0], hand[0]], [by, elbow[1], hand[1]], "-o", color="0.35", lw=3, ms=6)
    ax.plot(*hand, "o", color="tab:orange", ms=9, label="handle P")
    reach = case.link1_m + case.link2_m
    if velocity is not None:
        v = np.asarray(velocity, float)
        vn = v / (np.linalg.norm(v) or 1.0) * 0.3 * reach
        ax.annotate(
            "", xy=hand + vn, xytext=hand, arrowprops=dict(arrowstyle="-|>", color="tab:purple", lw=2)
        )
        ax.text(
            *(hand + vn * 1.15), f"v = ({v[0]:g}, {v[1]:g}) m/s", color="tab:purple", fontsize=8, ha="center"
        )
    ax.set_xlim(bx - 0.6 * reach, bx + 1.1 * reach)
    ax.set_ylim(by - 0.3 * reach, by + 1.2 * reach)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(
        f"(c) pose: θ1 = {math.degrees(q1):g}°, θ2 = {math.degrees(q2):g}° (θ2 relative to link 1)",
        fontsize=9,
    )
    ax.legend(loc="upper left", fontsize=7)
