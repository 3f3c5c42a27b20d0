"""Controllers by name: the built-ins, entry points, and `register()` from Python.

A researcher's controller runs by name like the built-ins, without editing the package:

* from Python: `passive_haptic.control.controllers.register(MyController)`;
* from an installed package: an entry point in the group `passive_haptic.controllers`, e.g. in
  its pyproject.toml `[project.entry-points."passive_haptic.controllers"]
  mine = "my_pkg.module:MyController"`.

Scenario files only name controllers; they never import code.
"""

from __future__ import annotations

from importlib import metadata
from typing import TypeVar

from passive_haptic.control.controllers.band import Band
from passive_haptic.control.controllers.base import Controller
from passive_haptic.control.controllers.direct import Direct
from passive_haptic.control.controllers.direct_impedance import DirectImpedance
from passive_haptic.control.controllers.indirect import Indirect
from passive_haptic.control.controllers.indirect_robust import IndirectRobust
from passive_haptic.control.controllers.none import NoControl
from passive_haptic.control.controllers.oracle import Oracle
from passive_haptic.control.controllers.sdof import SDOF
from passive_haptic.control.controllers.tdpc import TDPC

ENTRY_POINT_GROUP = "passive_haptic.controllers"
UNKNOWN_HINT = (
    f" (`register()` in a script lasts for that Python process; for the command line, "
    f"declare the class under the '{ENTRY_POINT_GROUP}' entry point of your package)"
)
# The paper's four, then the extensions (ours), then the peers the paper cites (SPEC §8).
PAPER = ("none", "tdpc", "direct", "indirect")
EXTENSIONS = ("direct_impedance", "indirect_robust")
PEERS = ("sdof", "band")
BUILTIN = PAPER + EXTENSIONS + PEERS
# Privileged references (SPEC §9): registered and run by name, never a deployable law, so kept
# out of BUILTIN (the laws every battery and the board run by default).
PRIVILEGED = ("oracle",)

_registry: dict[str, type[Controller]] = {
    c.name: c
    for c in (NoControl, TDPC, Direct, Indirect, DirectImpedance, IndirectRobust, SDOF, Band, Oracle)
}
_entry_points_loaded = False
C = TypeVar("C", bound=type[Controller])


def register(cls: C, name: str | None = None) -> C:
    """Registers a controller class under `name` (default: `cls.name`). Usable as a decorator."""
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise TypeError(f"{cls!r} is not a subclass of passive_haptic.control.controllers.Controller")
    key = name or cls.name
    if not key or key == Controller.name:
        raise ValueError(f"{cls.__name__} needs a name")
    _registry[key] = cls
    return cls


def unregister(name: str) -> None:
    if name in BUILTIN or name in PRIVILEGED:
        raise ValueError(f"cannot unregister the built-in controller '{name}'")
    _registry.pop(name, None)


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in _registry:
            continue
        try:
            register(ep.load(), ep.name)
        except Exception as err:  # a broken plugin must not break the built-ins
            import warnings

            warnings.warn(f"controller entry point '{ep.name}' failed to load: {err}")


def names() -> list[str]:
    _load_entry_points()
    return list(_registry)


def get(name: str) -> type[Controller]:
    """The controller class registered under `name` (KeyError if none)."""
    _load_entry_points()
    return _registry[name]
