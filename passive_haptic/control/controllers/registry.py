"""Controllers by name: the built-ins, entry points, and `register()` from Python.

A researcher's controller runs by name like the built-ins, without editing the package:

* from Python: `passive_haptic.control.controllers.register(MyController)`;
* from an installed package: an entry point in the group `passive_haptic.controllers`, e.g. in
  its pyproject.toml `[project.entry-points."passive_haptic.controllers"]
  mine = "my_pkg.module:MyController"`;
* with no packaging at all: `--controller path/to/file.py:ClassName` or `module:ClassName`
  (`reference.py`), resolved by the run's setup through `resolve()`.

Scenario files only name controllers; they never import code.
"""

from __future__ import annotations

import difflib
from importlib import metadata
from typing import TypeVar

from passive_haptic.control.controllers import reference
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
from passive_haptic.errors import ScenarioError

ENTRY_POINT_GROUP = "passive_haptic.controllers"
UNKNOWN_HINT = (
    f" (`register()` in a script lasts for that Python process; for the command line, "
    f"declare the class under the '{ENTRY_POINT_GROUP}' entry point of your package, or name "
    f"it as path/to/file.py:ClassName or module:ClassName)"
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
_referenced: dict[str, type[Controller]] = {}  # `file.py:Class` / `module:Class` resolved so far
_entry_points_loaded = False
is_reference = reference.is_reference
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
    """The controller class registered under `name`, or a reference `resolve()` loaded already
    (KeyError if none; `get` never imports code)."""
    _load_entry_points()
    if name in _registry:
        return _registry[name]
    return _referenced[name]


def resolve(name: str) -> type[Controller]:
    """The controller class for `name`: a registered name (`get`; a registered name wins, even
    one with a colon), or a `path/to/file.py:Class` or `module:Class` reference, loaded once per
    process and then known to `get` by the reference as written (not listed by `names()`).

    Raises:
      KeyError: an unknown registered name.
      ScenarioError: a reference that does not resolve (`reference.load`).
    """
    if is_reference(name) and name not in names():
        if name not in _referenced:
            _referenced[name] = reference.load(name)
        return _referenced[name]
    return get(name)


def require(name: str, option: str = "--controller") -> type[Controller]:
    """`resolve(name)` for a command-line option: any failure is a ScenarioError (exit 2)
    starting with `option`; an unknown name lists the known ones and the closest.

    Raises:
      ScenarioError: an unknown name, or a reference that does not resolve.
    """
    try:
        return resolve(name)
    except KeyError:
        known = names()
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else UNKNOWN_HINT
        raise ScenarioError(
            f"{option}: unknown controller '{name}' (known: {', '.join(known)}){hint}"
        ) from None
    except ScenarioError as err:
        raise ScenarioError(f"{option}: {err}") from None


def referenced() -> list[str]:
    """The references resolved so far in this process, in the order resolved."""
    return list(_referenced)
