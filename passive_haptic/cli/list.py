"""`passive-haptic list`: the shipped scenarios, the controllers and the models."""

from __future__ import annotations

import sys
import textwrap
import tomllib

from passive_haptic import resources
from passive_haptic.control.controllers import registry


def add_parser(sub) -> None:
    p = sub.add_parser(
        "list",
        help="list the shipped scenarios, controllers and models",
        description="Lists what runs by name: shipped scenarios (for `run NAME`), "
        "controllers (for `--controller`) and device models "
        "(for `[device] model`).",
    )
    p.add_argument(
        "--long",
        action="store_true",
        help="full descriptions, wrapped, and each controller's docstring summary",
    )
    p.set_defaults(func=main)


def main(args) -> int:
    root = resources.scenarios_dir()
    print("scenarios (passive-haptic run NAME):")
    shipped = resources.shipped_scenarios()
    width = max(map(len, shipped)) + 2
    for name, path in shipped.items():
        with path.open("rb") as f:
            description = tomllib.load(f).get("description", "")
        folder = path.parent.relative_to(root).as_posix()
        shown = "" if folder == "." or "/" in name else folder
        if getattr(args, "long", False):
            print(f"  {name}{'  (' + shown + ')' if shown else ''}")
            print(
                textwrap.fill(
                    " ".join(description.split()), 96, initial_indent="      ", subsequent_indent="      "
                )
            )
        else:
            print(f"  {name:{width}s}{shown:7s} {_short(description, 100 - width)}")
    print("controllers (--controller KIND):")
    kinds = {
        **{k: "the paper's" for k in registry.PAPER},
        **{k: "extension (ours, not the paper's)" for k in registry.EXTENSIONS},
        **{k: "peer the paper cites" for k in registry.PEERS},
        **{k: "privileged reference, not a deployable law" for k in registry.PRIVILEGED},
    }
    for name in registry.names():
        print(f"  {name:30s} {kinds.get(name, 'registered plugin')}")
        if getattr(args, "long", False):
            cls = registry.get(name)
            doc = (cls.__doc__ or sys.modules[cls.__module__].__doc__ or "").strip().split("\n\n")[0]
            if doc:
                print(
                    textwrap.fill(
                        " ".join(doc.split()), 96, initial_indent="      ", subsequent_indent="      "
                    )
                )
    print('models (fme --model NAME; [device] model = "FOLDER/SCENE.xml"):')
    models = resources.models_dir()
    for name, path in resources.shipped_models().items():
        print(f"  {name:30s} {path.relative_to(models).as_posix()}")
    return 0


def _short(text: str, width: int = 72) -> str:
    text = " ".join(text.split()).removeprefix("Suite: ")
    return text if len(text) <= width else text[: width - 1] + "…"
