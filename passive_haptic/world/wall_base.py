"""The wall kinds' common part: the `[wall]` keys, their validation and the desired-force
law (`Wall`), and the small readers the kinds share. The conventions are in `walls`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from passive_haptic.config.schema import WALL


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

    def __init__(
        self,
        stiffness_N_per_m: float = 1.0e7,
        update_rate_hz: float = 50.0,
        damping_N_s_per_m: float = 0.0,
        friction_coefficient: float = 0.0,
        friction_regularization_m_per_s: float = 1e-3,
    ):
        self.stiffness_N_per_m = stiffness_N_per_m
        self.update_rate_hz = update_rate_hz
        self.damping_N_s_per_m = damping_N_s_per_m
        self.friction_coefficient = friction_coefficient
        self.friction_regularization_m_per_s = friction_regularization_m_per_s

    @staticmethod
    def _common(section: Any) -> dict:
        out = {
            "stiffness_N_per_m": _get(section, "stiffness_N_per_m", 1.0e7),
            "update_rate_hz": _get(section, "update_rate_hz", 50.0),
        }
        for name in ("damping_N_s_per_m", "friction_coefficient", "friction_regularization_m_per_s"):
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
    raise ValueError(f'\'operator.sense\' must be "ccw" or "cw", got {sense!r}')
