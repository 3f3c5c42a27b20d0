"""A controller named by where its class lives: `path/to/file.py:ClassName` or `module:ClassName`.

To try a law, no package and no entry point are needed: write it in a file and name it on the
command line (`run`, `compare`, `sweep`, `suite`), e.g.::

    # my_law.py
    from passive_haptic import Controller

    class HalfBrake(Controller):
        \"\"\"Holds every brake at half its torque, whatever the wall.\"\"\"

        name = "half_brake"

        def alpha(self, s):
            return 0.5

    $ passive-haptic run plain_wall_50hz --controller my_law.py:HalfBrake

A reference is resolved (the file run, the module imported) by the run's setup
(`registry.resolve`), never by scenario validation: a scenario file names controllers and never
imports code. The run is labelled by the reference as written.

`module:ClassName` imports `module` from `sys.path`, with the current folder added at its end (as
`python -m` would have it), so a module next to where the command runs is found.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import pathlib
import sys
import traceback
from types import ModuleType

from passive_haptic.control.controllers.base import Controller
from passive_haptic.errors import ScenarioError

SEPARATOR = ":"


def is_reference(name: str) -> bool:
    """Whether `name` points at a class (`file.py:Class`, `module:Class`) rather than naming a
    registered controller (registered names hold no ':')."""
    return isinstance(name, str) and SEPARATOR in name


def load(reference: str) -> type[Controller]:
    """The controller class `reference` points at, its file run or its module imported.

    Args:
      reference: `path/to/file.py:ClassName` (a path ending in `.py`, or anything that is
        not a dotted module name) or `dotted.module:ClassName`.

    Returns:
      The class, a subclass of `passive_haptic.Controller`.

    Raises:
      ScenarioError: a malformed reference, a missing file or module, an exception while the
        file runs (naming the file, the line and the exception), no such class, or a class that
        is not a controller.
    """
    where, _, class_name = reference.rpartition(SEPARATOR)
    if not where or not class_name.isidentifier():
        raise ScenarioError(
            f"controller '{reference}': expected path/to/file.py:ClassName or module:ClassName"
        )
    dotted_module = all(part.isidentifier() for part in where.split("."))
    if where.endswith(".py") or not dotted_module:
        module, label = _run_file(reference, pathlib.Path(where).expanduser())
    else:
        module, label = _import_module(reference, where)
    cls = getattr(module, class_name, None)
    if cls is None:
        defined = sorted(
            n
            for n, v in vars(module).items()
            if isinstance(v, type) and issubclass(v, Controller) and v is not Controller
        )
        hint = (
            f" (controllers defined there: {', '.join(defined)})"
            if defined
            else " (it defines no controller)"
        )
        raise ScenarioError(f"controller '{reference}': no class '{class_name}' in {label}{hint}")
    if cls is Controller:
        raise ScenarioError(
            f"controller '{reference}': '{class_name}' in {label} is passive_haptic.Controller "
            "itself; name your subclass of it"
        )
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise ScenarioError(
            f"controller '{reference}': '{class_name}' in {label} is not a subclass of "
            "passive_haptic.Controller (write `class "
            f"{class_name}(passive_haptic.Controller)` with an `alpha(self, s)` method)"
        )
    return cls


def _run_file(reference: str, path: pathlib.Path) -> tuple[ModuleType, str]:
    """Runs the file as a module of its own (one per resolved path, kept in `sys.modules` so
    its classes pickle and copy)."""
    if not path.is_file():
        what = "is a folder, not a file" if path.is_dir() else "no such file"
        raise ScenarioError(f"controller '{reference}': {path}: {what}")
    resolved = path.resolve()
    digest = hashlib.sha256(str(resolved).encode()).hexdigest()[:12]
    module_name = f"passive_haptic_controller_{digest}_{_identifier(resolved.stem)}"
    if module_name in sys.modules:
        return sys.modules[module_name], str(path)
    spec = importlib.util.spec_from_file_location(module_name, resolved)
    if spec is None or spec.loader is None:  # pragma: no cover (a .py path always has a loader)
        raise ScenarioError(f"controller '{reference}': {path}: cannot be loaded as Python")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as err:
        del sys.modules[module_name]
        raise ScenarioError(
            f"controller '{reference}': running {path} failed{_line(err, resolved)}: "
            f"{type(err).__name__}: {err}"
        ) from None
    return module, str(path)


def _import_module(reference: str, dotted: str) -> tuple[ModuleType, str]:
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.append(cwd)
    try:
        module = importlib.import_module(dotted)
    except ModuleNotFoundError as err:
        if err.name is not None and (dotted == err.name or dotted.startswith(err.name + ".")):
            raise ScenarioError(
                f"controller '{reference}': no module '{dotted}' (looked on sys.path and in {cwd}); "
                "for a file, write path/to/file.py:ClassName"
            ) from None
        raise ScenarioError(
            f"controller '{reference}': importing module '{dotted}' failed: {type(err).__name__}: {err}"
        ) from None
    except Exception as err:
        raise ScenarioError(
            f"controller '{reference}': importing module '{dotted}' failed{_origin(err)}: "
            f"{type(err).__name__}: {err}"
        ) from None
    return module, f"module '{dotted}' ({module.__file__})"


def _line(err: BaseException, path: pathlib.Path) -> str:
    """`' at line N'` of the deepest traceback frame in `path` (or of a SyntaxError there)."""
    if isinstance(err, SyntaxError) and err.lineno is not None:
        return f" at line {err.lineno}"
    lines = [
        f.lineno
        for f in traceback.extract_tb(err.__traceback__)
        if pathlib.Path(f.filename).resolve() == path
    ]
    return f" at line {lines[-1]}" if lines else ""


def _origin(err: BaseException) -> str:
    """`' (FILE, line N)'` of the deepest traceback frame outside the import machinery."""
    frames = [f for f in traceback.extract_tb(err.__traceback__) if not f.filename.startswith("<")]
    frames = [f for f in frames if pathlib.Path(f.filename).resolve() != pathlib.Path(__file__).resolve()]
    return f" ({frames[-1].filename}, line {frames[-1].lineno})" if frames else ""


def _identifier(text: str) -> str:
    return "".join(c if c.isalnum() or c == "_" else "_" for c in text)


__all__ = ["SEPARATOR", "is_reference", "load"]
