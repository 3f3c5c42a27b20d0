"""The run cache (`Context`): runs each scenario variant once and keeps its summary, and the
overrides that build the robustness variants.
"""

from __future__ import annotations

from typing import Any, Callable
import hashlib
import math

import numpy as np

from passive_haptic import resources
from passive_haptic.config import Scenario
from passive_haptic.sim.resolution import load  # validated and resolved (the model's [device] values)
from passive_haptic.sim.runner import RunResult, run_scenario
from passive_haptic_lab.reproduction.criteria import (
    BEYOND_RANGE,
    PATH_LENGTH_M,
    ROBUSTNESS_RANGE,
    ROBUSTNESS_UNITS,
    SEEDS,
)
from passive_haptic_lab.reproduction.measures import summarize
from passive_haptic_lab.reproduction.results import SeedCount


SCENARIO_DIR = resources.scenarios_dir()

# --------------------------------------------------------------------------------------------
# Running scenarios


def load_shipped(name: str) -> Scenario:
    """A shipped scenario by name (`scenarios/<name>.toml`)."""
    return load(SCENARIO_DIR / f"{name}.toml")


def rotate(vec, degrees: float) -> list[float]:
    """`vec` rotated counter-clockwise by `degrees` (for wall-orientation variants)."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return [c * vec[0] - s * vec[1], s * vec[0] + c * vec[1]]


def plain_wall_overrides(
    speed_m_per_s: float | None = None,
    depth_m: float | None = None,
    max_force_N: float | None = None,
    wall_rotation_deg: float = 0.0,
    base: Scenario | None = None,
) -> dict:
    """Overrides of the plain-wall scenario for one point of the robustness range.

    The run lasts long enough to cover PATH_LENGTH_M at the given speed; a rotated wall pivots
    about the surface point under the handle's start, and the slide direction turns with it.
    """
    base = base or load_shipped("plain_wall_50hz")
    out: dict[str, Any] = {}
    if speed_m_per_s is not None:
        out["operator.speed_m_per_s"] = speed_m_per_s
        out["duration_s"] = max(base.duration_s, round(PATH_LENGTH_M / speed_m_per_s + 0.2, 2))
    if depth_m is not None:
        out["operator.depth_m"] = depth_m
    if max_force_N is not None:
        out["operator.max_force_N"] = max_force_N
    if wall_rotation_deg:
        sx, sy = base.operator.start_m
        nx, ny = base.wall.normal
        px, py = base.wall.point_m
        gap = (sx - px) * nx + (sy - py) * ny
        out["wall.point_m"] = [sx - gap * nx, sy - gap * ny]
        out["wall.normal"] = rotate(base.wall.normal, wall_rotation_deg)
        out["operator.direction"] = rotate(base.operator.direction, wall_rotation_deg)
    return out


def robustness_variants(beyond: bool = False) -> list[tuple[str, dict]]:
    """(label, overrides) for each end of each robustness parameter, plus the nominal run.

    Args:
      beyond: also the BEYOND_RANGE points (labelled "(beyond range)").
    """
    variants: list[tuple[str, dict]] = [("nominal", {})]
    for key, ends in ROBUSTNESS_RANGE.items():
        for end in ends:
            label = f"{key} = {end:g} {ROBUSTNESS_UNITS[key]}"
            point: dict[str, Any] = {key: end}  # one keyword of plain_wall_overrides
            variants.append((label, plain_wall_overrides(**point)))
    if beyond:
        for key, ends in BEYOND_RANGE.items():
            for end in ends:
                label = f"{key} = {end:g} {ROBUSTNESS_UNITS[key]} (beyond range)"
                point = {key: end}
                variants.append((label, plain_wall_overrides(**point)))
    return variants


class Context:
    """Runs scenarios once each and keeps what the claims need.

    Args:
      duration_s: if set, every plain-wall run is shortened to this (tests use short runs).
      progress: called with a message before each new run (stderr progress).
      keep: how many full results (with recordings) to keep; summaries are always kept.
      seeds: the noise seeds the claims repeat their noisy checks over (default SEEDS).
      base_overrides: applied to every run beneath its own overrides (e.g.
        {"device.brake_friction_row": "soft"}: the whole reproduction on another instrument).
    """

    def __init__(
        self,
        duration_s: float | None = None,
        progress: Callable[[str], None] | None = None,
        keep: int = 24,
        seeds: tuple[int, ...] = SEEDS,
        base_overrides: dict | None = None,
    ):
        if not seeds:
            raise ValueError("Context: at least one noise seed is needed")
        self.duration_s = duration_s
        self.progress = progress
        self.keep = keep
        self.seeds = tuple(seeds)
        self.base_overrides = dict(base_overrides or {})
        self._shipped_seed: dict = {}
        self._results: dict = {}
        self._summaries: dict = {}
        self.run_count = 0
        self.sim_time_s = 0.0
        self.wall_time_s = 0.0
        self.scenario_sha256: dict[str, str | None] = {}  # every scenario file run, for the report

    def note_scenario(self, name: str, scenario: Scenario) -> None:
        """Records that a run of the report uses scenario `name` (its file's SHA-256)."""
        self.scenario_sha256.setdefault(name, scenario.source_sha256)

    def _key(self, name, controller, overrides):
        overrides = self._normal(name, overrides)
        return (name, controller, tuple(sorted((k, repr(v)) for k, v in overrides.items())))

    def _normal(self, name: str, overrides: dict | None) -> dict:
        """`overrides` without a `seed` equal to the shipped scenario's (the same run)."""
        overrides = dict(overrides or {})
        if "seed" in overrides:
            if name not in self._shipped_seed:
                self._shipped_seed[name] = load_shipped(name).seed
            if overrides["seed"] == self._shipped_seed[name]:
                del overrides["seed"]
        return overrides

    def scenario(self, name: str, overrides: dict | None = None) -> Scenario:
        overrides = self._normal(name, overrides)
        if self.duration_s is not None and name.startswith("plain_wall"):
            overrides.setdefault("duration_s", self.duration_s)
            overrides["duration_s"] = min(overrides["duration_s"], self.duration_s)
        scenario = load_shipped(name)
        overrides = {**self.base_overrides, **overrides}
        self.note_scenario(name, scenario)
        return scenario.with_overrides(overrides) if overrides else scenario

    def result(self, name: str, controller: str, overrides: dict | None = None) -> RunResult:
        """The full result of one run (recording included), run now or taken from the cache."""
        overrides = self._normal(name, overrides)
        key = self._key(name, controller, overrides)
        if key in self._results:
            return self._results[key]
        scenario = self.scenario(name, overrides)
        if self.progress is not None:
            what = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "defaults"
            self.progress(f"run {self.run_count + 1}: {name} {controller} ({what})")
        result = run_scenario(scenario, controller=controller)
        if not result.completed:  # Ctrl-C inside the run: stop the whole reproduction
            raise KeyboardInterrupt
        self.run_count += 1
        self.sim_time_s += result.metrics["sim_time_s"]
        self.wall_time_s += result.metrics["wall_time_s"]
        if len(self._results) >= self.keep:
            self._results.pop(next(iter(self._results)))
        self._results[key] = result
        summary = summarize(result)
        summary["fingerprint"] = fingerprint(result)
        self._summaries[key] = summary
        return result

    def summary(self, name: str, controller: str, overrides: dict | None = None) -> dict:
        """Metrics plus the derived figures of `summarize`, for one run (cached)."""
        key = self._key(name, controller, overrides or {})
        if key not in self._summaries:
            self.result(name, controller, overrides)
        return self._summaries[key]

    def seed_summaries(self, name: str, controller: str, overrides: dict | None = None) -> list[dict]:
        """`summary` of the run for each of `self.seeds` (the seed overrides the scenario's)."""
        return [self.summary(name, controller, seeded(overrides, seed)) for seed in self.seeds]

    def over_seeds(self, check: Callable[..., bool], runs: list[tuple[str, str, dict]]) -> SeedCount:
        """For how many seeds `check(*summaries)` holds, `runs` = (scenario, controller,
        overrides) made once per seed (the summaries passed in that order)."""
        per_seed = [[self.summary(n, c, seeded(o, seed)) for n, c, o in runs] for seed in self.seeds]
        k = sum(bool(check(*summaries)) for summaries in per_seed)
        identical = all(
            len({summaries[i]["fingerprint"] for summaries in per_seed}) == 1 for i in range(len(runs))
        )
        return SeedCount(k, len(self.seeds), identical)

    def seeds_for(
        self, check: Callable[[dict], bool], name: str, controller: str, overrides: dict | None = None
    ) -> SeedCount:
        """`over_seeds` for a check on one run."""
        return self.over_seeds(check, [(name, controller, dict(overrides or {}))])


# Sensor readings: the only recorded signals the noise reaches directly (left out of fingerprints).
READINGS = ("hand_force_meas_N", "handle_pos_meas_m", "handle_vel_est_m_per_s", "shaft_rate_est_rad_per_s")


def fingerprint(result: RunResult) -> str:
    """A hash of the recording without the sensor readings: two runs with the same fingerprint
    moved, commanded and measured the same (the noise did not reach them)."""
    rec = result.recording
    h = hashlib.sha1()
    for name in rec.names():
        if name not in READINGS:
            h.update(np.ascontiguousarray(rec[name]).tobytes())
    return h.hexdigest()


def seeded(overrides: dict | None, seed: int) -> dict:
    """`overrides` with the noise seed set."""
    return {**(overrides or {}), "seed": seed}
