"""The scripted hand of a scenario: every operator kind behind one `make`.

`operators` holds the plane-wall hands (`slide`, `pullout`, `profile`), `surface_operators` the
hands that follow any wall kind (`contour`) or play a recording (`replay`).
"""

from __future__ import annotations

import pathlib
from typing import TYPE_CHECKING

from passive_haptic.world import operators, surface_operators, walls
from passive_haptic.world.surface_operators import (  # noqa: F401  (re-exported)
    path_leaves_workspace,
    reference_of,
    workspace_message,
)

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


def make(scenario: Scenario, wall: walls.Wall | None = None):
    """The operator of `scenario`: an object with `force(t, x, y, vx, vy) -> (fx, fy)`.

    Args:
      scenario: a validated scenario.
      wall: the scenario's wall object (`walls.make_wall(scenario.wall)` when None).

    Raises:
      ValueError: a replay file that cannot be read (the message names file, line, column).
    """
    kind = scenario.operator.kind
    if kind in operators.KINDS:
        return operators.KINDS[kind](scenario.operator, scenario.wall)
    wall = wall if wall is not None else walls.make_wall(scenario.wall)
    source = pathlib.Path(scenario.source)
    base_dir = source.parent if source.suffix == ".toml" else pathlib.Path.cwd()
    return surface_operators.make(scenario.operator, wall, base_dir)
