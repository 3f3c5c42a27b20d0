"""`passive_haptic.Simulation`: a run you step yourself (SPEC §9).

    sim = ph.Simulation(ph.load_scenario("plain_wall_50hz"), controller="direct")
    sim.step(500)                 # 0.5 s
    saved = sim.snapshot()        # the whole run state
    sim.step(100)
    sim.restore(saved)            # back at 0.5 s; what follows repeats bit for bit
    result = sim.result()         # a RunResult of what ran (metrics, recording)

`run_scenario` is a loop over it (`passive_haptic.sim.runner`).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import mujoco

from passive_haptic.analysis import metrics
from passive_haptic.device.model import Physics, named_physics
from passive_haptic.config import Scenario
from passive_haptic.sim import resolution
from passive_haptic.sim.core import Core, Snapshot
from passive_haptic.sim.recording import Recording


@dataclasses.dataclass
class RunResult:
    """What a run gives back.

    Attributes:
      scenario: the scenario that ran (controller kind as run).
      controller: the controller name.
      metrics: the metrics (`analysis/metric_registry.py`, plus `completed`).
      recording: the signals, `result.recording["alpha"]` etc.
      completed: False if interrupted (the recording holds what was reached).
      physics: the final physics (for inspection), named, a property over `data`.
      data: the run's final MuJoCo data (its `model` the run's own), picklable.
    """

    scenario: Scenario
    controller: str
    metrics: dict[str, Any]
    recording: Recording
    completed: bool
    data: mujoco.MjData = dataclasses.field(repr=False)
    _named: Physics | None = dataclasses.field(default=None, init=False, repr=False, compare=False)

    @property
    def physics(self) -> Physics:
        """The run's final model and data, named (built on first use: `Core.physics`)."""
        if self._named is None:
            self._named = named_physics(self.data)
        return self._named


class Simulation:
    """A re-entrant run of one scenario under one controller.

    Args:
      scenario: a validated scenario (`passive_haptic.load_scenario`).
      controller: a controller name overriding `[controller] kind`.

    Raises:
      ScenarioError: an unknown controller, a device that does not compile, a start out of reach.
    """

    def __init__(self, scenario: Scenario, controller: str | None = None):
        self._core = Core(resolution.resolve(scenario), controller)
        self._wall_time_s = 0.0

    @property
    def scenario(self) -> Scenario:
        return self._core.scenario

    @property
    def physics(self) -> Physics:
        """The run's own dm_control Physics (named access: `physics.named.data.qpos['j1']`)."""
        return self._core.physics

    @property
    def data(self) -> mujoco.MjData:
        """The run's raw MuJoCo data (what the tick steps)."""
        return self._core.data

    @property
    def recording(self) -> Recording:
        return self._core.recording

    @property
    def tick(self) -> int:
        """Ticks done (the next tick's index)."""
        return self._core.k

    @property
    def t_s(self) -> float:
        """Simulated time done."""
        return self._core.k * self.scenario.control_period_s

    @property
    def done(self) -> bool:
        return self._core.k >= self.scenario.n_ticks

    def step(self, ticks: int = 1) -> int:
        """Runs up to `ticks` control ticks (fewer at the end of the run); returns the ticks run.

        Raises:
          SimulationError: NaN, divergence or a MuJoCo warning, with the time and the state.
        """
        started = time.perf_counter()
        try:
            return self._core.advance(ticks)
        finally:
            self._wall_time_s += time.perf_counter() - started

    def snapshot(self) -> Snapshot:
        """The whole run state at this tick (physics, brake lag, sensors and filters, estimator,
        virtual-environment hold, controller, observers, operator)."""
        return self._core.snapshot()

    def restore(self, snapshot: Snapshot) -> None:
        """Back to a snapshot of this run; the run continues bit for bit from there."""
        self._core.restore(snapshot)

    def result(self, completed: bool | None = None) -> RunResult:
        """A `RunResult` of the ticks run so far.

        Args:
          completed: whether the run finished (default: all its ticks ran).
        """
        core = self._core
        done = self.done if completed is None else completed
        values = metrics.compute(core.recording, core.scenario)
        values["sim_time_s"] = core.recording.n * core.scenario.control_period_s
        values["wall_time_s"] = self._wall_time_s
        values["completed"] = done
        return RunResult(
            core.scenario, core.scenario.controller.kind, values, core.recording, done, core.data
        )
