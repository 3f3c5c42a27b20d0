"""The `passive-haptic` command line: one thin module per subcommand (parse, call, print)."""

from passive_haptic.cli.app import main

__all__ = ["main"]
