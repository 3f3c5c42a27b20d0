"""Two MuJoCo passes the shipped devices skip because they cannot matter there, each checked to
leave a run the same bit for bit: the collision pass on a device none of whose geoms can collide
(`device.model.skip_collision_if_nothing_collides`), and island discovery on devices that are one
constraint island (`<flag island="disable"/>` in the scene files)."""

import copy
import pathlib

import mujoco
import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.device.model import nothing_collides, skip_collision_if_nothing_collides
from passive_haptic.sim.core import Core
from tests.conftest import SCENARIO_DIR

_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
_ISLAND = int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
THREE_BRAKE_ARM = str(pathlib.Path(__file__).parent / "models" / "three_brake_arm.xml")
RUNS = [
    ("plain_wall_50hz.toml", "direct", {}),
    ("plain_wall_50hz.toml", "indirect_robust", {"device.model": THREE_BRAKE_ARM}),  # a user's device
    ("five_bar_plain_wall.toml", "indirect_robust", {}),
    ("five_bar_pter_plain_wall.toml", "direct", {}),
]

# Two spheres that overlap: contype 1 / conaffinity 1 makes a contact between them.
COLLIDING_SPHERES = """
<mujoco>
  <worldbody>
    <geom name="floor_ball" type="sphere" size="0.1" contype="{floor}" conaffinity="{floor}"/>
    <body name="ball" pos="0 0 0.15">
      <freejoint/>
      <geom name="ball_geom" type="sphere" size="0.1" contype="{ball}" conaffinity="{ball}"/>
    </body>
  </worldbody>
  {pair}
</mujoco>
"""


# A flex sheet resting on a floor: no geom pair can collide (every geom's contype is 0), but the
# flex collides with the floor by its own contype.
FLEX_ON_FLOOR = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" contype="0" conaffinity="1"/>
    <flexcomp name="sheet" type="grid" count="3 3 1" spacing="0.1 0.1 0.1" pos="0 0 0.005" dim="2"
              radius="0.01">
      <contact contype="1" conaffinity="0"/>
      <edge equality="true"/>
    </flexcomp>
  </worldbody>
</mujoco>
"""


def _spheres(floor=1, ball=1, pair=""):
    return mujoco.MjModel.from_xml_string(COLLIDING_SPHERES.format(floor=floor, ball=ball, pair=pair))


def test_spheres_that_can_collide_keep_their_contacts():
    model = _spheres()
    assert not skip_collision_if_nothing_collides(model)
    assert not model.opt.disableflags & _CONTACT
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 1


def test_an_explicit_pair_keeps_contacts_though_contype_is_zero():
    pair = '<contact><pair geom1="floor_ball" geom2="ball_geom"/></contact>'
    model = _spheres(floor=0, ball=0, pair=pair)
    assert not nothing_collides(model)
    assert not skip_collision_if_nothing_collides(model)


def test_a_flex_that_collides_keeps_contacts_though_no_geom_pair_can():
    model = mujoco.MjModel.from_xml_string(FLEX_ON_FLOOR)
    assert not model.geom_contype.any()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon > 0
    assert not skip_collision_if_nothing_collides(model)
    assert not model.opt.disableflags & _CONTACT


def test_geoms_with_zero_contype_are_skipped_and_make_no_contact_either_way():
    model = _spheres(floor=0, ball=0)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0  # nothing collides with the collision pass on
    assert skip_collision_if_nothing_collides(model)
    assert model.opt.disableflags & _CONTACT


def _equal_runs(path, kind, edit, overrides=None):
    """Runs the scenario twice for 0.5 s, the second with `edit(model)` applied; asserts the
    recordings are equal bit for bit."""
    scenario = ph.load_scenario(SCENARIO_DIR / path).with_overrides({"duration_s": 0.5, **(overrides or {})})
    shipped, edited = Core(scenario, kind), Core(scenario, kind)
    edit(edited.model)
    shipped.advance(10**6)
    edited.advance(10**6)
    a, b = shipped.recording.table, edited.recording.table
    assert a.shape == b.shape
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    assert shipped.data.time == edited.data.time
    return shipped


@pytest.mark.parametrize("path, kind, overrides", RUNS)
def test_a_run_without_the_collision_pass_is_the_same_bit_for_bit(path, kind, overrides):
    def with_collision(model):
        model.opt.disableflags &= ~_CONTACT

    run = _equal_runs(path, kind, with_collision, overrides)
    assert run.model.opt.disableflags & _CONTACT  # the shipped devices have no collider


@pytest.mark.parametrize("path, kind, overrides", RUNS)
def test_a_run_without_island_discovery_is_the_same_bit_for_bit(path, kind, overrides):
    def toggle_islands(model):  # on for the shipped scenes (which turn it off), off for the user's
        model.opt.disableflags ^= _ISLAND

    run = _equal_runs(path, kind, toggle_islands, overrides)
    shipped_scene = not overrides
    assert bool(run.model.opt.disableflags & _ISLAND) == shipped_scene  # only the scene files set it
    run.model.opt.disableflags &= ~_ISLAND
    data = copy.copy(run.data)  # the run's last state, its brake rows active
    mujoco.mj_forward(run.model, data)
    assert data.nefc > 0
    assert data.nisland == 1  # why discovery may be off: every row is in one island
