"""Rerun traces of a run: one `.rrd` file (and/or a live stream) per run, timeline `sim_time`.

Entity paths mirror the architecture:

  world/wall                         the wall surface (static)
  world/arm                          the device's links (the arm's strip base-elbow-handle, the
                                     five-bar's loop) and joints (points) at `spatial_rate_hz`
                                     (decimated; default 50 Hz)
  world/handle                       the handle position (decimated)
  world/handle/force/{desired,control,command,hand}
                                     Fd, Fc, Fc' = α Fc and the hand force Fh as arrows from the
                                     handle (decimated). Arrow length is logarithmic in the
                                     magnitude, ARROW_M_PER_DECADE per decade of newtons, so a
                                     3 N hand force and a 10⁴ N desired force show together; the
                                     true values are in the scalar series.
  world/handle/fme/{quadrants,available,reference}
                                     at the present pose at `fme_rate_hz` (default 10 Hz), drawn
                                     at a fixed scale (m per N) chosen at the start pose:
                                     `reference` the 2m arrows R_i± = ±J⁻ᵀ c_iᵀ τ̄ (every device);
                                     with two brakes also the four passive FMEs (`quadrants`:
                                     brake torques up to the limit mapped to handle forces,
                                     F = G⁻ᵀ τ) and `available`, the one the passive constraint
                                     allows now (for m > 2 the passive FMEs are zonogons, not
                                     drawn; `passive-haptic fme --model` draws them)
  device/brake{1..m}/torque_N_m      series: commanded, actual
  device/brake{1..m}/shaft_speed_rad_per_s
                                     series: measured, estimated (filtered sensor estimate)
  device/brake{1..m}/stuck           1 while the brake holds (the `metrics` definition)
  device/brake_energy_J
  controller/{alpha, passivity_J, approx_angle_deg, region}
  wall/penetration_m
  wall/desired_force_N               series: x, y
  operator/hand_force_N              series: x, y
  handle/position_m                  series: x, y

Scalar series are never decimated: one value per control tick, exactly the recorded arrays
(`SCALARS` maps each entity to its series; `scalar_series` gives the values a trace holds).
Related series share one entity (a vector's components, commanded/actual, measured/estimated)
and so one chunk: Rerun's cost grows with the rows it gets (each row has a row id, a time and
offsets to encode and compress), so 22 series in 15 entities send a third fewer rows than one
entity per series.
Styles (series names and colours, wall, FME colours and labels) are logged once, as static
data (the run-independent ones built once per process as chunks); bulk data goes out with
`send_columns`: in one go after the run for a file alone (the cheapest), or chunk by chunk
while the run goes (the runner's `on_chunk`) when a viewer watches live (`--connect`,
`--spawn`); the file and the stream then get the same messages.
The 2-D world view shows y up through a static scale (1, −1) on `world` (Rerun's 2-D views
draw y down); the logged coordinates are the physical ones.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Callable

import numpy as np

from passive_haptic.control import force_approximation
from passive_haptic.device import five_bar, kinematics
from passive_haptic.output.trace_read import TIMELINE, entity_paths, read_scalars  # noqa: F401

from passive_haptic.errors import ScenarioError
from passive_haptic.sim.recording import Recording
from passive_haptic.config import Scenario

if TYPE_CHECKING:
    from passive_haptic.sim.simulation import RunResult


from passive_haptic.output.trace_layout import (  # noqa: F401 (the layout, re-exported)
    pa,
    rr,
    rrb,
    _LazyModule,
    APPLICATION_ID,
    DEFAULT_URL,
    SPATIAL_RATE_HZ,
    FME_RATE_HZ,
    ARROW_M_PER_DECADE,
    FME_EXTENT_M,
    CONNECT_TIMEOUT_S,
    SPAWN_WAIT_S,
    QUADRANT_SIGNS,
    QUADRANT_COLORS,
    BRAKE_COLORS,
    REFERENCE_LABELS,
    SCALARS,
    DERIVED,
    brake_color,
    brake_scalars,
    reference_labels,
    FORCE_ARROWS,
    series_names,
    _STATIC_CHUNKS,
    _styles,
    _static_chunk,
    _static_chunks,
    _Arrow,
    _STRIP_TYPES,
    _strips,
    _column,
    stuck_mask,
    approx_angle_deg,
    scalar_series,
    _sim_time,
    _arrow_vectors,
    blueprint,
)


class TraceWriter:
    """Sends a run's recording to a `.rrd` file and/or a live viewer, chunk by chunk, for any
    device `passive_haptic.device.kinematics` knows and any number of brakes m.

    Use `send` as the runner's `on_chunk` callback (rows arrive in order), then `close()`.
    The file and the stream get the same messages (one recording stream teed to both sinks).

    Args:
      scenario: the scenario that runs.
      controller: the controller name (for the recording's name).
      model: the compiled device model (`mujoco.MjModel`): its kinematics, coupling and m.
      rrd_path: file to write (write to a temporary name and rename: see `output.atomic_path`).
      connect_url: a running viewer's gRPC URL to stream to (None: no stream).
      spawn: start a viewer and stream to it.
      spatial_rate_hz, fme_rate_hz: rates of the decimated spatial entities.
      warn: where warnings go (a viewer that cannot be reached is a warning, not a failure).
    """

    def __init__(
        self,
        scenario: Scenario,
        controller: str,
        model,
        *,
        rrd_path=None,
        connect_url: str | None = None,
        spawn: bool = False,
        spatial_rate_hz: float = SPATIAL_RATE_HZ,
        fme_rate_hz: float = FME_RATE_HZ,
        warn: Callable[[str], None] | None = None,
    ):
        self.scenario, self.controller = scenario, controller
        self.kin = kinematics.for_model(model)
        self.n_brakes = self.kin.n_brakes
        self.five_bar = (
            five_bar.FiveBarGeometry.from_model(model) if self.kin.kind == kinematics.FIVE_BAR else None
        )
        self._warn = warn or (lambda msg: print(f"passive-haptic: warning: {msg}", file=sys.stderr))
        rate = scenario.device.control_rate_hz
        self.spatial_every = max(1, int(round(rate / spatial_rate_hz)))
        self.fme_every = max(1, int(round(rate / fme_rate_hz)))
        self._fme_scale = None  # m per N, fixed at the first FME frame
        self._streaming = bool(connect_url or spawn)
        self.stream = rr.RecordingStream(APPLICATION_ID, recording_id=_new_id())
        sinks: list[rr.FileSink | rr.GrpcSink] = []
        if rrd_path is not None:
            sinks.append(rr.FileSink(str(rrd_path)))
        if spawn:
            port = 9876
            self.stream.spawn(port=port, connect=False)
            connect_url = connect_url or f"rerun+http://127.0.0.1:{port}/proxy"
        if connect_url:
            if viewer_listening(connect_url, wait_s=SPAWN_WAIT_S if spawn else 0.0):
                sinks.append(rr.GrpcSink(connect_url))
            elif sinks:
                self._warn(f"no Rerun viewer listening at {connect_url}: writing the file only")
                self._streaming = False
            else:
                hint = (
                    "the spawned viewer did not start listening (no display?); start one with "
                    "`rerun --serve-grpc` and use --connect"
                    if spawn
                    else "start one with `rerun` (or `rerun --serve-grpc` without a display), or use --spawn"
                )
                raise ScenarioError(f"no Rerun viewer listening at {connect_url} ({hint})")
        if not sinks:
            raise ValueError("TraceWriter needs a file, a viewer URL or spawn")
        self.stream.set_sinks(*sinks)
        self._send_layout()

    # -- static content -------------------------------------------------------------------
    def _send_layout(self) -> None:
        """Sends the blueprint, the recording's name, the static styles and the wall."""
        s, dev = self.scenario, self.scenario.device
        self.stream.send_blueprint(blueprint(s, self.n_brakes))
        self.stream.send_recording_name(f"{s.name} / {self.controller}")
        self.stream.flush()  # what went through the batcher lands before the chunks sent
        rr.send_chunks(
            _static_chunks(self.n_brakes), recording=self.stream
        )  # directly (same order every run)
        (px, py), (nx, ny) = s.wall.point_m, s.wall.normal  # the wall depends on the scenario
        tx, ty = -ny, nx
        half = 2.0 * (dev.link1_length_m + dev.link2_length_m)
        surface = [[px - half * tx, py - half * ty], [px + half * tx, py + half * ty]]
        inside = [[x - 0.01 * nx, y - 0.01 * ny] for x, y in surface]
        self.stream.log(
            "world/wall",
            rr.LineStrips2D(
                [surface, inside],
                colors=[(90, 90, 90), (200, 200, 200)],
                radii=[0.0015, 0.0005],
                labels=["wall surface", "1 cm inside"],
            ),
            static=True,
        )
        self.stream.flush()

    # -- bulk data --------------------------------------------------------------------------
    def send(self, rec: Recording, first: int, end: int) -> None:
        """Sends rows [first, end) of the recording (the runner's `on_chunk` signature)."""
        if end <= first:
            return
        self.send_scalars(rec, first, end)
        self.send_spatial(rec, first, end)
        if self._streaming:
            self.stream.flush(timeout_sec=0.0)  # start pushing to the viewer now

    def scalar_series(self, rec: Recording, first: int, end: int) -> dict:
        """The scalar entities' values for rows [first, end), every brake's."""
        return scalar_series(rec, self.scenario, first, end)

    def send_scalars(self, rec: Recording, first: int, end: int) -> None:
        """Sends rows [first, end) of every scalar entity, one `send_columns` call each.

        Rows with a non-finite value (γ where Fd or Fc is zero) are left out: a gap in the plot,
        and two identical runs give traces `rerun rrd compare` accepts (NaN ≠ NaN)."""
        stream = self.stream
        t_s = rec["t_s"][first:end]
        scalars = rr.Scalars.descriptor_scalars()
        for entity, values in self.scalar_series(rec, first, end).items():
            values = np.asarray(values, dtype=np.float64)
            per_row = 1 if values.ndim == 1 else values.shape[1]
            finite = np.isfinite(values) if values.ndim == 1 else np.isfinite(values).all(axis=1)
            if not finite.all():
                values = values[finite]
            n = len(values)
            if n == 0:
                continue
            flat = pa.array(np.ascontiguousarray(values).reshape(-1))
            rr.send_columns(
                entity,
                indexes=[_sim_time(t_s if n == len(t_s) else t_s[finite])],
                columns=[_column(scalars, _Arrow(flat), per_row, n)],
                recording=stream,
            )

    def send_spatial(self, rec: Recording, first: int, end: int) -> None:
        """Sends the decimated spatial entities (linkage, handle, arrows, FMEs) of rows [first, end)."""
        self._send_arm(rec, first, end)
        self._send_fme(rec, first, end)

    def _frames(self, first: int, end: int, every: int) -> np.ndarray:
        start = -(-first // every) * every
        return np.arange(start, end, every)

    def _send_arm(self, rec: Recording, first: int, end: int) -> None:
        rows = self._frames(first, end, self.spatial_every)
        n = len(rows)
        if n == 0:
            return
        stream = self.stream
        time_col = [_sim_time(rec["t_s"][rows])]
        handle = rec["handle_pos_m"][rows]
        points = self._linkage(rec["q_rad"][rows], handle)  # (n, k, 2)
        comps = rr.components
        handle_batch = comps.Position2DBatch(handle)
        rr.send_columns(
            "world/arm",
            indexes=time_col,
            columns=[
                _column(rr.LineStrips2D.descriptor_strips(), _strips(points), 1, n),
                _column(
                    rr.Points2D.descriptor_positions(),
                    comps.Position2DBatch(points.reshape(-1, 2)),
                    points.shape[1],
                    n,
                ),
            ],
            recording=stream,
        )
        rr.send_columns(
            "world/handle",
            indexes=time_col,
            columns=[_column(rr.Points2D.descriptor_positions(), handle_batch, 1, n)],
            recording=stream,
        )
        vectors, origins = rr.Arrows2D.descriptor_vectors(), rr.Arrows2D.descriptor_origins()
        for entity, (signal, _) in FORCE_ARROWS.items():
            arrows = comps.Vector2DBatch(_arrow_vectors(rec[signal][rows]))
            rr.send_columns(
                entity,
                indexes=time_col,
                columns=[_column(vectors, arrows, 1, n), _column(origins, handle_batch, 1, n)],
                recording=stream,
            )

    def _linkage(self, q: np.ndarray, handle: np.ndarray) -> np.ndarray:
        """(n, k, 2) polyline points of the linkage for each frame: base, elbow, handle for a
        serial device (the arm), the five-bar's closed loop A1, elbow 1, handle, elbow 2, A2."""
        if self.five_bar is None:
            dev = self.scenario.device
            base = np.broadcast_to(np.asarray(dev.base_m, float), (len(q), 2))
            elbow = base + dev.link1_length_m * np.column_stack([np.cos(q[:, 0]), np.sin(q[:, 0])])
            return np.stack([base, elbow, handle], axis=1)
        geo = self.five_bar
        out = np.empty((len(q), 5, 2))
        for k in range(len(q)):
            e = geo.elbows(q[k])
            out[k] = (geo.base_m[0], e[0], handle[k], e[1], geo.base_m[1])
        return out

    def _send_fme(self, rec: Recording, first: int, end: int) -> None:
        rows = self._frames(first, end, self.fme_every)
        n = len(rows)
        if n == 0:
            return
        dev, stream, m, C = self.scenario.device, self.stream, self.n_brakes, self.kin.coupling
        tau_max = dev.brake_max_torque_N_m
        q = rec["q_rad"][rows]
        handle = rec["handle_pos_m"][rows]
        J = np.empty((n, 2, 2))
        for k in range(n):
            J[k].flat[:] = self.kin.forward_jacobian(*q[k])[2:]
        R = np.linalg.solve(J.transpose(0, 2, 1), np.broadcast_to(C.T, (n, 2, m))).transpose(
            0, 2, 1
        )  # (n, m, 2)
        if self._fme_scale is None:
            self._fme_scale = FME_EXTENT_M / (np.linalg.norm(R[0], axis=1).max() * tau_max)
        scale = self._fme_scale
        time_col = [_sim_time(rec["t_s"][rows])]
        comps, strips = rr.components, rr.LineStrips2D.descriptor_strips()
        if m == 2:  # the paper's passive FMEs: F = G⁻ᵀ τ, G⁻ᵀ = J⁻ᵀ Cᵀ (columns R1+, R2+)
            GinvT = R.transpose(0, 2, 1)
            G = np.linalg.inv(GinvT.transpose(0, 2, 1))
            # (n, 4, k, 2): forces G^-T τ on the quadrant outlines, drawn around the handle.
            outlines = (
                np.einsum("qkj,nij->nqki", force_approximation.quadrant_torques(tau_max), GinvT) * scale
            )
            outlines += handle[:, None, None, :]
            signs = force_approximation.available_signs(
                G,
                rec["shaft_rate_est_rad_per_s"][rows],
                rec["hand_force_meas_N"][rows],
                dev.stick_threshold_rad_per_s,
            )
            available = outlines[np.arange(n), force_approximation.quadrant_index(signs)]
            k = outlines.shape[2]
            rr.send_columns(
                "world/handle/fme/quadrants",
                indexes=time_col,
                columns=[_column(strips, _strips(outlines.reshape(n * 4, k, 2)), 4, n)],
                recording=stream,
            )
            rr.send_columns(
                "world/handle/fme/available",
                indexes=time_col,
                columns=[_column(strips, _strips(available), 1, n)],
                recording=stream,
            )
        refs = np.empty((n, 2 * m, 2))  # R1+, R1-, R2+, R2-, …
        refs[:, 0::2], refs[:, 1::2] = R, -R
        refs *= tau_max * scale
        rr.send_columns(
            "world/handle/fme/reference",
            indexes=time_col,
            columns=[
                _column(rr.Arrows2D.descriptor_vectors(), comps.Vector2DBatch(refs.reshape(-1, 2)), 2 * m, n),
                _column(
                    rr.Arrows2D.descriptor_origins(),
                    comps.Position2DBatch(np.repeat(handle, 2 * m, axis=0)),
                    2 * m,
                    n,
                ),
            ],
            recording=stream,
        )

    def close(self) -> None:
        """Flushes and closes every sink (the file is complete, footer included, on return)."""
        if self._streaming:  # disconnect() flushes too, but cannot give up on a dead viewer
            try:
                self.stream.flush(timeout_sec=CONNECT_TIMEOUT_S)
            except RuntimeError as err:  # a viewer that cannot be reached
                self._warn(f"live stream incomplete: {err}")
        self.stream.disconnect()


def viewer_listening(url: str, timeout_s: float = 1.0, wait_s: float = 0.0) -> bool:
    """Whether something accepts TCP connections at a rerun+http(s)://host:port/... URL
    (retrying for `wait_s`, e.g. while a spawned viewer starts)."""
    import socket
    import time
    import urllib.parse

    parsed = urllib.parse.urlparse(url.replace("rerun+", "", 1).replace("rerun://", "http://", 1))
    if not parsed.hostname:
        raise ScenarioError(f"--connect {url}: expected a URL like {DEFAULT_URL}")
    port = parsed.port or (443 if parsed.scheme == "https" else 80)
    deadline = time.monotonic() + wait_s
    while True:
        try:
            with socket.create_connection((parsed.hostname, port), timeout=timeout_s):
                return True
        except OSError:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.2)


def _new_id() -> str:
    import uuid

    return str(uuid.uuid4())


def write_trace(
    path, result: RunResult, spatial_rate_hz: float = SPATIAL_RATE_HZ, fme_rate_hz: float = FME_RATE_HZ
) -> None:
    """Writes a finished (or interrupted) run's trace to `path` (the caller makes it atomic)."""
    writer = make_writer(
        result.scenario,
        result.controller,
        result.physics.model.ptr,
        rrd_path=path,
        spatial_rate_hz=spatial_rate_hz,
        fme_rate_hz=fme_rate_hz,
    )
    try:
        writer.send(result.recording, 0, result.recording.n)
    finally:
        writer.close()


def make_writer(scenario: Scenario, controller: str, model, **kwargs) -> TraceWriter:
    """The `TraceWriter` of a run of `scenario` on the compiled `model` (any device, m brakes)."""
    return TraceWriter(scenario, controller, model, **kwargs)


def run_traced(
    scenario: Scenario,
    controller: str | None = None,
    *,
    rrd_path=None,
    connect_url: str | None = None,
    spawn: bool = False,
    progress: Callable[[float], None] | None = None,
    chunk_s: float = 0.25,
):
    """Runs a scenario with a trace: streamed chunk by chunk (every `chunk_s` simulated seconds)
    if a viewer is asked for, otherwise written once after the run (fewer, larger chunks: the
    cheapest). Either way an interrupted run's trace holds every recorded tick and the file is
    complete when this returns.

    Returns:
      the runner's RunResult.
    """
    from passive_haptic.sim.runner import run_scenario

    if not (connect_url or spawn):
        result = run_scenario(scenario, controller=controller, progress=progress)
        if rrd_path is not None:
            write_trace(rrd_path, result)
        return result
    kind = controller or scenario.controller.kind
    from passive_haptic.device.model import compiled_model

    writer = make_writer(
        scenario, kind, compiled_model(scenario), rrd_path=rrd_path, connect_url=connect_url, spawn=spawn
    )
    try:
        chunk_ticks = max(1, int(round(chunk_s * scenario.device.control_rate_hz)))
        result = run_scenario(
            scenario, controller=controller, progress=progress, on_chunk=writer.send, chunk_ticks=chunk_ticks
        )
    finally:
        writer.close()
    return result
