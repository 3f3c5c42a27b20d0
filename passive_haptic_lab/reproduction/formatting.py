"""Number and Markdown-table formatting shared by the claims' prose and the report."""

from __future__ import annotations

import math

import numpy as np


# --------------------------------------------------------------------------------------------
# Formatting helpers


def fmt_number(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}g}"


def md_table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += [
        "| " + " | ".join(fmt_number(c) if not isinstance(c, str) else c for c in row) + " |" for row in rows
    ]
    return "\n".join(lines)


def md_escape(text: str) -> str:
    """`text` for one Markdown table cell (pipes escaped, one line)."""
    return text.replace("|", "\\|").replace("\n", " ")
