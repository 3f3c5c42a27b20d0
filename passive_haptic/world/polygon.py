"""The `polygon` wall: a simple polygon, an obstacle (`side = "outside"`) or a box or channel
the handle stays in (`"inside"`); conventions (nearest feature, ties, corners) in `walls`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from passive_haptic.world.polygon_checks import cross as _cross
from passive_haptic.world.polygon_checks import segments_intersect as _segments_intersect
from passive_haptic.world.wall_base import (
    _DEFAULTS,
    _REPEAT_TOLERANCE_M,
    Wall,
    _get,
    _sense_sign,
    _vec2,
)
from passive_haptic.config.schema import WALL_SIDES as SIDES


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
        return cls(
            vertices_m=_get(section, "vertices_m", _DEFAULTS["vertices_m"]),
            side=_get(section, "side", "outside"),
            **cls._common(section),
        )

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
                    raise ValueError(
                        f"'wall.{key}': vertices {i} and {j} repeat the point "
                        f"[{verts[i][0]:g}, {verts[i][1]:g}]"
                    )
        for i in range(n):
            for j in range(i + 1, n):
                a, b = verts[i], verts[(i + 1) % n]
                c, d = verts[j], verts[(j + 1) % n]
                adjacent = j == i + 1 or (i == 0 and j == n - 1)
                if adjacent:
                    # Adjacent edges share one vertex; they may only meet there (no fold-back).
                    shared, p, q = (b, a, d) if j == i + 1 else (a, b, c)
                    if (
                        _cross(shared, p, q) == 0.0
                        and (p[0] - shared[0]) * (q[0] - shared[0]) + (p[1] - shared[1]) * (q[1] - shared[1])
                        > 0.0
                    ):
                        raise ValueError(
                            f"'wall.{key}' is not simple: edges {i} and {j} "
                            "overlap (the outline folds back on itself)"
                        )
                elif _segments_intersect(a, b, c, d):
                    raise ValueError(
                        f"'wall.{key}' is not simple: edge {i} "
                        f"(vertex {i} to {(i + 1) % n}) crosses edge {j} "
                        f"(vertex {j} to {(j + 1) % n})"
                    )
        area2 = sum(
            verts[i][0] * verts[(i + 1) % n][1] - verts[(i + 1) % n][0] * verts[i][1] for i in range(n)
        )
        if area2 <= 0.0:
            raise ValueError(
                f"'wall.{key}' must be counter-clockwise (signed area "
                f"{area2 / 2:.4g} m² ≤ 0); reverse the vertex order"
            )
        if self.side not in SIDES:
            raise ValueError(f'\'wall.side\' must be "outside" or "inside", got {self.side!r}')
        self.vertices_m = verts
        self._s = 1.0 if self.side == "outside" else -1.0
        edges, cum = [], [0.0]
        for i in range(n):
            ax, ay = verts[i]
            bx, by = verts[(i + 1) % n]
            ex, ey = bx - ax, by - ay
            length = math.sqrt(ex * ex + ey * ey)
            # Edge tuple: start, direction, 1/|e|², polygon-outward unit normal, |e|.
            edges.append((ax, ay, ex, ey, 1.0 / (ex * ex + ey * ey), ey / length, -ex / length, length))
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
            bis.append((sx, sy, sx / norm, sy / norm) if norm > 0 else (sx, sy, before[5], before[6]))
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
        return (ax + u * ex, ay + u * ey, sign * ex / length, sign * ey / length, self._s * nx, self._s * ny)
