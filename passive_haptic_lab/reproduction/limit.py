"""The report's "Limit" section: the oracle beside the laws, the tilted walls by search, the maps.

The oracle runs and the maps take far longer than the rest of the report, so they are made by
their own commands into `docs/results/` and this section renders them from those files (every
row carries its provenance: package version, commit, seed, overrides):

    passive-haptic suite --controllers oracle --workers 2 --out docs/results/suite_oracle.csv
    python -m passive_haptic_lab.experiments.tilted_wall_oracle --out docs/results/tilted_oracle.csv
    passive-haptic map plain_wall_50hz --controllers none,...,band --out docs/results/map_plain_wall_50hz
    passive-haptic map disc_convex --controllers none,...,band --out docs/results/map_disc_convex

`compute(results_dir)` reads what is there (a missing file leaves its part out, and the section
says so); `render(data, results_link)` writes the Markdown from that data only.
"""

from __future__ import annotations

import csv
import pathlib
from typing import Any

from passive_haptic.suite import stiffness_map

RESULTS_DIR = pathlib.Path(__file__).resolve().parents[2] / "docs" / "results"
MAP_FOLDERS = ("map_plain_wall_50hz", "map_disc_convex")
SHORT = {
    "smooth": "S",
    "passive": "P",
    "on_surface": "O",
    "free": "F",
    "error": "E",
}


def _k(stiffness_N_per_m: float) -> str:
    """1e4, not 1e+04."""
    return f"{stiffness_N_per_m:.0e}".replace("e+0", "e").replace("e+", "e")


def _rows(path: pathlib.Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _commits(rows: list[dict[str, str]]) -> list[str]:
    return sorted({(r.get("git_commit") or "none")[:12] for r in rows})


def compute_maps(results_dir: pathlib.Path) -> dict[str, Any]:
    """{map folder: {"scenario", "controllers", "stiffness", "rates", "cells", "commits", "seeds"}}."""
    out: dict[str, Any] = {}
    for folder in MAP_FOLDERS:
        path = results_dir / folder / "map.csv"
        if not path.is_file():
            continue
        rows = _rows(path)
        controllers = list(dict.fromkeys(r["controller"] for r in rows))
        cells = {
            (c.controller, c.stiffness_N_per_m, c.update_rate_hz): c for c in stiffness_map.aggregate(rows)
        }
        out[folder] = {
            "scenario": folder.removeprefix("map_"),
            "controllers": controllers,
            "stiffness": sorted({k for _, k, _ in cells}),
            "rates": sorted({f for _, _, f in cells}),
            "cells": cells,
            "seeds": sorted({int(r["seed"]) for r in rows}),
            "commits": _commits(rows),
        }
    return out


def _cell_text(cell: stiffness_map.Cell | None) -> str:
    if cell is None:
        return "–"
    if cell.passed == cell.seeds:
        return f"**{cell.passed}/{cell.seeds}**"
    bound = cell.worst_bound.split(":", 1)[1].strip() if ":" in cell.worst_bound else cell.worst_bound
    bound = bound.split(" ≤")[0].split(" ≥")[0]
    label = cell.worst_criterion if not bound else f"{cell.worst_criterion}: {bound}"
    return f"{cell.passed}/{cell.seeds} {label}"


def _regions(data: dict[str, Any], controller: str) -> str:
    """One sentence: where the law meets every criterion on every seed, and what limits it
    elsewhere (the worst criterion, with the cells it holds)."""
    cells = [data["cells"][key] for key in data["cells"] if key[0] == controller]
    passing = [c for c in cells if c.passed == c.seeds]
    limits: dict[str, list[stiffness_map.Cell]] = {}
    for c in cells:
        if c.passed < c.seeds:
            limits.setdefault(c.worst_criterion, []).append(c)

    def where(group: list[stiffness_map.Cell]) -> str:
        by_k: dict[float, list[float]] = {}
        for c in group:
            by_k.setdefault(c.stiffness_N_per_m, []).append(c.update_rate_hz)
        parts = []
        for k, rates in sorted(by_k.items()):
            rates_text = (
                "every rate"
                if len(rates) == len(data["rates"])
                else "/".join(f"{r:g}" for r in sorted(rates)) + " Hz"
            )
            parts.append(f"k = {_k(k)} ({rates_text})")
        return ", ".join(parts)

    text = f"meets every criterion on every seed in {len(passing)} of {len(cells)} cells"
    text += f" ({where(passing)})" if passing else ""
    for crit, group in sorted(limits.items(), key=lambda kv: -len(kv[1])):
        text += f"; limited by *{crit}* in {len(group)} ({where(group)})"
    return text + "."


def render_maps(maps: dict[str, Any], results_link: str) -> list[str]:
    """The maps part: per map, one table per law (k rows × rate columns, passes/seeds and the
    cell's worst criterion and bound), its heatmap, and what limits it where."""
    lines = ["### Renderable-stiffness maps", ""]
    if not maps:
        return lines + [
            "(No map in docs/results: run `passive-haptic map` as this section's module says.)",
            "",
        ]
    lines += [
        "Each cell is one wall stiffness k × virtual-environment rate f_VE, run on every seed and "
        "judged by the four criteria; a cell shows the runs meeting all of them over the seeds, "
        "and where some miss, the criterion missed by most seeds with its bound "
        "(`passive_haptic.suite.stiffness_map`). Bold: every seed meets all four.",
        "",
    ]
    for folder, data in maps.items():
        lines += [
            f"#### `{data['scenario']}`",
            "",
            f"Seeds {data['seeds'][0]}–{data['seeds'][-1]}; made at commit "
            f"{', '.join(data['commits'])} (`{results_link}/{folder}/map.csv`).",
            "",
        ]
        for controller in data["controllers"]:
            header = "| k [N/m] | " + " | ".join(f"{f:g} Hz" for f in data["rates"]) + " |"
            lines += [
                f"**{controller}** {_regions(data, controller)} "
                f"[heatmap]({results_link}/{folder}/map_{controller}.png)",
                "",
                header,
                "|---|" + "---|" * len(data["rates"]),
            ]
            for k in data["stiffness"]:
                row = [_cell_text(data["cells"].get((controller, k, f))) for f in data["rates"]]
                lines.append(f"| {_k(k)} | " + " | ".join(row) + " |")
            lines.append("")
    return lines


def compute(results_dir: pathlib.Path = RESULTS_DIR) -> dict[str, Any]:
    """Everything the section shows, read from `results_dir` (nothing is run here)."""
    return {"maps": compute_maps(results_dir), "link": "results"}


def render(data: dict[str, Any]) -> list[str]:
    """The section: the oracle beside the laws, the tilted walls, the maps."""
    lines = [
        "## The limit: what a passive law could reach",
        "",
        "The leaderboard ranks the laws written so far; this section asks how far the best of "
        "them is from what the device allows. The rows below come from files in "
        f"`{data['link']}/` made by the commands this section's module names "
        "(`passive_haptic_lab/reproduction/limit.py`); each row there carries its provenance.",
        "",
    ]
    return lines + render_maps(data["maps"], data["link"])
