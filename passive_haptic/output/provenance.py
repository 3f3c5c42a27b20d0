"""Every output's provenance: what made it, so that a number can be traced back (SPEC §9).

`provenance(scenario)` gives the six fields every output carries: `run --json` as a `provenance`
object, `run --signals` as `# key: value` lines ahead of the CSV header (Parquet: file metadata),
the suite and sweep tables as columns, the reproduction report in its header.

    package_version   the installed passive_haptic (importlib.metadata, else `__version__`)
    git_commit        `git rev-parse HEAD` of the checkout the package is imported from; None
                      when it is not in one (an installed wheel) or git is missing
    mujoco_version    `mujoco.__version__`
    scenario_sha256   SHA-256 of the scenario file's bytes (None for a scenario built from a dict)
    seed              the scenario's seed as run
    overrides         {dotted key: value}: every `--set`, grid point, seed and controller
                      override applied on top of the file (`Scenario.overrides`)
"""

from __future__ import annotations

import copy
import functools
import json
import os
import pathlib
import subprocess
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

FIELDS = ("package_version", "git_commit", "mujoco_version", "scenario_sha256", "seed", "overrides")
GIT_TIMEOUT_S = 2.0
PACKAGE_DIR = pathlib.Path(__file__).resolve().parent.parent


@functools.lru_cache(maxsize=1)
def package_version() -> str:
    """The installed distribution's version, or the package's `__version__` without one."""
    from importlib import metadata

    try:
        return metadata.version("passive_haptic")
    except metadata.PackageNotFoundError:
        from passive_haptic.version import __version__

        return __version__


def mujoco_version() -> str:
    import mujoco

    return str(mujoco.__version__)


def git_commit(directory: str | os.PathLike | None = None) -> str | None:
    """The commit of the git checkout holding the package's source, or None.

    Args:
      directory: the package folder to ask about (default: the imported `passive_haptic`).
        The commit is reported only if the folder's `__init__.py` is a file tracked by that
        checkout, so a copy installed inside some other repository (a virtualenv in a project)
        gives None rather than the project's commit.

    Returns:
      the 40-hex commit id of HEAD (uncommitted edits are not reflected), or None outside a
      checkout, without git, or when git does not answer within GIT_TIMEOUT_S. Cached per
      process and folder.
    """
    return _git_commit(str(pathlib.Path(directory or PACKAGE_DIR).resolve()))


@functools.lru_cache(maxsize=8)
def _git_commit(directory: str) -> str | None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}  # no GIT_DIR from outside
    if not pathlib.Path(directory, "__init__.py").is_file():
        return None
    try:
        tracked = subprocess.run(
            ["git", "ls-files", "--error-unmatch", "__init__.py"],
            cwd=directory,
            env=env,
            capture_output=True,
            timeout=GIT_TIMEOUT_S,
        )
        if tracked.returncode != 0:
            return None
        head = subprocess.run(
            ["git", "rev-parse", "--verify", "HEAD"],
            cwd=directory,
            env=env,
            capture_output=True,
            text=True,
            timeout=GIT_TIMEOUT_S,
        )
    except (OSError, subprocess.SubprocessError):  # no git, or it hangs
        return None
    commit = head.stdout.strip()
    return commit if head.returncode == 0 and commit else None


def provenance(
    scenario: Scenario, controller: str | None = None, directory: str | os.PathLike | None = None
) -> dict:
    """The provenance of one run of `scenario`.

    Args:
      scenario: the `Scenario` as run (its overrides applied through `with_overrides`).
      controller: a controller name given apart from the scenario (`run --controller`); it is
        recorded as the override `controller.kind`.
      directory: the package folder whose git commit is reported (default: the imported one).

    Returns:
      {field: value} with exactly the keys of FIELDS, JSON-serialisable.
    """
    overrides = {key: copy.deepcopy(value) for key, value in scenario.overrides}
    if controller is not None:
        overrides["controller.kind"] = controller
    return software(directory) | {
        "scenario_sha256": scenario.source_sha256,
        "seed": scenario.seed,
        "overrides": overrides,
    }


def software(directory: str | os.PathLike | None = None) -> dict:
    """The fields that are the same for every run of this process: `package_version`,
    `git_commit`, `mujoco_version` (for outputs made of many runs, e.g. the report)."""
    return {
        "package_version": package_version(),
        "git_commit": git_commit(directory),
        "mujoco_version": mujoco_version(),
    }


def header_lines(prov: dict) -> list[str]:
    """`# key: value` lines for the head of a CSV file, each value as JSON (`null` for None)."""
    return [f"# {key}: {json.dumps(value, default=str)}" for key, value in prov.items()]


def read_header(path: str | os.PathLike) -> dict[str, Any]:
    """The `# key: value` lines at the head of a CSV file, as {key: value} (values from JSON)."""
    out: dict[str, Any] = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, _, value = line[1:].partition(":")
            out[key.strip()] = json.loads(value)
    return out


def skip_comments(lines):
    """The lines of a CSV file after its leading `#` lines (for `csv.reader`/`csv.DictReader`)."""
    it = iter(lines)
    for line in it:
        if not line.startswith("#"):
            yield line
            break
    yield from it


__all__ = ["FIELDS", "git_commit", "header_lines", "provenance", "read_header", "skip_comments", "software"]
