"""The layout of a run's Rerun trace: entity paths, series and styles, static chunks, column
helpers and the blueprint (see `passive_haptic.output.trace` for the entity tree and how the
data is sent). No data is sent from here.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

import numpy as np

from passive_haptic.analysis import masks
from passive_haptic.control import force_approximation
from passive_haptic.output.trace_read import TIMELINE
from passive_haptic.config import Scenario
from passive_haptic.sim.recording import Recording


class _LazyModule:
    """Imports a module on first attribute access, so importing passive_haptic.output.trace (for its
    helpers) does not cost rerun's import (about 0.3 s) until a trace is written or read."""

    def __init__(self, name: str):
        self._name, self._module = name, None

    def __getattr__(self, attr):
        if self._module is None:
            self._module = importlib.import_module(self._name)
        return getattr(self._module, attr)


if TYPE_CHECKING:  # the real modules for the type checker; at run time they load on first use
    import pyarrow as pa
    import rerun as rr
    import rerun.blueprint as rrb
else:
    rr = _LazyModule("rerun")
    rrb = _LazyModule("rerun.blueprint")
    pa = _LazyModule("pyarrow")

APPLICATION_ID = "passive_haptic"
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
SPATIAL_RATE_HZ = 50.0
FME_RATE_HZ = 10.0
ARROW_M_PER_DECADE = 0.02  # arrow length per decade of force (log scale), m
FME_EXTENT_M = 0.05  # the largest reference force at the start pose is drawn this long, m
CONNECT_TIMEOUT_S = 5.0
SPAWN_WAIT_S = 5.0  # how long a spawned viewer may take to listen

# Quadrant numbering (sign of brake 1, sign of brake 2 torque), as in passive_haptic.output.figures.paper_force_ellipses:
# 1 = (−, −) and 2 = (+, −) as the paper's text states; 3 and 4 continue counter-clockwise.
QUADRANT_SIGNS = force_approximation.QUADRANT_SIGNS
QUADRANT_COLORS = ((66, 133, 244), (52, 168, 83), (251, 188, 5), (234, 67, 53))
BRAKE_COLORS = ((30, 30, 200), (200, 40, 30), (20, 140, 60), (200, 150, 0), (140, 40, 160), (0, 150, 170))


def brake_color(i: int, light: bool = False) -> tuple[int, int, int]:
    """Brake i's colour (0-based; `light` for its commanded / estimated series)."""
    r, g, b = BRAKE_COLORS[i % len(BRAKE_COLORS)]
    return (min(255, r + 90), min(255, g + 90), min(255, b + 90)) if light else (r, g, b)


def reference_labels(n_brakes: int) -> tuple[str, ...]:
    """R1+, R1-, R2+, R2-, … for m brakes (the order of `world/handle/fme/reference`)."""
    return tuple(f"R{i + 1}{s}" for i in range(n_brakes) for s in ("+", "-"))


REFERENCE_LABELS = reference_labels(2)


# entity: ((signal, column or None, colour, series name), ...): one entity per quantity, with
# one series per component or variant, so that related series share one chunk (and one time
# column): a `send_columns` call costs about the same for 1 or 8 values per row.
def brake_scalars(n_brakes: int) -> dict:
    """The per-brake scalar entities `device/brake{i}/…` for i = 1 … m (layout of `SCALARS`)."""
    out: dict[str, tuple] = {}
    for i in range(n_brakes):
        c, light = brake_color(i), brake_color(i, light=True)
        out[f"device/brake{i + 1}/torque_N_m"] = (
            ("brake_command_N_m", i, light, f"commanded τ{i + 1} [N·m]"),
            ("brake_torque_N_m", i, c, f"actual τ{i + 1} [N·m]"),
        )
        out[f"device/brake{i + 1}/shaft_speed_rad_per_s"] = (
            ("shaft_rate_rad_per_s", i, c, f"ωB{i + 1} [rad/s]"),
            ("shaft_rate_est_rad_per_s", i, light, f"ωB{i + 1} est. [rad/s]"),
        )
    return out


def scalars(n_brakes: int) -> dict:
    """entity: ((signal, column or None, colour, series name), ...) of a device with m brakes."""
    return {**brake_scalars(n_brakes), **_DEVICE_FREE_SCALARS}


def derived(n_brakes: int) -> dict:
    """entity: ((colour, series name),) of the series `scalar_series` computes, for m brakes."""
    out = {
        f"device/brake{i + 1}/stuck": ((brake_color(i), f"brake {i + 1} stuck (1 = stuck)"),)
        for i in range(n_brakes)
    }
    out["controller/approx_angle_deg"] = (((230, 120, 0), "approximation angle γ [deg]"),)
    return out


_DEVICE_FREE_SCALARS = {
    "device/brake_energy_J": (("brake_energy_J", None, (90, 90, 90), "brake energy [J]"),),
    "controller/alpha": (("alpha", None, (20, 140, 60), "α"),),
    "controller/passivity_J": (("passivity_J", None, (120, 40, 160), "passivity W [J]"),),
    "controller/region": (("region", None, (100, 100, 100), "region (0 none, 1 I, 2 II, 3 active)"),),
    "wall/penetration_m": (("penetration_m", None, (200, 40, 30), "δ [m]"),),
    "wall/desired_force_N": (
        ("desired_force_N", 0, (230, 120, 0), "Fd x [N]"),
        ("desired_force_N", 1, (150, 80, 0), "Fd y [N]"),
    ),
    "operator/hand_force_N": (
        ("hand_force_N", 0, (0, 120, 200), "Fhx [N]"),
        ("hand_force_N", 1, (0, 60, 120), "Fhy [N]"),
    ),
    "handle/position_m": (
        ("handle_pos_m", 0, (60, 60, 60), "x [m]"),
        ("handle_pos_m", 1, (140, 140, 140), "y [m]"),
    ),
}
SCALARS = scalars(2)  # the two-brake devices' (the arm's) entities
DERIVED = derived(2)
FORCE_ARROWS = {  # entity: (signal, colour)
    "world/handle/force/desired": ("desired_force_N", (230, 120, 0)),
    "world/handle/force/control": ("control_force_N", (120, 40, 160)),
    "world/handle/force/command": ("command_force_N", (20, 140, 60)),
    "world/handle/force/hand": ("hand_force_N", (0, 120, 200)),
}


def series_names(entity: str, n_brakes: int = 2) -> tuple[str, ...]:
    """The series names of a scalar entity, in the order of its values' columns."""
    table = scalars(n_brakes)
    if entity in table:
        return tuple(s[3] for s in table[entity])
    return tuple(s[1] for s in derived(n_brakes)[entity])


_STATIC_CHUNKS: dict[int, list] = {}  # the (entity, style) pairs of `_styles(m)`, built once per m


def _styles(n_brakes: int = 2) -> list:
    """(entity, archetype) styles that do not depend on the run, for a device with m brakes."""
    styles: list[tuple[str, Any]] = [("world", rr.Transform3D(scale=[1.0, -1.0, 1.0]))]
    for entity, series in scalars(n_brakes).items():
        styles.append(
            (
                entity,
                rr.SeriesLines(
                    colors=[s[2] for s in series], names=[s[3] for s in series], widths=[1.5] * len(series)
                ),
            )
        )
    for entity, extra in derived(n_brakes).items():
        styles.append(
            (
                entity,
                rr.SeriesLines(
                    colors=[s[0] for s in extra], names=[s[1] for s in extra], widths=[1.5] * len(extra)
                ),
            )
        )
    styles.extend(
        [
            ("world/arm", rr.LineStrips2D.from_fields(colors=[(140, 150, 170)], radii=[0.006])),
            ("world/arm", rr.Points2D.from_fields(colors=[(60, 60, 60)], radii=[0.008])),
            ("world/handle", rr.Points2D.from_fields(colors=[(230, 115, 25)], radii=[0.010])),
            *(
                (
                    entity,
                    rr.Arrows2D.from_fields(
                        colors=[color], radii=[0.0015], labels=[entity.rsplit("/", 1)[1]]
                    ),
                )
                for entity, (_, color) in FORCE_ARROWS.items()
            ),
            (
                "world/handle/fme/reference",
                rr.Arrows2D.from_fields(
                    colors=[brake_color(i) for i in range(n_brakes) for _ in range(2)],
                    radii=[0.0008],
                    labels=list(reference_labels(n_brakes)),
                ),
            ),
        ]
    )
    if n_brakes == 2:  # the paper's passive FMEs (two brakes)
        styles.extend(
            [
                (
                    "world/handle/fme/quadrants",
                    rr.LineStrips2D.from_fields(
                        colors=QUADRANT_COLORS,
                        radii=[0.0006],
                        labels=[f"passive FME {i + 1}" for i in range(4)],
                    ),
                ),
                (
                    "world/handle/fme/available",
                    rr.LineStrips2D.from_fields(
                        colors=[(20, 20, 20)], radii=[0.0015], labels=["available passive FME"]
                    ),
                ),
            ]
        )
    return styles


def _static_chunk(entity: str, archetype) -> "rr.chunk.Chunk":
    """One static row of `archetype` at `entity`, as `log(..., static=True)` would send it."""
    columns = [
        rr.ComponentColumn(
            b.component_descriptor(), b, offsets=np.array([0, len(b.as_arrow_array())], np.int32)
        )
        for b in archetype.as_component_batches()
    ]
    return rr.chunk.Chunk.from_columns(entity, indexes=[], columns=columns)


def _static_chunks(n_brakes: int = 2) -> list:
    """The styles as static chunks, sent to a recording in one call. The styles are built once
    per process (per m); the chunks afresh for each recording (~10 ms), so their ids, which
    order the chunks of a file, follow the recording's own (`rerun rrd compare` of two runs in
    one process, as of two processes)."""
    if n_brakes not in _STATIC_CHUNKS:
        _STATIC_CHUNKS[n_brakes] = list(_styles(n_brakes))
    return [_static_chunk(entity, style) for entity, style in _STATIC_CHUNKS[n_brakes]]


class _Arrow:
    """A ready arrow array as a component batch (for `rr.ComponentColumn`)."""

    __slots__ = ("array",)

    def __init__(self, array):
        self.array = array

    def as_arrow_array(self):
        return self.array


_STRIP_TYPES: list = []


def _strips(strips: np.ndarray) -> _Arrow:
    """(k, m, 2) points → k line strips of m points, as one arrow array (no per-strip loop)."""
    if not _STRIP_TYPES:  # the component's arrow types, from the SDK itself
        _STRIP_TYPES.extend(
            [
                rr.components.LineStrip2DBatch([[[0.0, 0.0], [1.0, 1.0]]]).as_arrow_array().type,
                rr.components.Position2DBatch([[0.0, 0.0]]).as_arrow_array().type,
            ]
        )
    strip_type, point_type = _STRIP_TYPES
    k, m = strips.shape[:2]
    points = pa.FixedSizeListArray.from_arrays(
        pa.array(np.ascontiguousarray(strips, dtype=np.float32).reshape(-1)), type=point_type
    )
    offsets = pa.array(np.arange(0, k * m + 1, m, dtype=np.int32))
    return _Arrow(pa.ListArray.from_arrays(offsets, points, type=strip_type))


def _column(descriptor, batch, per_row: int, n: int) -> "rr.ComponentColumn":
    """A column of n rows of `per_row` instances each from a flat component batch."""
    return rr.ComponentColumn(
        descriptor, batch, offsets=np.arange(0, per_row * n + 1, per_row, dtype=np.int32)
    )


def stuck_mask(
    rec: Recording, stick_threshold_rad_per_s: float, first: int = 0, end: int | None = None
) -> np.ndarray:
    """(n, m) bool: brake i holding (`passive_haptic.analysis.masks.stuck`)."""
    return masks.stuck_of(rec, stick_threshold_rad_per_s, first, end)


def approx_angle_deg(rec: Recording, first: int = 0, end: int | None = None) -> np.ndarray:
    """(n,) angle between Fd and Fc, degrees; nan where either is zero."""
    fd, fc = rec["desired_force_N"][first:end], rec["control_force_N"][first:end]
    return force_approximation.approximation_angle_deg(fd, fc)


def scalar_series(
    rec: Recording, scenario: Scenario, first: int = 0, end: int | None = None
) -> dict[str, np.ndarray]:
    """The values each scalar entity of a trace holds for rows [first, end), every brake of the
    recording: {entity: (n,) for one series, (n, k) for k series (columns in the order of
    `series_names`)}."""
    m = rec.n_brakes
    out = {}
    for entity, series in scalars(m).items():
        if len(series) == 1:
            signal, col = series[0][:2]
            values = rec[signal][first:end]
            out[entity] = values if col is None else values[:, col]
        elif all(s[0] == series[0][0] for s in series) and [s[1] for s in series] == [0, 1]:
            out[entity] = rec[series[0][0]][first:end]  # both columns of one (n, 2) signal
        else:
            out[entity] = np.column_stack([rec[s[0]][first:end, s[1]] for s in series])
    stuck = stuck_mask(rec, scenario.device.stick_threshold_rad_per_s, first, end)
    for i in range(m):
        out[f"device/brake{i + 1}/stuck"] = stuck[:, i].astype(float)
    out["controller/approx_angle_deg"] = approx_angle_deg(rec, first, end)
    return out


def _sim_time(t_s: np.ndarray) -> rr.TimeColumn:
    ns = np.round(np.asarray(t_s) * 1e9).astype(np.int64).astype("timedelta64[ns]")
    return rr.TimeColumn(TIMELINE, duration=ns)


def _arrow_vectors(force: np.ndarray) -> np.ndarray:
    """Force (n, 2) → display vectors along F, ARROW_M_PER_DECADE·log10(1 + |F|/1 N) long."""
    mag = np.linalg.norm(force, axis=1)
    length = ARROW_M_PER_DECADE * np.log10(1.0 + mag)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(mag[:, None] > 0.0, force / mag[:, None], 0.0)
    return unit * length[:, None]


def blueprint(scenario: Scenario, n_brakes: int) -> rrb.Blueprint:
    """The default layout: the device and the wall (2-D) beside Fig. 8-like time series, every
    brake's speed and torque."""
    dev = scenario.device
    reach = dev.link1_length_m + dev.link2_length_m
    bx, by = dev.base_m
    world = rrb.Spatial2DView(
        name="device and wall (y up)",
        origin="/",
        contents=["world/**"],
        visual_bounds=rrb.VisualBounds2D(
            x_range=[bx - 0.7 * reach, bx + 1.2 * reach], y_range=[-(by + 1.1 * reach), -(by - 0.1 * reach)]
        ),
    )
    brakes = range(1, n_brakes + 1)
    series = rrb.Vertical(
        rrb.TimeSeriesView(name="handle position [m]", origin="handle/position_m"),
        rrb.TimeSeriesView(name="penetration δ [m]", origin="wall/penetration_m"),
        rrb.TimeSeriesView(name="passivity W [J]", origin="controller/passivity_J"),
        rrb.TimeSeriesView(name="α", origin="controller/alpha", axis_y=rrb.ScalarAxis(range=(0.0, 1.05))),
        rrb.TimeSeriesView(name="hand force [N]", origin="operator/hand_force_N"),
        rrb.TimeSeriesView(
            name=f"brake speeds (all {n_brakes}) [rad/s] and stuck",
            origin="device",
            contents=[f"device/brake{i}/{s}" for i in brakes for s in ("shaft_speed_rad_per_s", "stuck")],
        ),
        rrb.TimeSeriesView(name="approximation angle γ [deg]", origin="controller/approx_angle_deg"),
        rrb.TimeSeriesView(
            name=f"brake torques (all {n_brakes}) [N·m]",
            origin="device",
            contents=[f"device/brake{i}/torque_N_m" for i in brakes],
        ),
        name="Fig. 8-like",
    )
    return rrb.Blueprint(rrb.Horizontal(world, series, column_shares=[2, 3]), collapse_panels=True)
