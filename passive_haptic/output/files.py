"""Writing output files atomically: a temporary name in the same folder, renamed on success.

Nothing half-written is ever left under the requested name; on failure the temporary file is
removed.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import pathlib
import tempfile

from passive_haptic.errors import ScenarioError


def check_target(path: str | os.PathLike, suffix: str | None = None, option: str = "") -> pathlib.Path:
    """Checks that an output file can be written, so a bad name fails before a long run.

    Args:
      path: the output file.
      suffix: the file type it must have (".png", ".csv"), if any.
      option: the command-line option that named it, for the message.

    Raises:
      ScenarioError: the wrong file type, the folder does not exist or is not writable, or
        `path` is a folder.
    """
    path = pathlib.Path(path)
    if suffix is not None and path.suffix.lower() != suffix:
        where = f"{option} " if option else ""
        raise ScenarioError(f"{where}{path}: written as {suffix[1:].upper()}; give a {suffix} name")
    folder = path.parent if str(path.parent) else pathlib.Path(".")
    if not folder.is_dir():
        raise ScenarioError(f"{path}: output folder {folder} does not exist")
    if path.is_dir():
        raise ScenarioError(f"{path}: is a folder; expected a file name")
    if not os.access(folder, os.W_OK):
        raise ScenarioError(f"{path}: output folder {folder} is not writable")
    return path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yields a temporary path next to `path`; renames it to `path` if the block succeeds.

    On any exception (Ctrl-C included) the temporary file is removed and `path` is untouched.
    """
    path = check_target(path)
    folder = path.parent if str(path.parent) else pathlib.Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=folder)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual mode
    try:
        yield pathlib.Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item"):
        return _jsonable(value.item())
    return value


def write_json(path, obj) -> None:
    """Writes `obj` as JSON atomically (non-finite floats become null)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(obj), indent=2) + "\n", encoding="utf-8")


def update_marked_block(path: str | os.PathLike, begin: str, end: str, block: str) -> None:
    """Rewrites the text between the marker lines `begin` and `end` of a file (a generated table
    in README.md) with `block`, keeping the markers and everything around them.

    Raises:
      ValueError: the file lacks either marker.
    """
    path = pathlib.Path(path)
    text = path.read_text(encoding="utf-8")
    if begin not in text or end not in text.split(begin, 1)[1]:
        raise ValueError(f"{path}: no {begin} … {end} block to update")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    path.write_text(f"{head}{begin}\n{block}\n{end}{tail}", encoding="utf-8")
