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

`Plane` and `Circle` are here, `Polygon` in `world.polygon`, their common base `Wall` (the
`[wall]` keys and the force law) in `world.wall_base`; all are importable from here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from passive_haptic.world.polygon import Polygon  # noqa: F401 (re-exported)
from passive_haptic.world.wall_base import (  # noqa: F401 (Wall and the readers re-exported)
    _DEFAULTS,
    _REPEAT_TOLERANCE_M,
    Wall,
    _finite,
    _get,
    _sense_sign,
    _vec2,
)
from passive_haptic.config.schema import WALL_KINDS as KINDS, WALL_SIDES as SIDES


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
        return cls(
            point_m=_get(section, "point_m", (0.0, 0.225)),
            normal=_get(section, "normal", (0.0, -1.0)),
            **cls._common(section),
        )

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
        return cls(
            center_m=_get(section, "center_m", _DEFAULTS["center_m"]),
            radius_m=_get(section, "radius_m", _DEFAULTS["radius_m"]),
            side=_get(section, "side", "outside"),
            **cls._common(section),
        )

    def _validate_geometry(self) -> None:
        self.center_m = _vec2(self.center_m, "center_m")
        self.radius_m = _finite(self.radius_m, "radius_m")
        if self.radius_m <= 0.0:
            raise ValueError(f"'wall.radius_m' must be > 0, got {self.radius_m:g}")
        if self.side not in SIDES:
            raise ValueError(f'\'wall.side\' must be "outside" or "inside", got {self.side!r}')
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
        n = np.column_stack((np.where(d > 0.0, s * dx / safe, s), np.where(d > 0.0, s * dy / safe, 0.0)))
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
        return (
            self._cx + self._r * ux,
            self._cy + self._r * uy,
            -sign * uy,
            sign * ux,
            self._s * ux,
            self._s * uy,
        )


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
    for wall in [walls] if isinstance(walls, Wall) else walls:
        if wall.contains(x, y):
            raise ValueError(
                f"'{key}' is inside the wall ({wall.kind}; [{x:g}, {y:g}] is "
                f"{max(0.0, -wall.gap(x, y)):.4g} m deep); start in free space"
            )
