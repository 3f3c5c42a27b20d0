"""The `passive-haptic` command line.

Each subcommand lives in `passive_haptic/cli/<name>.py` (or the module `MODULES` names) with
`add_parser(subparsers)` and `main(args) -> int`; an installed package may add commands through
the entry-point group `passive_haptic.commands` (a module with `add_parser`), as
`passive_haptic_lab` adds `reproduce`. Exit codes (SPEC §7): 0 success, 2 bad input (a message naming the problem,
no traceback), 1 a failed run or failed check, 130 interrupted (after writing what it has).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from importlib import metadata

from passive_haptic.errors import ScenarioError, SimulationError

COMMANDS = ("run", "check", "sweep", "compare", "fme", "list", "suite", "map", "schema")
COMMAND_ENTRY_POINTS = (
    "passive_haptic.commands"  # more commands from installed packages (the lab's `reproduce`)
)
MODULES = {"fme": "force_ellipses"}  # command → module, where the module has a longer name

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own exit code is 2 as well; keep its usage line
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="passive-haptic", description="MuJoCo testbed for brake-driven (passive) haptic devices."
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        module = importlib.import_module(f"passive_haptic.cli.{MODULES.get(name, name)}")
        module.add_parser(sub)
    for entry in sorted(metadata.entry_points(group=COMMAND_ENTRY_POINTS), key=lambda e: e.name):
        if entry.name in COMMANDS:
            continue  # a plugin never replaces a built-in command
        try:
            entry.load().add_parser(sub)
        except Exception as err:  # a broken plugin must not take the built-in commands down
            print(
                f"passive-haptic: warning: command plugin {entry.name!r} not loaded ({err})", file=sys.stderr
            )
    return parser


def main(argv: list[str] | None = None) -> int:
    try:  # Ctrl-C while importing or parsing must not print a traceback either
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except ScenarioError as err:
        print(f"passive-haptic: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationError as err:
        print(f"passive-haptic: run failed: {err}", file=sys.stderr)
        return EXIT_FAILED
    except BrokenPipeError:  # e.g. `passive-haptic check ... | head`
        sys.stderr.close()
        return EXIT_OK
    except OSError as err:  # e.g. a disk full while writing an output file
        print(f"passive-haptic: error: {err}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("passive-haptic: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
