"""The runner: a scenario in, a `RunResult` (metrics and recorded signals) out.

`run_scenario` is a loop over `passive_haptic.Simulation` (`sim/simulation.py`), whose tick is
written once for every device (`sim/core.py`): chunks of `chunk_ticks` ticks, each checked for
non-finite rows, handed to `on_chunk` (live traces) and reported to `progress`; Ctrl-C stops
the run cleanly with what it reached.
"""

from __future__ import annotations

from typing import Callable

import mujoco
import numpy as np

from passive_haptic.errors import SimulationError
from passive_haptic.config import Scenario
from passive_haptic.sim.substeps import BAD_STATE_WARNINGS as _BAD_STATE_WARNINGS  # noqa: F401
from passive_haptic.sim.substeps import DIVERGENCE_SPEED_M_PER_S  # noqa: F401 (re-exported)
from passive_haptic.sim.substeps import warning_names as _warning_names  # noqa: F401
from passive_haptic.sim.recording import Recording
from passive_haptic.sim.setup import initial_joint_angles, make_controller  # noqa: F401
from passive_haptic.sim.simulation import RunResult, Simulation


def run_scenario(
    scenario: Scenario,
    controller: str | None = None,
    progress: Callable[[float], None] | None = None,
    on_chunk: Callable[[Recording, int, int], None] | None = None,
    chunk_ticks: int = 250,
) -> RunResult:
    """Runs one scenario headless.

    Args:
      scenario: a validated scenario (`passive_haptic.load_scenario`; resolved here if it is not).
      controller: a controller name overriding `[controller] kind`.
      progress: called with the fraction done, every `chunk_ticks` ticks.
      on_chunk: called with (recording, first_row, end_row) every `chunk_ticks` ticks and at
        the end (live trace streaming).
      chunk_ticks: ticks between callbacks.

    Returns:
      RunResult. Ctrl-C stops the run cleanly: completed = False, the signals up to then kept.

    Raises:
      ScenarioError: unknown controller.
      SimulationError: NaN, divergence or a MuJoCo warning, with the time and state.
    """
    sim = Simulation(scenario, controller)
    rec, n_ticks = sim.recording, sim.scenario.n_ticks
    completed, last_chunk = True, 0
    try:
        while not sim.done:
            sim.step(chunk_ticks)
            last_chunk = end_chunk(rec, last_chunk, sim.tick, n_ticks, on_chunk, progress)
    except KeyboardInterrupt:
        completed = False
    d = sim.data
    _check_all_warnings(d, rec.n * sim.scenario.control_period_s)
    _check_finite(rec, last_chunk, rec.n)
    if on_chunk is not None and rec.n > last_chunk:
        on_chunk(rec, last_chunk, rec.n)
    return sim.result(completed=completed and sim.done)


def end_chunk(rec: Recording, start: int, end: int, n_ticks: int, on_chunk, progress) -> int:
    """Closes the chunk of ticks [start, end) (every `chunk_ticks`, shared by both loops): checks
    its rows are finite, hands it to `on_chunk`, reports progress. Returns `end`."""
    rec.n = end
    _check_finite(rec, start, end)
    if on_chunk is not None:
        on_chunk(rec, start, end)
    if progress is not None:
        progress(end / n_ticks)
    return end


def _check_finite(rec: Recording, start: int, end: int) -> None:
    """Raises SimulationError at the first recorded tick in [start, end) holding a NaN or inf.

    A NaN brake command or desired force would not stop the physics (MuJoCo ignores a NaN
    frictionloss: the brake silently releases), so the recorded rows are scanned once per
    chunk and the fault is reported with the time of the row it first appears in.
    """
    rows = rec.table[start:end]
    bad = ~np.isfinite(rows)
    if not bad.any():
        return
    i, col = (int(v) for v in np.argwhere(bad)[0])
    columns = rec.columns
    name = next(
        n for n, c in columns.items() if (col == c if isinstance(c, int) else c.start <= col < c.stop)
    )
    row = rows[i]
    q, cmd = row[columns["q_rad"]], row[columns["brake_command_N_m"]]
    rec.n = start + i
    raise SimulationError(
        f"non-finite {name} (NaN or inf)",
        float(row[columns["t_s"]]),
        f"tick {start + i}, q = ({q[0]:.4f}, {q[1]:.4f}) rad, alpha = "
        f"{row[columns['alpha']]:.4g}, brake commands = "
        f"({', '.join(f'{c:.3g}' for c in cmd)}) N·m",
    )


def _check_all_warnings(d, t):
    for i, w in enumerate(d.warning):
        if w.number:
            name = mujoco.mjtWarning(i).name
            raise SimulationError(f"MuJoCo warning {name} (x{w.number}, last info {w.lastinfo})", t)
