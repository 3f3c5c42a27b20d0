r"""Virtual walls beyond one plane (issue 11, SPEC §8): `plane`, `circle`, `polygon`.

Every wall splits the plane into free space and the wall's interior. Conventions shared by all
kinds (tests rely on them):

* signed gap g(x): the distance from x to the nearest point of the surface, > 0 in free space,
  < 0 inside the wall. Penetration δ = max(0, −g) ≥ 0.
* normal n_d: the unit normal of the nearest surface feature pointing into free space (outward
  from the wall). For a point in free space it points from the nearest surface point to x; for a
  penetrating point from x to the nearest surface point. Fd = k δ n_d pushes the handle out.
* tangent t̂: the counter-clockwise ("ccw") tangent of the surface, t̂ = ±(−n_y, n_x): for the
  plane t̂ = (−n_y, n_x) (+x on the paper's wall n = (0, −1)); for a circle or a polygon t̂ runs
  counter-clockwise about the shape (increasing polar angle, the order of `vertices_m`), whichever
  `side` the free space is on. `arc_length` increases along t̂.

Desired force, for every kind (the runner samples it at `update_rate_hz` and holds it):

    F_n = max(0, k δ − b v_n),            v_n = v·n_d            (only while δ > 0)
    Fd  = F_n n_d − μ F_n v_t / max(|v_t|, ε),   v_t = v − v_n n_d

k = `stiffness_N_per_m`, b = `damping_N_s_per_m` (normal damping, only while inside, default 0),
μ = `friction_coefficient` (Coulomb, default 0), ε = `friction_regularization_m_per_s`. The clamp
F_n ≥ 0 keeps the damping term from ever pulling the handle inward (a handle leaving faster than
k δ / b feels no force). Friction is regularized by a linear (viscous) zone: below the tangential
speed ε the friction force is −μ F_n v_t / ε, so it is continuous, vanishes at zero tangential
speed (no stiction: a passive device cannot hold a handle still against a tangential push with a
desired force alone, its brakes do that) and is never larger than μ F_n.

Nearest feature, exactly at ties (documented because the normal jumps there):

* plane: one feature; n_d = `normal` everywhere.
* circle: n_d is radial. At the centre itself every direction is nearest; n_d is then taken along
  +x (`outside`: n_d = (1, 0), δ = R; `inside`: n_d = (−1, 0), g = R), a fixed, deterministic
  choice.
* polygon: the nearest of the edges (a point on the open edge) and vertices. A vertex contact
  (the nearest point is a vertex) has n_d along the line from the vertex: from the vertex to x in
  free space, from x to the vertex inside the wall; exactly at the vertex (distance 0) n_d is the
  bisector of the two edge normals. Where two features are equally near (the bisector of an
  inside corner, e.g. inside a channel's corner or inside a square obstacle), the edge that comes
  first in `vertices_m` order wins (edge i runs from vertex i to vertex i+1): δ is continuous
  across the bisector, n_d jumps from one edge normal to the other. Behind a corner that bulges
  into the handle's side (an obstacle's corner from outside, or a channel corner from the wall's
  side) the nearest point is the vertex over the whole wedge between the two edge normals, so n_d
  turns continuously there; for a right-angled channel corner this equals the sum of the two
  half-plane walls' penalty forces.

Each class has a scalar `evaluate(x, y) -> (delta_m, nx, ny)` and `desired_force(x, y, vx, vy)`
for the 1 kHz loop (plain floats, no numpy), and numpy versions for analysis (`signed_gap`,
`penetration`, `normal`, `tangent`, `arc_length`), which tests check against the scalar ones.
For the plane, `evaluate` and `desired_force` (b = μ = 0) reproduce the runner's arithmetic bit
for bit: δ = −(n_x (x − p_x) + n_y (y − p_y)), Fd = (k δ n_x, k δ n_y).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from passive_haptic.environments.polygon_checks import segments_intersect as _segments_intersect, cross as _cross  # noqa: E501
from passive_haptic.scenario.schema import WALL, WALL_KINDS as KINDS, WALL_SIDES as SIDES


_DEFAULTS = {k.name: k.default for k in WALL}
_REPEAT_TOLERANCE_M = 1e-12


def _get(section: Any, name: str, default: Any = None) -> Any:
    if isinstance(section, dict):
        return section.get(name, default)
    return getattr(section, name, default)


def _finite(value: float, key: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"'wall.{key}' must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"'wall.{key}' must be finite, got {value!r}")
    return value


def _vec2(value: Any, key: str) -> tuple[float, float]:
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ValueError(f"'wall.{key}' must be a pair [x, y], got {value!r}") from None
    return _finite(x, key), _finite(y, key)


class Wall:
    """Shared keys and the desired-force law; subclasses give the geometry.

    Attributes:
      kind: "plane", "circle" or "polygon".
      stiffness_N_per_m, update_rate_hz, damping_N_s_per_m, friction_coefficient,
        friction_regularization_m_per_s: the `[wall]` keys (SPEC §8).
    """

    kind = ""

    def __init__(self, stiffness_N_per_m: float = 1.0e7, update_rate_hz: float = 50.0,
                 damping_N_s_per_m: float = 0.0, friction_coefficient: float = 0.0,
                 friction_regularization_m_per_s: float = 1e-3):
        self.stiffness_N_per_m = stiffness_N_per_m
        self.update_rate_hz = update_rate_hz
        self.damping_N_s_per_m = damping_N_s_per_m
        self.friction_coefficient = friction_coefficient
        self.friction_regularization_m_per_s = friction_regularization_m_per_s

    @staticmethod
    def _common(section: Any) -> dict:
        out = {"stiffness_N_per_m": _get(section, "stiffness_N_per_m", 1.0e7),
               "update_rate_hz": _get(section, "update_rate_hz", 50.0)}
        for name in ("damping_N_s_per_m", "friction_coefficient",
                     "friction_regularization_m_per_s"):
            out[name] = _get(section, name, _DEFAULTS[name])
        return out

    # -- validation -----------------------------------------------------------------------
    def validate(self) -> None:
        """Checks the shared keys and the geometry.

        Raises:
          ValueError: the message names the offending key as 'wall.KEY'.
        """
        self.stiffness_N_per_m = _finite(self.stiffness_N_per_m, "stiffness_N_per_m")
        if self.stiffness_N_per_m <= 0.0:
            raise ValueError(f"'wall.stiffness_N_per_m' must be > 0, got {self.stiffness_N_per_m:g}")
        self.update_rate_hz = _finite(self.update_rate_hz, "update_rate_hz")
        if self.update_rate_hz <= 0.0:
            raise ValueError(f"'wall.update_rate_hz' must be > 0, got {self.update_rate_hz:g}")
        for name in ("damping_N_s_per_m", "friction_coefficient"):
            value = _finite(getattr(self, name), name)
            if value < 0.0:
                raise ValueError(f"'wall.{name}' must be ≥ 0, got {value:g}")
            setattr(self, name, value)
        eps = _finite(self.friction_regularization_m_per_s, "friction_regularization_m_per_s")
        if eps <= 0.0:
            raise ValueError(f"'wall.friction_regularization_m_per_s' must be > 0, got {eps:g}")
        self.friction_regularization_m_per_s = eps
        self._validate_geometry()

    def _validate_geometry(self) -> None:
        raise NotImplementedError

    # -- scalar (1 kHz loop) ----------------------------------------------------------------
    def evaluate(self, x: float, y: float) -> tuple[float, float, float]:
        """Penetration δ ≥ 0 [m] and the outward unit normal (n_x, n_y) of the nearest feature."""
        raise NotImplementedError

    def contains(self, x: float, y: float) -> bool:
        """True when (x, y) is inside the wall or on its surface (g ≤ 0): not a valid start."""
        return self.gap(x, y) <= 0.0

    def gap(self, x: float, y: float) -> float:
        """Signed gap g [m] at one point: > 0 in free space."""
        return float(self.signed_gap(np.array([[x, y]], dtype=float))[0])

    def desired_force(self, x: float, y: float, vx: float, vy: float) -> tuple[float, float]:
        r"""Desired handle force Fd [N] at position (x, y) [m] and velocity (vx, vy) [m/s].

        F_n = max(0, k δ − b v_n) along n_d, plus Coulomb friction −μ F_n v_t / max(|v_t|, ε)
        (module docstring). Zero outside the wall. With b = μ = 0 the arithmetic is k δ n_x,
        k δ n_y, in that grouping.
        """
        delta, nx, ny = self.evaluate(x, y)
        if not delta > 0.0:
            return 0.0, 0.0
        fn = self.stiffness_N_per_m * delta
        b = self.damping_N_s_per_m
        mu = self.friction_coefficient
        if b == 0.0 and mu == 0.0:
            return fn * nx, fn * ny
        vn = vx * nx + vy * ny
        if b != 0.0:
            fn = fn - b * vn
            if fn < 0.0:  # damping never pulls the handle inward
                return 0.0, 0.0
        fx, fy = fn * nx, fn * ny
        if mu != 0.0:
            vtx, vty = vx - vn * nx, vy - vn * ny
            speed = math.sqrt(vtx * vtx + vty * vty)
            eps = self.friction_regularization_m_per_s
            scale = mu * fn / (speed if speed > eps else eps)
            fx -= scale * vtx
            fy -= scale * vty
        return fx, fy

    # -- vectorized (analysis) -----------------------------------------------------------
    def signed_gap(self, xy) -> np.ndarray:
        """Signed gap g (n,) [m] of points xy (n, 2): > 0 in free space, < 0 inside the wall."""
        return self._field(np.asarray(xy, dtype=float).reshape(-1, 2))[0]

    def penetration(self, xy) -> np.ndarray:
        """δ = max(0, −g) (n,) [m]."""
        return np.maximum(0.0, -self.signed_gap(xy))

    def normal(self, xy) -> np.ndarray:
        """Outward unit normal n_d (n, 2) of the nearest feature (as `evaluate`)."""
        return self._field(np.asarray(xy, dtype=float).reshape(-1, 2))[1]

    def tangent(self, xy) -> np.ndarray:
        """Counter-clockwise unit tangent t̂ (n, 2) of the nearest feature."""
        n = self.normal(xy)
        t = np.column_stack((-n[:, 1], n[:, 0]))
        return t * self._ccw_sign

    def arc_length(self, xy, unwrap: bool = True) -> np.ndarray:
        """Distance along the surface (n,) [m] of each point's nearest surface point.

        Plane: the tangent coordinate t̂·(x − p0). Circle: R × polar angle about the centre.
        Polygon: the perimeter coordinate from vertex 0 along the vertex order. With `unwrap`
        (circle, polygon) a path's coordinate is continued across the full turn, so a path
        that goes round twice gives about twice the perimeter.
        """
        raise NotImplementedError

    def surface_point(self, s: float, sense: str = "ccw"):
        """The surface point at arc-length coordinate s (as `arc_length`), with its frame.

        Returns:
          (x, y, tx, ty, nx, ny): the point [m], the unit tangent of travel (t̂ for "ccw", −t̂
          for "cw") and the outward normal n_d there. On a polygon vertex, the frame of the edge
          that starts there (edges are half-open [vertex i, vertex i+1)).
        """
        raise NotImplementedError

    _ccw_sign = 1.0  # t̂ = _ccw_sign × (−n_y, n_x)

    def _field(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


def _sense_sign(sense: str) -> float:
    if sense == "ccw":
        return 1.0
    if sense == "cw":
        return -1.0
    raise ValueError(f"'operator.sense' must be \"ccw\" or \"cw\", got {sense!r}")


class Plane(Wall):
    """Half-plane through `point_m` with outward normal `normal` (normalized): today's wall."""

    kind = "plane"

    def __init__(self, point_m=(0.0, 0.225), normal=(0.0, -1.0), **common):
        super().__init__(**common)
        self.point_m = point_m
        self.normal_vector = normal
        self.validate()

    @classmethod
    def from_section(cls, section: Any) -> "Plane":
        return cls(point_m=_get(section, "point_m", (0.0, 0.225)),
                   normal=_get(section, "normal", (0.0, -1.0)), **cls._common(section))

    def _validate_geometry(self) -> None:
        self.point_m = _vec2(self.point_m, "point_m")
        nx, ny = _vec2(self.normal_vector, "normal")
        norm = math.hypot(nx, ny)
        if norm < 1e-9:
            raise ValueError("'wall.normal' must not be the zero vector")
        if norm != 1.0:
            nx, ny = nx / norm, ny / norm
        self.normal_vector = (nx, ny)
        self._px, self._py = self.point_m
        self._nx, self._ny = nx, ny

    def evaluate(self, x, y):
        nx, ny = self._nx, self._ny
        delta = -(nx * (x - self._px) + ny * (y - self._py))
        return (delta if delta > 0.0 else 0.0), nx, ny

    def desired_force(self, x, y, vx, vy):
        if self.damping_N_s_per_m == 0.0 and self.friction_coefficient == 0.0:
            nx, ny = self._nx, self._ny
            delta = -(nx * (x - self._px) + ny * (y - self._py))
            if delta > 0.0:
                k = self.stiffness_N_per_m
                return k * delta * nx, k * delta * ny
            return 0.0, 0.0
        return Wall.desired_force(self, x, y, vx, vy)

    def gap(self, x, y):
        return self._nx * (x - self._px) + self._ny * (y - self._py)

    def _field(self, xy):
        nx, ny = self._nx, self._ny
        g = nx * (xy[:, 0] - self._px) + ny * (xy[:, 1] - self._py)
        n = np.empty_like(xy)
        n[:, 0], n[:, 1] = nx, ny
        return g, n

    def arc_length(self, xy, unwrap=True):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return -self._ny * (xy[:, 0] - self._px) + self._nx * (xy[:, 1] - self._py)

    def surface_point(self, s, sense="ccw"):
        sign = _sense_sign(sense)
        tx, ty = -self._ny, self._nx
        return (self._px + s * tx, self._py + s * ty, sign * tx, sign * ty, self._nx, self._ny)


class Circle(Wall):
    """A circle of `radius_m` about `center_m`; `side` "outside" is a disc obstacle (a convex
    surface), "inside" a round hole the handle must stay in (concave)."""

    kind = "circle"

    def __init__(self, center_m=(0.11, 0.255), radius_m=0.03, side="outside", **common):
        super().__init__(**common)
        self.center_m = center_m
        self.radius_m = radius_m
        self.side = side
        self.validate()

    @classmethod
    def from_section(cls, section: Any) -> "Circle":
        return cls(center_m=_get(section, "center_m", _DEFAULTS["center_m"]),
                   radius_m=_get(section, "radius_m", _DEFAULTS["radius_m"]),
                   side=_get(section, "side", "outside"), **cls._common(section))

    def _validate_geometry(self) -> None:
        self.center_m = _vec2(self.center_m, "center_m")
        self.radius_m = _finite(self.radius_m, "radius_m")
        if self.radius_m <= 0.0:
            raise ValueError(f"'wall.radius_m' must be > 0, got {self.radius_m:g}")
        if self.side not in SIDES:
            raise ValueError(f"'wall.side' must be \"outside\" or \"inside\", got {self.side!r}")
        self._cx, self._cy = self.center_m
        self._r = self.radius_m
        self._s = 1.0 if self.side == "outside" else -1.0  # g = s (d − R), n_d = s (x − c)/d

    def evaluate(self, x, y):
        dx, dy = x - self._cx, y - self._cy
        d = math.sqrt(dx * dx + dy * dy)
        s = self._s
        delta = s * (self._r - d)
        if d > 0.0:
            nx, ny = s * dx / d, s * dy / d
        else:
            nx, ny = s, 0.0
        return (delta if delta > 0.0 else 0.0), nx, ny

    def gap(self, x, y):
        dx, dy = x - self._cx, y - self._cy
        return self._s * (math.sqrt(dx * dx + dy * dy) - self._r)

    def _field(self, xy):
        dx, dy = xy[:, 0] - self._cx, xy[:, 1] - self._cy
        d = np.sqrt(dx * dx + dy * dy)
        s = self._s
        g = s * (d - self._r)
        safe = np.where(d > 0.0, d, 1.0)
        n = np.column_stack((np.where(d > 0.0, s * dx / safe, s),
                             np.where(d > 0.0, s * dy / safe, 0.0)))
        return g, n

    @property
    def _ccw_sign(self):
        return self._s  # inside: n_d points to the centre, so (−n_y, n_x) runs clockwise

    def arc_length(self, xy, unwrap=True):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        angle = np.arctan2(xy[:, 1] - self._cy, xy[:, 0] - self._cx)
        if unwrap:
            angle = np.unwrap(angle)
        return self._r * angle

    def surface_point(self, s, sense="ccw"):
        sign = _sense_sign(sense)
        a = s / self._r
        ux, uy = math.cos(a), math.sin(a)
        return (self._cx + self._r * ux, self._cy + self._r * uy, -sign * uy, sign * ux,
                self._s * ux, self._s * uy)


class Polygon(Wall):
    """A simple polygon with counter-clockwise `vertices_m`; `side` "outside" is an obstacle with
    corners, "inside" a box or a channel the handle must stay in."""

    kind = "polygon"

    def __init__(self, vertices_m=None, side="outside", **common):
        super().__init__(**common)
        self.vertices_m = _DEFAULTS["vertices_m"] if vertices_m is None else vertices_m
        self.side = side
        self.validate()

    @classmethod
    def from_section(cls, section: Any) -> "Polygon":
        return cls(vertices_m=_get(section, "vertices_m", _DEFAULTS["vertices_m"]),
                   side=_get(section, "side", "outside"), **cls._common(section))

    def _validate_geometry(self) -> None:
        key = "vertices_m"
        try:
            verts = [_vec2(v, key) for v in self.vertices_m]
        except TypeError:
            raise ValueError(f"'wall.{key}' must be a list of [x, y] pairs") from None
        if len(verts) < 3:
            raise ValueError(f"'wall.{key}' needs at least 3 vertices, got {len(verts)}")
        n = len(verts)
        for i in range(n):
            for j in range(i + 1, n):
                if math.dist(verts[i], verts[j]) <= _REPEAT_TOLERANCE_M:
                    raise ValueError(f"'wall.{key}': vertices {i} and {j} repeat the point "
                                     f"[{verts[i][0]:g}, {verts[i][1]:g}]")
        for i in range(n):
            for j in range(i + 1, n):
                a, b = verts[i], verts[(i + 1) % n]
                c, d = verts[j], verts[(j + 1) % n]
                adjacent = j == i + 1 or (i == 0 and j == n - 1)
                if adjacent:
                    # Adjacent edges share one vertex; they may only meet there (no fold-back).
                    shared, p, q = (b, a, d) if j == i + 1 else (a, b, c)
                    if (_cross(shared, p, q) == 0.0 and
                            (p[0] - shared[0]) * (q[0] - shared[0])
                            + (p[1] - shared[1]) * (q[1] - shared[1]) > 0.0):
                        raise ValueError(f"'wall.{key}' is not simple: edges {i} and {j} "
                                         "overlap (the outline folds back on itself)")
                elif _segments_intersect(a, b, c, d):
                    raise ValueError(f"'wall.{key}' is not simple: edge {i} "
                                     f"(vertex {i} to {(i + 1) % n}) crosses edge {j} "
                                     f"(vertex {j} to {(j + 1) % n})")
        area2 = sum(verts[i][0] * verts[(i + 1) % n][1] - verts[(i + 1) % n][0] * verts[i][1]
                    for i in range(n))
        if area2 <= 0.0:
            raise ValueError(f"'wall.{key}' must be counter-clockwise (signed area "
                             f"{area2 / 2:.4g} m² ≤ 0); reverse the vertex order")
        if self.side not in SIDES:
            raise ValueError(f"'wall.side' must be \"outside\" or \"inside\", got {self.side!r}")
        self.vertices_m = verts
        self._s = 1.0 if self.side == "outside" else -1.0
        edges, cum = [], [0.0]
        for i in range(n):
            ax, ay = verts[i]
            bx, by = verts[(i + 1) % n]
            ex, ey = bx - ax, by - ay
            length = math.sqrt(ex * ex + ey * ey)
            # Edge tuple: start, direction, 1/|e|², polygon-outward unit normal, |e|.
            edges.append((ax, ay, ex, ey, 1.0 / (ex * ex + ey * ey), ey / length, -ex / length,
                          length))
            cum.append(cum[-1] + length)
        self._edges = tuple(edges)
        self._cum = tuple(cum)
        self.perimeter_m = cum[-1]
        # Vertex pseudo-normals: the sum of the two adjacent edges' outward unit normals (sign
        # test), and its unit vector (n_d exactly on a vertex).
        bis = []
        for j in range(n):
            before, after = edges[j - 1], edges[j]
            sx, sy = before[5] + after[5], before[6] + after[6]
            norm = math.sqrt(sx * sx + sy * sy)
            bis.append((sx, sy, sx / norm, sy / norm) if norm > 0 else
                       (sx, sy, before[5], before[6]))
        self._bisectors = tuple(bis)
        self._A = np.array(verts)
        self._E = np.array([(e[2], e[3]) for e in edges])
        self._inv_L2 = np.array([e[4] for e in edges])
        self._N = np.array([(e[5], e[6]) for e in edges])
        self._B = np.array([(b[0], b[1]) for b in bis])
        self._Bu = np.array([(b[2], b[3]) for b in bis])

    def _nearest(self, x, y):
        """(polygon-signed distance, outward-of-polygon normal, edge index, t) of the nearest
        feature; the first of equally near features in vertex order wins."""
        best = math.inf
        bi, bt = 0, 0.0
        for i, (ax, ay, ex, ey, inv_l2, _nx, _ny, _length) in enumerate(self._edges):
            rx, ry = x - ax, y - ay
            t = (rx * ex + ry * ey) * inv_l2
            if t < 0.0:
                t = 0.0
            elif t > 1.0:
                t = 1.0
            dx, dy = rx - t * ex, ry - t * ey
            d2 = dx * dx + dy * dy
            if d2 < best:
                best, bi, bt = d2, i, t
        ax, ay, ex, ey, _inv, nx, ny, _length = self._edges[bi]
        if 0.0 < bt < 1.0:
            return (x - ax) * nx + (y - ay) * ny, nx, ny, bi, bt
        j = bi if bt == 0.0 else (bi + 1) % len(self._edges)
        vx, vy = self.vertices_m[j]
        dx, dy = x - vx, y - vy
        d = math.sqrt(best)
        sx, sy, ux, uy = self._bisectors[j]
        if d == 0.0:
            return 0.0, ux, uy, bi, bt
        sign = 1.0 if dx * sx + dy * sy >= 0.0 else -1.0
        return sign * d, sign * dx / d, sign * dy / d, bi, bt

    def evaluate(self, x, y):
        g, nx, ny, _i, _t = self._nearest(x, y)
        s = self._s
        delta = -s * g
        return (delta if delta > 0.0 else 0.0), s * nx, s * ny

    def gap(self, x, y):
        return self._s * self._nearest(x, y)[0]

    def _features(self, xy):
        """Vectorized `_nearest`: (g_poly, normal_poly (n,2), edge index, t)."""
        x, y = xy[:, 0:1], xy[:, 1:2]
        A, E = self._A, self._E
        rx, ry = x - A[:, 0], y - A[:, 1]
        t = (rx * E[:, 0] + ry * E[:, 1]) * self._inv_L2
        t = np.clip(t, 0.0, 1.0)
        dx, dy = rx - t * E[:, 0], ry - t * E[:, 1]
        d2 = dx * dx + dy * dy
        idx = np.argmin(d2, axis=1)
        rows = np.arange(len(xy))
        tb = t[rows, idx]
        best = d2[rows, idx]
        m = len(A)
        edge = (tb > 0.0) & (tb < 1.0)
        N = self._N[idx]
        g_edge = rx[rows, idx] * N[:, 0] + ry[rows, idx] * N[:, 1]
        j = np.where(tb == 0.0, idx, (idx + 1) % m)
        vx, vy = x[:, 0] - A[j, 0], y[:, 0] - A[j, 1]
        d = np.sqrt(best)
        sign = np.where(vx * self._B[j, 0] + vy * self._B[j, 1] >= 0.0, 1.0, -1.0)
        safe = np.where(d > 0.0, d, 1.0)
        nvx = np.where(d > 0.0, sign * vx / safe, self._Bu[j, 0])
        nvy = np.where(d > 0.0, sign * vy / safe, self._Bu[j, 1])
        g = np.where(edge, g_edge, np.where(d > 0.0, sign * d, 0.0))
        n = np.column_stack((np.where(edge, N[:, 0], nvx), np.where(edge, N[:, 1], nvy)))
        return g, n, idx, tb

    def _field(self, xy):
        g, n, _idx, _t = self._features(xy)
        return self._s * g, self._s * n

    @property
    def _ccw_sign(self):
        return self._s

    def arc_length(self, xy, unwrap=True):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        _g, _n, idx, t = self._features(xy)
        lengths = np.array([e[7] for e in self._edges])
        s = np.asarray(self._cum[:-1])[idx] + t * lengths[idx]
        if unwrap and len(s) > 1:
            p = self.perimeter_m
            s = np.unwrap(s, period=p)
        return s

    def surface_point(self, s, sense="ccw"):
        sign = _sense_sign(sense)
        p = self.perimeter_m
        s = s % p
        cum = self._cum
        i = 0
        while i + 1 < len(self._edges) and cum[i + 1] <= s:
            i += 1
        ax, ay, ex, ey, _inv, nx, ny, length = self._edges[i]
        u = (s - cum[i]) / length
        return (ax + u * ex, ay + u * ey, sign * ex / length, sign * ey / length,
                self._s * nx, self._s * ny)


_CLASSES: dict[str, type[Plane | Circle | Polygon]] = {"plane": Plane, "circle": Circle, "polygon": Polygon}


def make_wall(section: Any) -> Wall:
    """The wall a `[wall]` section (a namespace or a dict) describes; `kind` defaults to "plane".

    Raises:
      ValueError: an unknown kind or bad geometry; the message names the key ('wall.KEY').
    """
    kind = _get(section, "kind", "plane") or "plane"
    if kind not in _CLASSES:
        raise ValueError(f"'wall.kind' must be one of {', '.join(KINDS)}, got {kind!r}")
    return _CLASSES[kind].from_section(section)


def check_start(walls, start_m, key: str = "operator.start_m") -> None:
    """Raises ValueError naming `key` when the start lies inside (or on) any of `walls`."""
    x, y = float(start_m[0]), float(start_m[1])
    for wall in ([walls] if isinstance(walls, Wall) else walls):
        if wall.contains(x, y):
            raise ValueError(f"'{key}' is inside the wall ({wall.kind}; [{x:g}, {y:g}] is "
                             f"{max(0.0, -wall.gap(x, y)):.4g} m deep); start in free space")
