"""The README's table of commands, generated from the command-line parser.

    python -m passive_haptic.cli.commands_markdown                     # print the block
    python -m passive_haptic.cli.commands_markdown --update README.md  # rewrite it in place

The block sits between `<!-- commands:begin -->` and `<!-- commands:end -->`;
`tests/test_readme_tables.py` regenerates it and fails when README.md differs, so the table
never drifts from the options the commands really take.
"""

from __future__ import annotations

import argparse
import pathlib
import re
import sys

from passive_haptic.output import files

BEGIN, END = "<!-- commands:begin -->", "<!-- commands:end -->"


def _synopsis(name: str, parser: argparse.ArgumentParser) -> str:
    """`passive-haptic NAME` with its positionals and required options (the rest: `[options]`)."""
    words = [f"passive-haptic {name}"]
    optional = False
    for action in parser._actions:  # argparse keeps no public list of a parser's arguments
        if isinstance(action, argparse._HelpAction):
            continue
        if not action.option_strings:
            metavar = action.metavar or action.dest.upper()
            words.append(f"[{metavar} ...]" if action.nargs in ("*", "?") else str(metavar))
            if action.nargs == "+":
                words[-1] += " ..."
        elif action.required:
            metavar = action.metavar or action.dest.upper()
            words.append(f"{action.option_strings[-1]} {metavar}")
        else:
            optional = True
    return " ".join(words) + (" [options]" if optional else "")


def markdown() -> str:
    """The block: one row per command, its synopsis and its one-line help."""
    from passive_haptic.cli import app

    parser = app.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {choice.dest: choice.help for choice in sub._choices_actions}
    lines = ["| command | what it does |", "|---|---|"]
    for name, command in sub.choices.items():
        what = re.sub(r"\s+", " ", str(helps.get(name) or "")).replace("|", "\\|")
        lines.append(f"| `{_synopsis(name, command)}` | {what} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the commands block of README.md from the parser")
    parser.add_argument(
        "--update", type=pathlib.Path, metavar="README", help="rewrite the block in this file"
    )
    args = parser.parse_args(argv)
    block = markdown()
    if args.update:
        files.update_marked_block(args.update, BEGIN, END, block)
    else:
        sys.stdout.write(block + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
