"""Where the shipped models and scenarios are, installed or in a checkout.

A wheel carries them inside the package (`passive_haptic/models`, `passive_haptic/scenarios`,
mapped from the repository's top-level `models/` and `scenarios/` by `pyproject.toml`); a source
checkout (an editable install) has them at the repository's top level. Both are found through
`importlib.resources`, so nothing depends on the working directory.
"""

from __future__ import annotations

import importlib.resources
import pathlib

from passive_haptic.errors import ScenarioError


def _data_dir(name: str) -> pathlib.Path:
    inside = pathlib.Path(str(importlib.resources.files("passive_haptic") / name))
    if inside.is_dir():
        return inside
    return pathlib.Path(__file__).resolve().parent.parent / name


def models_dir() -> pathlib.Path:
    """The folder of the shipped MJCF models (one subfolder per device)."""
    return _data_dir("models")


def scenarios_dir() -> pathlib.Path:
    """The folder of the shipped scenarios (`suite/` holds the task suite)."""
    return _data_dir("scenarios")


def shipped_scenarios() -> dict[str, pathlib.Path]:
    """Every shipped scenario by name: its file stem ("plain_wall_50hz"), or, when an earlier
    file has that stem, its path under `scenarios/` without the suffix
    ("suite_five_bar/disc_convex": the five-bar's copy of the suite's `disc_convex`)."""
    root = scenarios_dir()
    found: dict[str, pathlib.Path] = {}
    for path in sorted(root.rglob("*.toml")):
        name = path.stem if path.stem not in found else path.relative_to(root).with_suffix("").as_posix()
        found[name] = path
    return found


def shipped_models() -> dict[str, pathlib.Path]:
    """Every shipped scene file by device name: "<device>" for `<device>/scene.xml`,
    "<device>_<variant>" for `<device>/scene_<variant>.xml` ("five_bar_pter")."""
    found: dict[str, pathlib.Path] = {}
    for scene in sorted(models_dir().glob("*/scene*.xml")):
        device = scene.parent.name
        variant = scene.stem.removeprefix("scene").lstrip("_")
        found[f"{device}_{variant}" if variant else device] = scene
    return found


def resolve_scenario(name_or_path: str | pathlib.Path) -> pathlib.Path:
    """A scenario file from a path, or from the bare name of a shipped scenario.

    A path that exists wins; a name without a folder and without `.toml` that is not a file
    here is looked up among the shipped scenarios.

    Raises:
      ScenarioError: neither a file nor a shipped name.
    """
    path = pathlib.Path(name_or_path)
    if path.exists() or path.suffix:
        return path
    shipped = shipped_scenarios()
    if str(path) in shipped:
        return shipped[str(path)]
    qualified = scenarios_dir() / f"{path.as_posix()}.toml"  # "suite/disc_convex"
    if len(path.parts) > 1:
        return qualified if qualified.is_file() else path
    import difflib

    close = difflib.get_close_matches(str(path), list(shipped), n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise ScenarioError(
        f"{path}: no such scenario file, and no shipped scenario of that name "
        f"(`passive-haptic list` shows them){hint}"
    )
