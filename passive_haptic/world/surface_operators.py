r"""Scripted hands for any wall kind (issue 11): `contour` and `replay`, plus a reach check.

Both use the hand of `passive_haptic.operators` (SPEC §6): with a reference r(t),

    Fh = sat(K_h (r − x) − B_h ẋ, max_force_N),

the same arithmetic as `slide` (they subclass `operators.Impedance`); a replayed force F(t) goes
through Fh = sat(F(t) − B_h ẋ, max_force_N) like `profile`. Same call as the other operators:
`force(t, x, y, vx, vy) -> (fx, fy)`.

* `contour`: the hand follows the surface of any wall (`passive_haptic.walls`) in `sense`
  "ccw" or "cw" (counter-clockwise about the shape, walls.py's t̂), pressing `depth_m` beyond
  it. It starts at the surface point q0 nearest `start_m`; the surface point under the
  reference moves at `speed_m_per_s` along the surface, and the reference is r = q − depth n_d
  (q the surface point, n_d its outward normal). A polygon vertex is treated as a corner of zero
  radius: the surface point waits there while n_d turns from one edge's normal to the next's,
  for the time the reference needs to sweep its arc of radius `depth_m` about the vertex at
  `speed_m_per_s` (depth × |turn angle| / speed). So the hand keeps pressing on the corner while
  its push turns. At corners concave from free space (inside a box or channel) the swept arc is
  the rounded outer offset and r stays exactly `depth_m` from the surface everywhere; at an
  obstacle's corners (convex from free space) r stays `depth_m` from its own surface point but,
  within `depth_m` of a corner, nearer the other face (the offset path loops inside the wall).
  On a circle the surface point moves at `speed_m_per_s`, so r moves at speed × (R ∓ depth)/R.
* `replay`: drives the hand from a CSV file (`file`, relative to `base_dir`, the scenario's
  folder). Header `t_s, x_m, y_m`: a recorded reference path through the hand impedance; header
  `t_s, fx_N, fy_N`: a recorded hand force. Linear interpolation between rows, the first row
  held before its time, the last held after. Lines starting with `#` and blank lines are skipped.

`path_leaves_workspace` finds the first time an operator's reference leaves the arm's reach, so
validation can refuse (or warn about) a path that runs out of the workspace, naming the time and
the reach, instead of reporting a jam.
"""

from __future__ import annotations

import math
import pathlib
from typing import TYPE_CHECKING, Any, Callable

from passive_haptic.world import operators, walls as walls_mod

if TYPE_CHECKING:
    from passive_haptic.config.sections import OperatorSection

# Keys for `[operator]` beyond schema.OPERATOR, for merging into the schema when wired in.
PATH_HEADER = ("t_s", "x_m", "y_m")
FORCE_HEADER = ("t_s", "fx_N", "fy_N")


def _wall(wall: Any) -> walls_mod.Wall:
    return wall if isinstance(wall, walls_mod.Wall) else walls_mod.make_wall(wall)


class Contour(operators.Impedance):
    """Follow the surface of `wall` (a walls.Wall or a `[wall]` section) from the point nearest
    `op.start_m`, at `op.speed_m_per_s`, `op.depth_m` beyond it, in `op.sense`."""

    def __init__(self, op: OperatorSection, wall: Any):
        self.wall = w = _wall(wall)
        self.max_force = op.max_force_N
        self.damping = op.damping_N_s_per_m
        self.k = op.stiffness_N_per_m
        self.speed = op.speed_m_per_s
        self.depth = op.depth_m
        self.sign = walls_mod._sense_sign(getattr(op, "sense", "ccw"))
        sx, sy = op.start_m
        if isinstance(w, walls_mod.Polygon):
            self._build_polygon(w, sx, sy)
        else:
            self._p0 = float(w.arc_length([[sx, sy]], unwrap=False)[0])
            self._length = math.inf

    def _build_polygon(self, w, sx, sy):
        # Pieces in ccw order: edge j, then the sweep at vertex j+1 (from edge j's n_d to edge
        # j+1's n_d through the signed turn angle phi). Each: (start p, length, data).
        d = self.depth
        s = w._s
        pieces, p = [], 0.0
        n = len(w._edges)
        for j in range(n):
            ax, ay, ex, ey, _inv, nx, ny, length = w._edges[j]
            pieces.append((p, length, "edge", (ax, ay, ex / length, ey / length, s * nx, s * ny)))
            p += length
            fx, fy = ex, ey
            gx, gy = w._edges[(j + 1) % n][2], w._edges[(j + 1) % n][3]
            phi = math.atan2(fx * gy - fy * gx, fx * gx + fy * gy)
            vx, vy = w.vertices_m[(j + 1) % n]
            sweep = d * abs(phi)
            pieces.append((p, sweep, "vertex", (vx, vy, s * nx, s * ny, phi)))
            p += sweep
        self._pieces = tuple(pieces)
        self._length = p
        # Start: the nearest feature of start_m.
        _g, gnx, gny, i, t = w._nearest(sx, sy)
        if 0.0 < t < 1.0:
            self._p0 = pieces[2 * i][0] + t * pieces[2 * i][1]
            return
        j = i if t == 0.0 else (i + 1) % n  # the vertex; its sweep is piece 2(j−1)+1
        start, sweep, _kind, (_vx, _vy, n0x, n0y, phi) = pieces[(2 * j - 1) % (2 * n)]
        if sweep == 0.0 or phi == 0.0:
            self._p0 = start
            return
        # How far n_d has turned from the incoming edge's normal toward the outgoing one.
        angle = math.atan2(n0x * gny * s - n0y * gnx * s, n0x * gnx * s + n0y * gny * s)
        lam = min(1.0, max(0.0, angle / phi))
        self._p0 = start + lam * sweep

    def surface_frame(self, t: float):
        """(qx, qy, nx, ny): the surface point followed at time t and its outward normal n_d."""
        w = self.wall
        p = self._p0 + self.sign * self.speed * t
        if self._length == math.inf or not isinstance(w, walls_mod.Polygon):
            qx, qy, _tx, _ty, nx, ny = w.surface_point(p)
            return qx, qy, nx, ny
        p %= self._length
        pieces = self._pieces
        lo, hi = 0, len(pieces) - 1
        while lo < hi:  # last piece starting at or before p
            mid = (lo + hi + 1) // 2
            if pieces[mid][0] <= p:
                lo = mid
            else:
                hi = mid - 1
        start, length, kind, data = pieces[lo]
        u = p - start
        if kind == "edge":
            ax, ay, tx, ty, nx, ny = data
            return ax + u * tx, ay + u * ty, nx, ny
        vx, vy, nx, ny, phi = data
        a = phi * (u / length) if length > 0.0 else 0.0
        c, s = math.cos(a), math.sin(a)
        return vx, vy, c * nx - s * ny, s * nx + c * ny

    def reference(self, t: float) -> tuple[float, float]:
        qx, qy, nx, ny = self.surface_frame(t)
        d = self.depth
        return qx - d * nx, qy - d * ny


class ReplayCSVError(ValueError):
    """A replay CSV is malformed; the message names the file, line and column."""


def read_replay_csv(path) -> tuple[str, list[float], list[tuple[float, float]]]:
    """Parses a replay CSV.

    Returns:
      (kind, times_s, values): kind "path" (values are (x_m, y_m)) or "force" ((fx_N, fy_N)).

    Raises:
      ReplayCSVError: unreadable file, missing or unknown header, a row without three fields,
        a non-numeric or non-finite value, a time not greater than the previous one, no rows.
    """
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ReplayCSVError(f"{path}: cannot read replay file ({err.__class__.__name__})") from None
    header = None
    kind = ""
    times: list[float] = []
    values: list[tuple[float, float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = [f.strip() for f in stripped.split(",")]
        if header is None:
            if tuple(fields) in (PATH_HEADER, FORCE_HEADER):
                header = tuple(fields)
                kind = "path" if header == PATH_HEADER else "force"
                continue
            try:
                [float(f) for f in fields]
                missing = True
            except ValueError:
                missing = False
            what = "missing header" if missing else f"unknown header {', '.join(fields)!r}"
            raise ReplayCSVError(
                f"{path}: line {number}: {what}; the first row must be "
                f"'{', '.join(PATH_HEADER)}' or '{', '.join(FORCE_HEADER)}'"
            )
        if len(fields) != 3:
            raise ReplayCSVError(
                f"{path}: line {number}: expected 3 columns ({', '.join(header)}), got {len(fields)}"
            )
        row = []
        for column, (name, field) in enumerate(zip(header, fields), start=1):
            try:
                value = float(field)
            except ValueError:
                raise ReplayCSVError(
                    f"{path}: line {number}, column {column} ({name}): not a number: {field!r}"
                ) from None
            if not math.isfinite(value):
                raise ReplayCSVError(
                    f"{path}: line {number}, column {column} ({name}): not finite: {field!r}"
                )
            row.append(value)
        if times and row[0] <= times[-1]:
            raise ReplayCSVError(
                f"{path}: line {number}, column 1 (t_s): time {row[0]:g} s is "
                f"not greater than the previous row's {times[-1]:g} s"
            )
        times.append(row[0])
        values.append((row[1], row[2]))
    if header is None:
        raise ReplayCSVError(
            f"{path}: missing header (the file has no rows); the first row "
            f"must be '{', '.join(PATH_HEADER)}' or '{', '.join(FORCE_HEADER)}'"
        )
    if not times:
        raise ReplayCSVError(f"{path}: no data rows after the header")
    return kind, times, values


class Replay(operators.Impedance):
    """Drive the hand from a CSV (`op.file`, relative to `base_dir`)."""

    def __init__(self, op: OperatorSection, wall: Any = None, base_dir: str | pathlib.Path | None = None):
        self.max_force = op.max_force_N
        self.damping = op.damping_N_s_per_m
        self.k = getattr(op, "stiffness_N_per_m", 300.0)
        path = pathlib.Path(op.file)
        if not path.is_absolute() and base_dir is not None:
            path = pathlib.Path(base_dir) / path
        self.path = path
        self.kind, self.times, self.values = read_replay_csv(path)
        self._i = 0

    def _sample(self, t: float) -> tuple[float, float]:
        times, values = self.times, self.values
        if t <= times[0]:
            return values[0]
        if t >= times[-1]:
            return values[-1]
        i = self._i if times[self._i] <= t else 0
        while times[i + 1] < t:
            i += 1
        self._i = i
        w = (t - times[i]) / (times[i + 1] - times[i])
        (ax, ay), (bx, by) = values[i], values[i + 1]
        return ax + w * (bx - ax), ay + w * (by - ay)

    def reference(self, t: float) -> tuple[float, float]:
        if self.kind != "path":
            raise AttributeError("a force replay has no reference path")
        return self._sample(t)

    def force(self, t, x, y, vx, vy):
        if self.kind == "path":
            rx, ry = self._sample(t)
            return self._saturate(
                self.k * (rx - x) - self.damping * vx, self.k * (ry - y) - self.damping * vy
            )
        fx, fy = self._sample(t)
        return self._saturate(fx - self.damping * vx, fy - self.damping * vy)


KINDS = {"contour": Contour, "replay": Replay}


def make(op, wall, base_dir=None):
    """The operator for an `[operator]` section `op` of kind contour or replay."""
    if op.kind == "contour":
        return Contour(op, wall)
    if op.kind == "replay":
        return Replay(op, wall, base_dir)
    raise ValueError(f"'operator.kind': {op.kind!r} is not a surface operator (contour, replay)")


def reference_of(operator) -> Callable[[float], tuple[float, float]] | None:
    """The operator's reference path t -> (x, y), or None when it plays a force."""
    if isinstance(operator, Replay) and operator.kind != "path":
        return None
    return getattr(operator, "reference", None)


# -- workspace reach --------------------------------------------------------------------------
def reach_annulus(l1_m: float, l2_m: float) -> tuple[float, float]:
    """(r_min, r_max) [m]: the handle's distances from the base the two links reach."""
    return abs(l1_m - l2_m), l1_m + l2_m


def _out_of_reach(x, y, bx, by, r_min, r_max):
    dx, dy = x - bx, y - by
    r = math.sqrt(dx * dx + dy * dy)
    return not (r_min <= r <= r_max)


def path_leaves_workspace(
    reference: Callable[[float], tuple[float, float]],
    duration_s: float,
    base_m,
    l1_m: float,
    l2_m: float,
    step_s: float = 0.01,
    margin_m: float = 0.0,
    tolerance_s: float = 1e-6,
) -> float | None:
    """First time [s] in [0, duration_s] at which the reference leaves the arm's reach.

    The reach is the annulus r_min + margin ≤ |r − base| ≤ r_max − margin about the base, with
    (r_min, r_max) = (|l1 − l2|, l1 + l2): with margin 0 exactly where `arm_2r.inverse` finds joint
    angles. The path is sampled every `step_s` (and at `duration_s`); the first sample out of
    reach is refined by bisection to `tolerance_s`. A path that leaves and re-enters between
    two samples is missed: choose `step_s` below (feature size / speed).

    Returns:
      The first time out of reach, or None if the sampled path stays inside.
    """
    bx, by = float(base_m[0]), float(base_m[1])
    r_min, r_max = reach_annulus(l1_m, l2_m)
    r_min, r_max = r_min + margin_m, r_max - margin_m
    n = max(1, int(math.ceil(duration_s / step_s)))
    prev = 0.0
    for i in range(n + 1):
        t = min(i * step_s, duration_s)
        x, y = reference(t)
        if _out_of_reach(x, y, bx, by, r_min, r_max):
            if i == 0:
                return 0.0
            lo, hi = prev, t
            while hi - lo > tolerance_s:
                mid = 0.5 * (lo + hi)
                if _out_of_reach(*reference(mid), bx, by, r_min, r_max):
                    hi = mid
                else:
                    lo = mid
            return hi
        prev = t
    return None


def workspace_message(reference, t_s: float, base_m, l1_m: float, l2_m: float, key: str = "operator") -> str:
    """A message naming the time, the point and the reach, for an error or a warning."""
    x, y = reference(t_s)
    r = math.hypot(x - base_m[0], y - base_m[1])
    r_min, r_max = reach_annulus(l1_m, l2_m)
    return (
        f"'{key}': the hand's reference leaves the workspace at t = {t_s:.3f} s, at "
        f"[{x:.4f}, {y:.4f}] m, {r:.4f} m from the base [{base_m[0]:g}, {base_m[1]:g}] "
        f"(reach {r_min:.4f}..{r_max:.4f} m); shorten the run or slow the operator"
    )
