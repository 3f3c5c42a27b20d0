"""`--set KEY=VALUE` (repeatable) for `run`, `compare`, `check` and `suite`.

KEY is a dotted scenario key (`device.ft_noise_N`, `wall.center_m`, `seed`); VALUE is a TOML
value parsed with `tomllib` (`0.1`, `[0.1, 0.2]`, `"text"`, `true`, `{ max = 0.01 }`); a bare
word that is not TOML (`direct`) is taken as a string, so `--set controller.kind=direct` works
unquoted. All the --set values of a command are applied together through
`Scenario.with_overrides` and the scenario is validated again exactly as a file is: a bad key or
value is bad input (exit 2) with a message naming the key.
"""

from __future__ import annotations

import pathlib
import re
import tomllib
from typing import TYPE_CHECKING, Any

from passive_haptic.errors import ScenarioError

if TYPE_CHECKING:
    from passive_haptic.config import Scenario

_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*(\.[A-Za-z_*][A-Za-z0-9_-]*)*")
_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_./+-]*")  # names and relative paths: five_bar/scene.xml


def add_set_argument(parser) -> None:
    """Adds the repeatable `--set KEY=VALUE` option to a subcommand's parser."""
    parser.add_argument(
        "--set",
        dest="set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, dotted, with a TOML value (repeatable), "
        "e.g. --set device.ft_noise_N=0.1 --set 'wall.center_m=[0.1,0.2]'",
    )


def parse_value(key: str, text: str) -> Any:
    """A TOML value, or a bare word as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError as err:
        if _BARE_WORD.fullmatch(text) and text not in ("inf", "nan"):
            return text
        raise ScenarioError(
            f"--set {key}={text}: not a TOML value ({err}); strings may need "
            "quotes, lists brackets, e.g. --set 'wall.center_m=[0.1, 0.2]'"
        ) from None


def parse_sets(items: list[str] | None) -> dict[str, Any]:
    """`["a.b=1", "c=[1,2]"]` → `{"a.b": 1, "c": [1, 2]}` (a later KEY wins).

    Raises:
      ScenarioError: an item without `=`, a malformed key, or a value that is not TOML.
    """
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key:
            raise ScenarioError(f"--set '{item}': expected KEY=VALUE, e.g. --set device.ft_noise_N=0.1")
        if not _KEY.fullmatch(key):
            raise ScenarioError(f"--set '{item}': '{key}' is not a dotted scenario key")
        if not text:
            raise ScenarioError(f"--set '{item}': no value for {key}")
        out[key] = parse_value(key, text)
    return out


def apply(scenario: Scenario, overrides: dict[str, Any]) -> Scenario:
    """The scenario with the overrides, validated again; errors say they came from --set."""
    if not overrides:
        return scenario
    try:
        return scenario.with_overrides(overrides)
    except ScenarioError as err:
        given = ", ".join(f"{k}={v!r}" for k, v in overrides.items())
        raise ScenarioError(f"{err} (with --set {given})") from None


def load(path: str | pathlib.Path, items: list[str] | None) -> Scenario:
    """`resolution.load(path)` (validated and resolved) with the command's --set values applied."""
    from passive_haptic.sim import resolution as loader

    return apply(loader.load(path), parse_sets(items))
