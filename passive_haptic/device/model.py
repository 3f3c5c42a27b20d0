"""Building the device model: MJCF through `dm_control.mjcf`, overrides as tree edits.

The MJCF file is the single source of the geometry and of the coupling matrix C (the fixed
tendons' joint coefficients); `DeviceGeometry.from_model` reads them back from the compiled model.
"""

from __future__ import annotations

import collections
import copy
import pathlib
import os
from typing import TYPE_CHECKING

os.environ.setdefault("MUJOCO_GL", "disabled")  # nothing renders; keeps dm_control quiet

import mujoco
import numpy as np
from dm_control import mjcf
from dm_control.mujoco import wrapper

from passive_haptic.errors import ScenarioError

from passive_haptic.device import kinematics
from passive_haptic.device.arm_2r import BRAKES, JOINTS, DeviceGeometry  # noqa: F401 (re-exported)

if TYPE_CHECKING:
    from passive_haptic.config import Scenario


class Physics(mjcf.Physics):
    """The device's physics, with its quantities by name.

    `physics.named.data.qpos['j1']`, `physics.named.model.tendon_frictionloss['brake2']`, ...
    plus a few derived, named quantities for setup and analysis (never used in the 1 kHz loop,
    which works on the raw `mujoco` structs).
    """

    def handle_position(self) -> np.ndarray:
        """Handle position in the x-y plane, m."""
        return self.named.data.site_xpos["handle"][:2].copy()

    def brake_angles(self) -> np.ndarray:
        """Brake shaft angles θB = C q, rad."""
        return np.array([self.named.data.ten_length[b] for b in BRAKES])

    def set_joint_angles(self, q: np.ndarray) -> None:
        for name, value in zip(JOINTS, q):
            self.named.data.qpos[name] = value
        self.named.data.qvel[list(JOINTS)] = 0.0
        self.forward()


# [device] keys that edit the MJCF tree, and how.
def _set_base(root, v):
    root.find("body", "base").pos = [v[0], v[1], 0.0]


def _set_l1(root, v):
    root.find("geom", "link1_geom").fromto = [0, 0, 0, v, 0, 0]
    root.find("body", "link2").pos = [v, 0, 0]


def _set_l2(root, v):
    root.find("geom", "link2_geom").fromto = [0, 0, 0, v, 0, 0]
    root.find("body", "handle").pos = [v, 0, 0]


def _set_k1(root, v):
    root.find("tendon", "brake1").joint[0].coef = v


def _set_k2(root, v):
    for entry in root.find("tendon", "brake2").joint:
        entry.coef = v


def _set_armature(root, v):
    for name in BRAKES:
        root.find("tendon", name).armature = v


_TREE_EDITS = {
    "base_m": _set_base,
    "link1_length_m": _set_l1,
    "link2_length_m": _set_l2,
    "link1_mass_kg": lambda root, v: setattr(root.find("geom", "link1_geom"), "mass", v),
    "link2_mass_kg": lambda root, v: setattr(root.find("geom", "link2_geom"), "mass", v),
    "handle_mass_kg": lambda root, v: setattr(root.find("geom", "handle_geom"), "mass", v),
    "reduction_ratio_1": _set_k1,
    "reduction_ratio_2": _set_k2,
    "brake_armature_kg_m2": _set_armature,
    "timestep_s": lambda root, v: setattr(root.option, "timestep", v),
    "noslip_iterations": lambda root, v: setattr(root.option, "noslip_iterations", v),
}
_NEEDED = "body base, geom link1_geom, body link2, geom link2_geom, body handle, geom handle_geom, tendons brake1 and brake2"


def _user_device_keys(scenario: Scenario) -> dict:
    """The [device] tree edits of the keys the scenario file itself sets (the model has the rest)."""
    return {name: getattr(scenario.device, name) for name in _TREE_EDITS if name in scenario.device_keys_set}


def build_mjcf(scenario: Scenario) -> mjcf.RootElement:
    """Loads the scenario's MJCF scene and applies the [device] keys the scenario sets.

    Keys the scenario leaves out keep the model file's values.
    """
    return _mjcf_tree(scenario.model_path, _user_device_keys(scenario), scenario.source)


def _mjcf_tree(path: pathlib.Path, edits: dict, source: str) -> mjcf.RootElement:
    try:
        root = mjcf.from_path(str(path))
    except Exception as err:  # mjcf raises many kinds; the message is what matters
        raise ScenarioError(f"{source}: 'device.model': cannot load {path}: {err}") from None
    for name, value in edits.items():
        try:
            _TREE_EDITS[name](root, value)
        except AttributeError:
            if root.find("body", "link1") is None:  # not the arm (e.g. the five-bar)
                raise ScenarioError(
                    f"{source}: 'device.{name}': this key edits the coupled tendon arm's model; "
                    f"{path} is another device: change its dimensions in the model file "
                    "(docs/devices.md)"
                ) from None
            raise ScenarioError(
                f"{source}: 'device.{name}': the model {path} "
                f"lacks an element this key edits (the device needs: {_NEEDED})"
            ) from None
    return root


def model_defaults(path: pathlib.Path, set_values: dict) -> dict:
    """The [device] values of the model at `path` once the keys in `set_values` are applied.

    What a scenario's keys left at "the model's" resolve to; the scenario loader calls this
    while validating (compiled devices are cached, so the run that follows does not compile
    again).
    """
    edits = {name: value for name, value in set_values.items() if name in _TREE_EDITS}
    return model_values(_compiled(path, edits, str(path)).model.ptr)


def model_values(model: mujoco.MjModel) -> dict:
    """The [device] values a compiled model holds (the inverse of the tree edits).

    For a five-bar (`passive_haptic.device.kinematics`) the arm's geometry keys carry its
    nearest analogues, for reports and the arm-only reach heuristics: `base_m` the mid-point of
    the two base joints, link 1/2 the proximal/distal lengths of chain 1, the masses of
    chain 1's bodies, reduction ratios C[0, 0] and C[1, 1]. The five-bar's geometry keys cannot
    be set from a scenario (its tree edits are the arm's): the model file is its source.
    """

    try:
        kind = kinematics.device_kind(model)
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    if kind == kinematics.FIVE_BAR:
        return _five_bar_values(model)
    if kind == kinematics.SERIAL:
        return _serial_values(model)
    try:
        geo = DeviceGeometry.from_model(model)
        mass = {name: float(model.body_mass[model.body(name).id]) for name in ("link1", "link2", "handle")}
        armature = float(model.tendon_armature[model.tendon(BRAKES[0]).id])
    except KeyError as err:
        raise ScenarioError(f"the device model lacks an element ({err}); it needs: {_NEEDED}") from None
    return {
        "base_m": geo.base_m,
        "link1_length_m": geo.link1_m,
        "link2_length_m": geo.link2_m,
        "link1_mass_kg": mass["link1"],
        "link2_mass_kg": mass["link2"],
        "handle_mass_kg": mass["handle"],
        "reduction_ratio_1": float(geo.coupling[0, 0]),
        "reduction_ratio_2": float(geo.coupling[1, 0]),
        "brake_armature_kg_m2": armature,
        "timestep_s": float(model.opt.timestep),
        "noslip_iterations": int(model.opt.noslip_iterations),
    }


def _serial_values(model: mujoco.MjModel) -> dict:
    """A serial device's nearest analogues of the arm's keys (for reports): base = joint j1's
    anchor, link 1 = j1 to j2, link 2 = j2 to the handle site at the reference pose."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    a1, a2 = data.xanchor[model.joint("j1").id][:2], data.xanchor[model.joint("j2").id][:2]
    handle = data.site_xpos[model.site("handle").id][:2]

    C = kinematics.brake_coupling(model)
    bodies = [int(model.jnt_bodyid[model.joint(j).id]) for j in ("j1", "j2")]
    return {
        "base_m": (float(a1[0]), float(a1[1])),
        "link1_length_m": float(np.hypot(*(a2 - a1))),
        "link2_length_m": float(np.hypot(*(handle - a2))),
        "link1_mass_kg": float(model.body_mass[bodies[0]]),
        "link2_mass_kg": float(model.body_mass[bodies[1]]),
        "handle_mass_kg": float(model.body_mass[int(model.site_bodyid[model.site("handle").id])]),
        "reduction_ratio_1": float(C[0, 0]),
        "reduction_ratio_2": float(C[min(1, C.shape[0] - 1), 1]),
        "brake_armature_kg_m2": float(model.tendon_armature[model.tendon("brake1").id]),
        "timestep_s": float(model.opt.timestep),
        "noslip_iterations": int(model.opt.noslip_iterations),
    }


def _five_bar_values(model: mujoco.MjModel) -> dict:
    from passive_haptic.device.five_bar import FiveBarGeometry

    geo = FiveBarGeometry.from_model(model)
    base = geo.base_m.mean(axis=0)
    mass = {name: float(model.body_mass[model.body(name).id]) for name in ("proximal1", "distal1", "handle")}
    return {
        "base_m": (float(base[0]), float(base[1])),
        "link1_length_m": geo.proximal_m[0],
        "link2_length_m": geo.distal_m[0],
        "link1_mass_kg": mass["proximal1"],
        "link2_mass_kg": mass["distal1"],
        "handle_mass_kg": mass["handle"],
        "reduction_ratio_1": float(geo.coupling[0, 0]),
        "reduction_ratio_2": float(geo.coupling[1, 1]),
        "brake_armature_kg_m2": float(model.tendon_armature[model.tendon("brake1").id]),
        "timestep_s": float(model.opt.timestep),
        "noslip_iterations": int(model.opt.noslip_iterations),
    }


def compiled_model(scenario: Scenario) -> mujoco.MjModel:
    """The scenario's compiled device model (cached, shared: read it, never write it)."""
    return _compiled(scenario.model_path, _user_device_keys(scenario), scenario.source).model.ptr


def compiled_kinematics(scenario: Scenario) -> kinematics.Kinematics:
    """The `passive_haptic.device.kinematics.Kinematics` of the scenario's device.

    Raises:
      ValueError: the model is no device the runners know (docs/devices.md).
    """

    return kinematics.for_model(compiled_model(scenario))


_COMPILED: "collections.OrderedDict[tuple, Physics]" = collections.OrderedDict()
_COMPILED_MAX = 16


def build_physics(scenario: Scenario) -> Physics:
    """Compiles the scenario's device into a fresh `Physics` (its own model and data).

    Parsing and compiling through dm_control.mjcf costs ~20 ms, several times a 4 s run's
    control loop, so compiled devices are kept (keyed by the model file, its modification
    time and the [device] section) and each call returns a copy: the runner writes the brake
    torques into the model's tendon_frictionloss, so runs never share a model.
    """
    return named_physics(build_model(scenario)[1])


def build_model(scenario: Scenario) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """`build_physics` as raw MuJoCo structs: a copy of the compiled model (its brake friction
    row set) and fresh data for it, ~1 ms where dm_control's named indexers cost ~6 ms more: a
    run builds those only when something asks for its `physics` (`named_physics`)."""
    template = _compiled(scenario.model_path, _user_device_keys(scenario), scenario.source)
    model = copy.copy(template.model.ptr)  # mj_copyModel
    set_brake_friction_row(model, scenario.device.brake_friction_row)
    return model, mujoco.MjData(model)


def named_physics(data: mujoco.MjData) -> Physics:
    """A `Physics` over existing MuJoCo data and its model (no copy: both stay the ones a run
    steps), for named access: `physics.named.data.qpos['j1']`.

    dm_control's constructor runs `mj_forward` on the data it wraps; every field of `data` is
    put back afterwards (`mj_copyData`), so reading a run's `physics` changes nothing in it."""
    saved = copy.copy(data)  # a full MjData copy (mj_copyData)
    physics = Physics(wrapper.MjData(data))
    mujoco.mj_copyData(data, data.model, saved)
    return physics


# The hard row's time constant, in timesteps. MuJoCo's friction row tracks the reference
# acceleration −b·v with b = 2/(d·timeconst) (d the impedance); at timeconst = 2·dt one step
# removes all of the shaft's velocity, and the solver's regularisation (1 − d = 1e-4, spread over
# the two coupled rows) then overshoots by ~1e-4 of it: a velocity reversal under a brake force,
# +1.8e-9 J of brake work in one step (measured, benchmarks/brake_row.py). With b 1 % below
# dead-beat each step keeps 1 % of the velocity, which dominates the overshoot, so no row
# reverses: the stop is 1 % of a step longer (< 1 µm at 90 mm/s) and the work stays ≤ 0.
HARD_ROW_TIMESTEPS = 2.0 / 0.99
HARD_ROW_IMPEDANCE = 0.9999
_SOFT_ROW = ((0.02, 1.0), (0.9, 0.95, 0.001, 0.5, 2.0))  # MuJoCo's defaults


def brake_tendon_ids(model: mujoco.MjModel) -> list[int]:
    """Tendon ids of the brakes `brake1` … `brakeM`, in brake order."""
    ids: list[int] = []
    while True:
        tid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, f"brake{len(ids) + 1}")
        if tid < 0:
            return ids
        ids.append(tid)


def set_brake_friction_row(model: mujoco.MjModel, row: str) -> None:
    """Sets the brake tendons' friction row (`[device] brake_friction_row`).

    Args:
      model: a compiled device (written in place).
      row: `hard` (for the model's timestep h: solref = (2h/0.99, 1), solimp dmin = dmax =
        0.9999), `soft` (MuJoCo's default row) or `model` (left as the MJCF file says).
    """
    if row == "model":
        return
    if row == "hard":
        solref = (HARD_ROW_TIMESTEPS * float(model.opt.timestep), 1.0)
        solimp = (HARD_ROW_IMPEDANCE, HARD_ROW_IMPEDANCE, 0.001, 0.5, 2.0)
    elif row == "soft":
        solref, solimp = _SOFT_ROW
    else:
        raise ValueError(f"unknown brake friction row '{row}' (hard, soft, model)")
    for tid in brake_tendon_ids(model):
        model.tendon_solref_fri[tid] = solref
        model.tendon_solimp_fri[tid] = solimp


def nothing_collides(model: mujoco.MjModel) -> bool:
    """Nothing in the model can collide: every geom's contype or every geom's conaffinity is
    zero (MuJoCo tests contype_a & conaffinity_b), there is no explicit `<pair>`, and there is no
    flex (a flex collides by its own contype/conaffinity)."""
    return (
        model.npair == 0
        and model.nflex == 0
        and not (model.geom_contype.any() and model.geom_conaffinity.any())
    )


def only_brake_rows(model: mujoco.MjModel) -> bool:
    """The model's only constraint rows can be the brakes' tendon friction: no equality, no
    joint friction, no joint or tendon limit, nothing that collides. Then the brakes' generalized
    force is qfrc_constraint itself (the arm); otherwise a run reads the brake rows one by one."""
    return (
        model.neq == 0
        and not model.dof_frictionloss.any()
        and not model.jnt_limited.any()
        and not model.tendon_limited.any()
        and nothing_collides(model)
    )


def skip_collision_if_nothing_collides(model: mujoco.MjModel) -> bool:
    """Sets `mjDSBL_CONTACT` on a model in which nothing can collide (the arm and the
    five-bars: the wall is virtual). MuJoCo then skips its collision pass (broad phase and the
    contact rows' bookkeeping), about 5 % of an arm step (3.42 → 3.25 µs), and nothing else
    changes: such a model makes no contact either way (a run is the same bit for bit, tested).
    A model with a geom or flex that can collide keeps its contacts. Returns whether the flag
    was set."""
    if not nothing_collides(model):
        return False
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return True


def _compiled(path: pathlib.Path, edits: dict, source: str) -> Physics:
    """The compiled device for a model file and a set of tree edits (cached)."""
    try:
        stamp = path.stat().st_mtime_ns
    except OSError:
        stamp = None
    key = (str(path), stamp, tuple(sorted(edits.items())))
    template = _COMPILED.get(key)
    if template is None:
        root = _mjcf_tree(path, edits, source)
        try:
            template = Physics.from_mjcf_model(root)
        except Exception as err:
            raise ScenarioError(f"{source}: the device model does not compile: {err}") from None
        skip_collision_if_nothing_collides(template.model.ptr)
        _COMPILED[key] = template
        while len(_COMPILED) > _COMPILED_MAX:
            _COMPILED.popitem(last=False)
    else:
        _COMPILED.move_to_end(key)
    return template
