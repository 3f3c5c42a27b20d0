"""What one tick hands on: the named context of its first half (`TickContext`, what the
dm_env environment observes) and a whole run's saved state (`Snapshot`, `Core.snapshot`)."""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple

import numpy as np


class TickContext(NamedTuple):
    """What the first half of a tick computed (`Core.begin_tick`), for its second half and
    for an agent choosing α (the dm_env environment)."""

    t: float
    q1: float
    q2: float
    x: float
    y: float
    vx: float
    vy: float
    jx: list
    jy: list
    true_rates: list
    qm1: float
    qm2: float
    xm: float
    ym: float
    we: list
    vex: float
    vey: float
    rx: list
    ry: list
    fhx: float
    fhy: float
    fmx: float
    fmy: float
    region: float
    fcx: float
    fcy: float
    dfx: float
    dfy: float
    tau_out: list


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """A run's whole state at a tick boundary (`Core.snapshot`)."""

    scalars: dict
    lists: dict
    mujoco_state: np.ndarray
    frictionloss: np.ndarray
    objects: Any  # deep copies of the controller state, estimators, operator, control state
