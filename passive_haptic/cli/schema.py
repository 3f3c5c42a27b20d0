"""`passive-haptic schema [--out FILE.json]`: the JSON Schema of scenario files, for editors.

Built from the schema's Keys (`passive_haptic.config.json_schema`) with the controllers
registered here (built-ins, entry points): their names for `[controller] kind` and
`[expect.KIND]`, their PARAMETERS as [controller] keys. Prints it, or writes FILE atomically.
The shipped copy is docs/scenario.schema.json (the built-in controllers only).
"""

from __future__ import annotations

import json
import pathlib
from typing import Any, Sequence

from passive_haptic.control.controllers import registry
from passive_haptic.output.files import atomic_path, check_target
from passive_haptic.config import json_schema


def add_parser(sub) -> None:
    p = sub.add_parser(
        "schema",
        help="print or write the JSON Schema of scenario files",
        description="The JSON Schema (draft-07) of scenario TOML files, for "
        "editors and TOML language servers.",
    )
    p.add_argument("--out", metavar="FILE.json", help="write it here instead of printing it")
    p.set_defaults(func=main)


def scenario_schema(controllers: Sequence[str] | None = None) -> dict[str, Any]:
    """The schema for `controllers` (default: every registered controller)."""
    names = list(controllers) if controllers is not None else registry.names()
    keys = [key for name in names for key in getattr(registry.get(name), "PARAMETERS", ())]
    return json_schema.build(names, keys)


def text(controllers: Sequence[str] | None = None) -> str:
    """The schema as the shipped file holds it (2-space indent, UTF-8, trailing newline)."""
    return json.dumps(scenario_schema(controllers), indent=2, ensure_ascii=False) + "\n"


def main(args) -> int:
    out = text()
    if args.out is None:
        print(out, end="")
        return 0
    path = pathlib.Path(args.out)
    check_target(path, suffix=".json", option="--out")
    with atomic_path(path) as tmp:
        pathlib.Path(tmp).write_text(out, encoding="utf-8")
    print(f"wrote {path}")
    return 0
