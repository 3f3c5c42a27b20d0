"""Resolution: what a validated scenario needs from the layers above validation before it runs.

Validation (`passive_haptic.config.loader`) checks a document on its own and compiles no
model, imports no controller. Resolution, part of a run's setup, supplies the rest as the
loader's `Resolver`:

* the [device] values the file leaves to the model, read back from the compiled model with the
  file's keys applied (`passive_haptic.device.model.model_defaults`; compiled devices are cached,
  so the run that follows does not compile again);
* the controller: `[controller] kind` must be registered, and every registered controller's
  PARAMETERS are accepted keys (so one file can carry a plugin's keys and still run under any
  controller: `compare`, `check`); the [expect.KIND] tables must name registered kinds;
* the workspace: the operator's start, and for the five-bars and any non-arm device the
  operator's reference path at `REACH_STEP_S`, lie in the device's workspace (away from its
  singularities); for the arm the annulus |l1 − l2| < |start − base| < l1 + l2.

`load` and `from_dict` validate and resolve in one pass (`passive_haptic.load_scenario`,
`passive_haptic.scenario_from_dict`); `resolve` resolves a scenario validated alone (every run
calls it: `passive_haptic.Simulation`). A resolved scenario carries `RESOLVER`, so its
`with_overrides` resolves again.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import pathlib
from typing import Any, Mapping

from passive_haptic.control.controllers import registry
from passive_haptic.device import model as device_model
from passive_haptic.world import hand
from passive_haptic.errors import ScenarioError
from passive_haptic.config import loader, schema
from passive_haptic.config.loader import Scenario

REACH_STEP_S = 0.01  # the operator's reference path is checked at this spacing


class Resolution:
    """The loader's `Resolver` over the registered controllers and the device models."""

    def controller_keys(self, raw: Mapping[str, Any], source: str) -> tuple[schema.Key, ...]:
        """Extra [controller] keys that registered controllers declare in their PARAMETERS.

        Raises:
          ScenarioError: `kind` names no registered controller (with the closest name).
        """
        kind = raw.get("kind", "none")
        if not isinstance(kind, str):
            return ()  # the loader reports the type
        try:
            registry.get(kind)
        except KeyError:
            known = registry.names()
            close = difflib.get_close_matches(kind, known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else registry.UNKNOWN_HINT
            if registry.is_reference(kind):  # resolved by a run's setup, never by a scenario file
                hint = "; a FILE.py:Class or module:Class reference is given as --controller (or `controller=` in Python)"
            raise ScenarioError(
                f"{source}: 'controller.kind': unknown controller '{kind}' (known: {', '.join(known)}){hint}"
            ) from None
        builtin = {k.name for k in schema.CONTROLLER}
        extra: dict[str, schema.Key] = {}
        for name in registry.names() + registry.referenced():
            for key in getattr(registry.get(name), "PARAMETERS", ()):
                if key.name not in builtin:
                    extra.setdefault(key.name, key)
        return tuple(extra.values())

    def controller_names(self) -> list[str]:
        return registry.names()

    def model_values(self, device_values: dict, device_set: frozenset, source: str) -> dict:
        """The [device] values the scenario leaves to the model, read from the compiled model.

        The MJCF file is the single source of the device: a key the scenario sets edits the
        model tree, a key it leaves out is read back from the compiled model, so code downstream
        sees one consistent set of numbers and C is never typed twice.
        """
        path = loader.model_path(device_values["model"])
        if not path.is_file():
            raise ScenarioError(f"{source}: 'device.model': model file not found: {path}")
        try:
            return device_model.model_defaults(path, {k: device_values[k] for k in device_set})
        except ScenarioError as err:
            message = str(err)
            raise ScenarioError(
                message if message.startswith(source) else f"{source}: 'device.model': {message}"
            ) from None

    def check(self, scenario: Scenario) -> None:
        """The start (and for a non-arm device the operator's reference path) in the workspace."""
        try:
            kin = device_model.compiled_kinematics(scenario)
        except ValueError as err:
            raise ScenarioError(f"{scenario.source}: 'device.model': {err}") from None
        if kin.kind == "coupled_tendon_arm":
            _check_arm_reach(scenario)
        else:
            _check_device_reach(scenario, kin)


RESOLVER = Resolution()


def load(path: str | pathlib.Path) -> Scenario:
    """Reads, validates and resolves a scenario file (a path or a shipped scenario's name).

    Raises:
      ScenarioError: the file is missing, malformed, or fails validation or resolution.
    """
    return loader.load(path, RESOLVER)


def from_dict(document: Mapping[str, Any], source: str = "<dict>") -> Scenario:
    """Validates and resolves a scenario given as a parsed TOML document."""
    return loader.from_dict(document, source, RESOLVER)


def resolve(scenario: Scenario) -> Scenario:
    """`scenario` resolved (itself if it already is), its file hash and overrides kept.

    Raises:
      ScenarioError: as `load`.
    """
    if scenario.resolved:
        return scenario
    return dataclasses.replace(
        loader.from_dict(scenario.document, scenario.source, RESOLVER),
        source_sha256=scenario.source_sha256,
        overrides=scenario.overrides,
    )


def _check_arm_reach(s: Scenario) -> None:
    dev, start = s.device, s.operator.start_m
    reach = math.hypot(start[0] - dev.base_m[0], start[1] - dev.base_m[1])
    l1, l2 = dev.link1_length_m, dev.link2_length_m
    if not (abs(l1 - l2) + 1e-6 < reach < l1 + l2 - 1e-6):
        raise ScenarioError(
            f"{s.source}: 'operator.start_m' = [{start[0]:g}, {start[1]:g}] is outside the workspace "
            f"(distance {reach:.4f} m from the base, reachable {abs(l1 - l2):.4f}..{l1 + l2:.4f} m)"
        )


def _check_device_reach(s: Scenario, kin) -> None:
    """The start and the operator's reference path lie in the device's workspace (away from its
    singularities: `passive_haptic.device.kinematics`)."""
    start = s.operator.start_m
    if not kin.reachable(start):
        raise ScenarioError(
            f"{s.source}: 'operator.start_m' = [{start[0]:g}, {start[1]:g}] is outside the "
            f"workspace of the {kin.describe}"
        )
    try:
        reference = hand.reference_of(hand.make(s))
    except ValueError:
        return  # the loader's operator check reports it
    if reference is None:
        return
    n = max(1, int(math.ceil(s.duration_s / REACH_STEP_S)))
    for i in range(n + 1):
        t = min(i * REACH_STEP_S, s.duration_s)
        x, y = reference(t)
        if not kin.reachable((x, y)):
            raise ScenarioError(
                f"{s.source}: 'operator': the hand's reference leaves the workspace of the "
                f"{kin.describe} at t = {t:.2f} s, at [{x:.4f}, {y:.4f}] m; shorten the run, "
                "slow the operator or move its start"
            )
