"""The leaderboard as Markdown, from a suite CSV: the table the README shows, generated.

    python -m passive_haptic.suite.board_markdown docs/results/suite.csv [SUITE_DIR]

prints the block that README.md holds between `<!-- leaderboard:begin -->` and
`<!-- leaderboard:end -->`; `tests/test_readme_tables.py` regenerates it from the committed CSV
and compares. Regenerate both with:

    passive-haptic suite --workers 2 --out docs/results/suite.csv --plot docs/images/suite_board.png
    python -m passive_haptic.suite.board_markdown docs/results/suite.csv > /tmp/board.md

(then paste, or run `python -m passive_haptic.suite.board_markdown --table-only --update
README.md docs/results/suite.csv`).
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import sys

from passive_haptic.output import files
from typing import Iterable

from passive_haptic.suite.leaderboard import CRITERIA, BoardRow, leaderboard

BEGIN, END = "<!-- leaderboard:begin -->", "<!-- leaderboard:end -->"
LABELS = {
    "direct_impedance": "direct_impedance (extension)",
    "indirect_robust": "indirect_robust (extension)",
    "sdof": "sdof (peer)",
    "band": "band (peer)",
}


def read_rows(path: pathlib.Path) -> list[dict]:
    """The rows of a suite CSV (lines starting with `#` are provenance comments)."""
    with path.open(encoding="utf-8", newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def markdown(board: Iterable[BoardRow], failures: bool = True) -> str:
    """The board as a Markdown table, then (with `failures`) per controller the tasks it fails."""
    board = list(board)
    lines = [
        "| controller | runs | " + " | ".join(CRITERIA) + " | drag [N] |",
        "|---|---|" + "---|" * len(CRITERIA) + "---|",
    ]
    for row in board:
        shares = " | ".join(f"{100 * row.shares[c]:.0f} %" for c in CRITERIA)
        lines.append(
            f"| {LABELS.get(row.controller, row.controller)} | {row.runs} | {shares} | "
            f"{row.mean_tangential_hand_force_N:.2f} |"
        )
    if not failures:
        return "\n".join(lines)
    lines += ["", "Tasks failed (in any seed), per criterion:", ""]
    for row in board:
        parts = [f"*{c}*: {', '.join(tasks)}" for c, tasks in row.failing_tasks.items() if tasks]
        lines.append(f"- `{row.controller}`: " + ("; ".join(parts) if parts else "none"))
    return "\n".join(lines)


def from_csv(path: pathlib.Path, suite_dir: pathlib.Path | None = None, failures: bool = True) -> str:
    """The README block for a suite CSV whose tasks live in `suite_dir` (default: the shipped
    arm suite)."""
    from passive_haptic import resources
    from passive_haptic.sim.resolution import load

    folder = suite_dir or resources.scenarios_dir() / "suite"
    scenarios = {s.name: s for s in (load(p) for p in sorted(folder.glob("*.toml")))}
    return markdown(leaderboard(read_rows(path), scenarios), failures)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the leaderboard block of README.md from a suite CSV")
    parser.add_argument("csv", type=pathlib.Path)
    parser.add_argument("suite_dir", nargs="?", type=pathlib.Path)
    parser.add_argument(
        "--update", type=pathlib.Path, metavar="README", help="rewrite the block in this file"
    )
    parser.add_argument(
        "--table-only", action="store_true", help="the table without the tasks each law fails (README)"
    )
    args = parser.parse_args(argv)
    block = from_csv(args.csv, args.suite_dir, failures=not args.table_only)
    if args.update:
        files.update_marked_block(args.update, BEGIN, END, block)
    else:
        sys.stdout.write(block + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
