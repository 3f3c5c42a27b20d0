"""Rerun traces of a device other than the arm (the five-bar, m brakes): every brake's torque,
shaft speed and stick state, the linkage, the handle's force arrows and the 2m reference forces
R_i± = ±J⁻ᵀ c_iᵀ at the FME rate. `passive_haptic.output.trace` hands non-arm runs here; the
entities are the arm's (`device/brake{i}/…`, `world/…`) with i running to m.
"""

from __future__ import annotations

import types
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from passive_haptic.device import five_bar, kinematics
from passive_haptic.output import trace
from passive_haptic.output.trace import _column, _sim_time, _strips

if TYPE_CHECKING:
    from passive_haptic.scenario import Scenario
    from passive_haptic.sim.recording import Recording

BRAKE_COLORS = ((30, 30, 200), (200, 40, 30), (20, 140, 60), (200, 150, 0), (140, 40, 160), (0, 150, 170))


def _brake_scalars(n_brakes: int) -> dict:
    out: dict[str, tuple] = {}
    for i in range(n_brakes):
        c = BRAKE_COLORS[i % len(BRAKE_COLORS)]
        light = tuple(min(255, v + 90) for v in c)
        out[f"device/brake{i + 1}/torque_N_m"] = (
            ("brake_command_N_m", i, light, f"commanded τ{i + 1} [N·m]"),
            ("brake_torque_N_m", i, c, f"actual τ{i + 1} [N·m]"),
        )
        out[f"device/brake{i + 1}/shaft_speed_rad_per_s"] = (
            ("shaft_rate_rad_per_s", i, c, f"ωB{i + 1} [rad/s]"),
            ("shaft_rate_est_rad_per_s", i, light, f"ωB{i + 1} est. [rad/s]"),
        )
    return out


def scalar_series(rec: Recording, scenario: Scenario, first: int = 0, end: int | None = None) -> dict:
    """As `trace.scalar_series`, with every brake of the recording."""
    m = rec.n_brakes
    out = {}
    brake_entities = _brake_scalars(m)
    for entity, series in {
        **{k: v for k, v in trace.SCALARS.items() if not k.startswith("device/brake")},
        **brake_entities,
    }.items():
        if entity == "device/brake_energy_J" or len(series) == 1:
            signal, col = series[0][:2]
            values = rec[signal][first:end]
            out[entity] = values if col is None else values[:, col]
        else:
            out[entity] = np.column_stack(
                [rec[s[0]][first:end] if s[1] is None else rec[s[0]][first:end, s[1]] for s in series]
            )
    stuck = trace.stuck_mask(rec, scenario.device.stick_threshold_rad_per_s, first, end)
    for i in range(m):
        out[f"device/brake{i + 1}/stuck"] = stuck[:, i].astype(float)
    out["controller/approx_angle_deg"] = trace.approx_angle_deg(rec, first, end)
    return out


class TraceWriterM(trace.TraceWriter):
    """`trace.TraceWriter` for any device `passive_haptic.device.kinematics` knows."""

    def __init__(self, scenario: Scenario, controller: str, model, **kwargs):
        self.kin = kinematics.for_model(model)
        self.five_bar = (
            five_bar.FiveBarGeometry.from_model(model) if self.kin.kind == kinematics.FIVE_BAR else None
        )
        self.n_brakes = self.kin.n_brakes
        dev = scenario.device
        # What the base class reads of the arm's geometry: base, reach (view bounds, wall), C.
        shim: Any = types.SimpleNamespace(
            base_m=dev.base_m, link1_m=dev.link1_length_m, link2_m=dev.link2_length_m, coupling=np.eye(2)
        )
        super().__init__(scenario, controller, shim, **kwargs)

    def _send_layout(self) -> None:
        super()._send_layout()
        g, m = self.geometry, self.n_brakes
        reach = g.link1_m + g.link2_m
        bx, by = g.base_m
        world = rrb.Spatial2DView(
            name="device and wall (y up)",
            origin="/",
            contents=["world/**"],
            visual_bounds=rrb.VisualBounds2D(
                x_range=[bx - 0.7 * reach, bx + 0.7 * reach],
                y_range=[-(by + 1.1 * reach), -(by - 0.1 * reach)],
            ),
        )
        brakes = [f"device/brake{i + 1}/torque_N_m" for i in range(m)]
        speeds = [f"device/brake{i + 1}/shaft_speed_rad_per_s" for i in range(m)]
        series = rrb.Vertical(
            rrb.TimeSeriesView(name="handle position [m]", origin="handle/position_m"),
            rrb.TimeSeriesView(name="penetration δ [m]", origin="wall/penetration_m"),
            rrb.TimeSeriesView(name="passivity W [J]", origin="controller/passivity_J"),
            rrb.TimeSeriesView(name="α", origin="controller/alpha"),
            rrb.TimeSeriesView(name="approximation angle γ [deg]", origin="controller/approx_angle_deg"),
            rrb.TimeSeriesView(name=f"brake speeds (all {m}) [rad/s]", origin="device", contents=speeds),
            rrb.TimeSeriesView(name=f"brake torques (all {m}) [N·m]", origin="device", contents=brakes),
            name=f"{m} brakes",
        )
        self.stream.send_blueprint(
            rrb.Blueprint(rrb.Horizontal(world, series, column_shares=[2, 3]), collapse_panels=True)
        )

    def scalar_series(self, rec, first: int, end: int) -> dict:
        return scalar_series(rec, self.scenario, first, end)

    def _linkage(self, q: np.ndarray, handle: np.ndarray) -> np.ndarray:
        """(n, k, 2) polyline points of the linkage for each frame."""
        if self.five_bar is None:  # the arm through the generic runner
            g = self.geometry
            base = np.broadcast_to(np.asarray(g.base_m, float), (len(q), 2))
            elbow = base + g.link1_m * np.column_stack([np.cos(q[:, 0]), np.sin(q[:, 0])])
            return np.stack([base, elbow, handle], axis=1)
        geo = self.five_bar
        out = np.empty((len(q), 5, 2))
        for k in range(len(q)):
            e = geo.elbows(q[k])
            out[k] = (geo.base_m[0], e[0], handle[k], e[1], geo.base_m[1])
        return out

    def _send_arm(self, rec, first: int, end: int) -> None:
        rows = self._frames(first, end, self.spatial_every)
        n = len(rows)
        if n == 0:
            return
        time_col = [_sim_time(rec["t_s"][rows])]
        handle = rec["handle_pos_m"][rows]
        points = self._linkage(rec["q_rad"][rows], handle)
        k = points.shape[1]
        comps = rr.components
        handle_batch = comps.Position2DBatch(handle)
        rr.send_columns(
            "world/arm",
            indexes=time_col,
            columns=[
                _column(rr.LineStrips2D.descriptor_strips(), _strips(points), 1, n),
                _column(
                    rr.Points2D.descriptor_positions(), comps.Position2DBatch(points.reshape(-1, 2)), k, n
                ),
            ],
            recording=self.stream,
        )
        rr.send_columns(
            "world/handle",
            indexes=time_col,
            columns=[_column(rr.Points2D.descriptor_positions(), handle_batch, 1, n)],
            recording=self.stream,
        )
        vectors, origins = rr.Arrows2D.descriptor_vectors(), rr.Arrows2D.descriptor_origins()
        for entity, (signal, _) in trace.FORCE_ARROWS.items():
            arrows = comps.Vector2DBatch(trace._arrow_vectors(rec[signal][rows]))
            rr.send_columns(
                entity,
                indexes=time_col,
                columns=[_column(vectors, arrows, 1, n), _column(origins, handle_batch, 1, n)],
                recording=self.stream,
            )

    def _send_fme(self, rec, first: int, end: int) -> None:
        rows = self._frames(first, end, self.fme_every)
        n = len(rows)
        if n == 0:
            return
        m, C = self.n_brakes, self.kin.coupling
        tau_max = self.scenario.device.brake_max_torque_N_m
        q, handle = rec["q_rad"][rows], rec["handle_pos_m"][rows]
        refs = np.empty((n, 2 * m, 2))
        for k in range(n):
            _, _, j11, j12, j21, j22 = self.kin.forward_jacobian(*q[k])
            R = np.linalg.solve(np.array([[j11, j21], [j12, j22]]), C.T).T * tau_max  # (m, 2)
            refs[k, 0::2], refs[k, 1::2] = R, -R
        if self._fme_scale is None:
            self._fme_scale = trace.FME_EXTENT_M / np.linalg.norm(refs[0], axis=1).max()
        refs *= self._fme_scale
        rr.send_columns(
            "world/handle/fme/reference",
            indexes=[_sim_time(rec["t_s"][rows])],
            columns=[
                _column(
                    rr.Arrows2D.descriptor_vectors(),
                    rr.components.Vector2DBatch(refs.reshape(-1, 2)),
                    2 * m,
                    n,
                ),
                _column(
                    rr.Arrows2D.descriptor_origins(),
                    rr.components.Position2DBatch(np.repeat(handle, 2 * m, axis=0)),
                    2 * m,
                    n,
                ),
            ],
            recording=self.stream,
        )
        labels = [f"R{i + 1}{s}" for i in range(m) for s in ("+", "-")]
        colors = [BRAKE_COLORS[i % len(BRAKE_COLORS)] for i in range(m) for _ in range(2)]
        if first == 0:
            self.stream.log(
                "world/handle/fme/reference",
                rr.Arrows2D.from_fields(labels=labels, colors=colors),
                static=True,
            )
