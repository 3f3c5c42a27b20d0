"""The limit: the oracle beside the laws, the tilted walls by search, the renderable-stiffness maps.

The oracle runs and the maps take far longer than the rest of the report, so they are made by
their own commands into `docs/results/` (every row carries its provenance: package version,
commit, seed, overrides) and this module renders them, running nothing:

    passive-haptic suite --controllers oracle --workers 2 --out docs/results/suite_oracle.csv
    python -m passive_haptic_lab.experiments.tilted_wall_oracle --rates 50 --seeds 0-5 \
        --out docs/results/tilted_oracle_50hz
    python -m passive_haptic_lab.experiments.tilted_wall_oracle --rates 20 --seeds 0-5 \
        --out docs/results/tilted_oracle_20hz    # run as seeds 0-2 and 3-5, the rows merged
    passive-haptic map plain_wall_50hz --controllers none,tdpc,direct,indirect,direct_impedance,\
        indirect_robust,sdof,band --workers 2 --out docs/results/map_plain_wall_50hz
    passive-haptic map disc_convex --controllers ... --out docs/results/map_disc_convex
    python -m passive_haptic_lab.reproduction.limit --figure # docs/limit.md and its figure

`compute(results_dir)` reads what is there (a missing file leaves its part out, and the page
says so); `render(data)` writes the Markdown from that data only; the report links the page
(`tests/test_limit_section.py` keeps docs/limit.md equal to what the committed files give).
"""

from __future__ import annotations

import csv
import os
import pathlib
from typing import Any

from passive_haptic.suite import stiffness_map

ROOT = pathlib.Path(__file__).resolve().parents[2]
RESULTS_DIR = ROOT / "docs" / "results"
PAGE = ROOT / "docs" / "limit.md"
TILTED = ("tilted_oracle_50hz.csv", "tilted_oracle_20hz.csv")
FIGURE = "limit_oracle.png"  # per task, the laws' surface error and chatter against the oracle's
MAP_FOLDERS = {  # folder in docs/results: what its heading says
    "map_plain_wall_50hz_oracle": "plain_wall_50hz, the oracle (privileged reference)",
    "map_plain_wall_50hz": "plain_wall_50hz, every built-in law",
    "map_disc_convex": "disc_convex, every built-in law",
}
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
            "scenario": folder.removeprefix("map_").removesuffix("_oracle"),
            "title": MAP_FOLDERS[folder],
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
    lines = ["## Renderable-stiffness maps", ""]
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
            f"### {data['title']}",
            "",
            *(
                [
                    "The oracle plans on the true wall and hand, not on the virtual environment's "
                    "held, k-scaled force, so neither k nor f_VE enters its commands: its map says "
                    "where the brakes can hold the handle on the surface, not how well a wall of "
                    "stiffness k is rendered (the criteria judge the surface, not the stiffness).",
                    "",
                ]
                if folder.endswith("_oracle")
                else []
            ),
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


def compute_oracle(results_dir: pathlib.Path) -> dict[str, Any] | None:
    """The oracle's suite rows beside the laws' (`suite.csv`): board shares, per-task `all`
    shares, and the limit table (`passive_haptic.suite.limit`)."""
    oracle_csv, laws_csv = results_dir / "suite_oracle.csv", results_dir / "suite.csv"
    if not oracle_csv.is_file() or not laws_csv.is_file():
        return None
    from passive_haptic import resources
    from passive_haptic.sim.resolution import load
    from passive_haptic.suite import leaderboard
    from passive_haptic.suite import limit as suite_limit

    oracle_rows, law_rows = _rows(oracle_csv), _rows(laws_csv)
    rows = oracle_rows + law_rows
    folder = resources.scenarios_dir() / "suite"
    scenarios = {s.name: s for s in (load(p) for p in sorted(folder.glob("*.toml")))}
    board = leaderboard.leaderboard(rows, scenarios)
    table = suite_limit.limit_table(rows, scenarios)
    return {
        "rows": rows,
        "scenarios": scenarios,
        "board": board,
        "table": table,
        "seeds": sorted({int(r["seed"]) for r in oracle_rows}),
        "commits": _commits(oracle_rows),
        "law_commits": _commits(law_rows),
        "wall_time_s": [float(r["wall_time_s"]) for r in oracle_rows if r.get("wall_time_s")],
    }


def compute_tilted(results_dir: pathlib.Path) -> dict[str, Any] | None:
    """The oracle on the plain wall turned −12° … +12°: per angle and rate, the share of seeds
    meeting each criterion and the tightest (or most missed) bound, judged as the experiment
    judges them (`tilted_wall_oracle.table`, each row against its own turned scenario)."""
    rows: list[dict[str, Any]] = []
    for name in TILTED:
        if (results_dir / name).is_file():
            rows += _rows(results_dir / name)
    if not rows:
        return None
    import passive_haptic as ph
    from passive_haptic.suite import sweep
    from passive_haptic_lab.experiments import tilted_wall_oracle as experiment

    base = ph.load_scenario("plain_wall_50hz")
    tasks, judged = [], []
    for i, row in enumerate(rows):
        angle, rate, seed = float(row["angle_deg"]), int(float(row["rate_hz"])), int(row["seed"])
        scenario = experiment.tilted(base, angle, rate, None).with_overrides({"seed": seed})
        tasks.append(sweep.Task(i, {}, "oracle", scenario))
        judged.append(row | {"run": i, "angle_deg": angle, "rate_hz": rate})
    return {"cells": experiment.table(judged, tasks), "commits": _commits(rows)}


def _flag(value: Any) -> bool:
    return str(value).strip().lower() in ("true", "1", "yes")


def compute(results_dir: pathlib.Path = RESULTS_DIR) -> dict[str, Any]:
    """Everything the page shows, read from `results_dir` (nothing is run here)."""
    return {
        "oracle": compute_oracle(results_dir),
        "tilted": compute_tilted(results_dir),
        "maps": compute_maps(results_dir),
        "link": "results",
    }


def render_oracle(oracle: dict[str, Any] | None) -> list[str]:
    lines = ["## The oracle beside the laws, per suite task", ""]
    if oracle is None:
        return lines + ["(No `suite_oracle.csv` in docs/results yet.)", ""]
    from passive_haptic.analysis import criteria

    lines += [
        "`oracle` is a privileged reference, not a deployable law: it knows the true state, the "
        "operator's model and the wall, and chooses the brake torques by predictive sampling over "
        "the brakes' displayable commands, rolling the saved run forward with the same tick "
        "(`passive_haptic/sim/oracle.py`, its cost and weights in the docstring). Its rows: seeds "
        f"{oracle['seeds'][0]}–{oracle['seeds'][-1]}, commit {', '.join(oracle['commits'])}; the laws' "
        f"rows: `docs/results/suite.csv`, commit {', '.join(oracle['law_commits'])}. A 4 s run of the "
        f"oracle took {min(oracle['wall_time_s']):.0f}–{max(oracle['wall_time_s']):.0f} s on one core.",
        "",
        "| controller | runs | " + " | ".join(criteria.CRITERIA) + " | all |",
        "|---|---|" + "---|" * (len(criteria.CRITERIA) + 1),
    ]
    for row in oracle["board"]:
        label = f"{row.controller}*" if row.controller == "oracle" else row.controller
        shares = " | ".join(f"{100 * row.shares[c]:.0f} %" for c in (*criteria.CRITERIA, criteria.ALL))
        lines.append(f"| {label} | {row.runs} | {shares} |")
    lines += ["", "\\* privileged reference, not a deployable law.", ""]
    lines += [
        "Per task, the share of seeds meeting all four criteria, and the oracle's tightest bound "
        "(its smallest mean margin, in the bound's unit; ≥ 0 met):",
        "",
    ]
    controllers = [r.controller for r in oracle["board"]]
    lines += ["| task | " + " | ".join(controllers) + " | oracle's tightest bound |",
              "|---|" + "---|" * (len(controllers) + 1)]  # fmt: skip
    above: list[str] = []
    below: list[str] = []
    open_tasks: list[str] = []
    for t in oracle["table"]:
        if not any(t.met[c][criteria.ALL] for c in t.met):
            open_tasks.append(t.task)
        best = max(t.met[c][criteria.ALL] for c in controllers if c != "oracle" and c in t.met)
        mine = t.met["oracle"][criteria.ALL]
        if mine != best:
            (above if mine > best else below).append(t.task)
        # a binary bound ("reached the surface": 0 when met) says nothing of how tight it is
        finite = {
            b: m
            for b, m in t.reference_margin.items()
            if m == m and not (b.endswith("reached the surface") and m >= 0)
        }
        tight = min(finite, key=lambda b: finite[b]) if finite else ""
        cells = [f"{100 * t.met.get(c, {}).get(criteria.ALL, float('nan')):.0f} %" for c in controllers]
        lines.append(
            f"| {t.task} | " + " | ".join(cells) + f" | {tight}: {finite.get(tight, float('nan')):+.3g} |"
        )
    lines += [
        "",
        "The oracle is a search, so what it reaches is a lower bound on the limit, not the limit: "
        + (
            f"it does better than every law on {', '.join(above)}; "
            if above
            else "it does better than every law on no task; "
        )
        + (
            f"worse than the best law on {', '.join(below)}, where the search is weaker than a written law; "
            if below
            else ""
        )
        + "on the others it ties the best law. "
        + (f"Where no run meets all four ({', '.join(open_tasks)}) the limit is open." if open_tasks else ""),
    ]
    if (RESULTS_DIR / FIGURE).is_file():
        lines += ["", f"![surface error and chatter against the oracle's](results/{FIGURE})"]
    lines += ["", "Every law's margin beside the oracle's, per bound: `passive-haptic suite "
              "--controllers oracle,...` prints it (`passive_haptic.suite.limit.format_limit`).", ""]  # fmt: skip
    return lines


def _misses_sentence(cells: list[dict[str, Any]]) -> str:
    """Where the oracle misses a criterion on some seed, and where it meets all on every seed."""
    from passive_haptic.analysis import criteria

    missed: list[str] = []
    clean: list[str] = []
    for c in cells:
        n = c["seeds"]
        gaps = [f"{k} on {n - round(c[k] * n)} of {n} seeds" for k in criteria.CRITERIA if c[k] < 1.0]
        where = f"{c['angle_deg']:+g}° at {c['rate_hz']:g} Hz"
        (missed if gaps else clean).append(f"{where} ({', '.join(gaps)})" if gaps else where)
    return (
        f"It meets every criterion on every seed run at {', '.join(clean)}; it misses at "
        f"{'; '.join(missed)}. The table gives each cell's counts and its tightest (or most "
        "missed) bound by the mean margin over seeds."
    )


def render_tilted(tilted: dict[str, Any] | None) -> list[str]:
    lines = ["## The tilted walls, answered by search", ""]
    if tilted is None:
        return lines + ["(No tilted-wall oracle runs in docs/results yet.)", ""]
    from passive_haptic.analysis import criteria

    every = all(c[criteria.ALL] == 1.0 for c in tilted["cells"])
    lines += [
        "The oracle on the paper's plain wall turned about the slide's start point "
        f"(commit {', '.join(tilted['commits'])}; `passive_haptic_lab/experiments/tilted_wall_oracle.py`). "
        + (
            "It meets every criterion at every angle and rate on every seed run: the walls turned "
            "down are within reach of a passive brake law, and the product makes no claim that "
            "they are not."
            if every
            else _misses_sentence(tilted["cells"])
        ),
        "",
        "| angle [°] | f_VE [Hz] | seeds | " + " | ".join(criteria.CRITERIA) + " | all | tightest bound |",
        "|---|---|---|" + "---|" * (len(criteria.CRITERIA) + 2),
    ]
    for c in tilted["cells"]:
        n = c["seeds"]
        met = " | ".join(f"{round(c[k] * n)}/{n}" for k in (*criteria.CRITERIA, criteria.ALL))
        margin = c["worst_margin"]
        tight = f"{c['worst_bound']}: " + ("missing" if margin != margin else f"{margin:+.3g}")
        lines.append(f"| {c['angle_deg']:+g} | {c['rate_hz']:g} | {n} | {met} | {tight} |")
    return lines + [""]


def render(data: dict[str, Any]) -> list[str]:
    """The page: the oracle beside the laws, the tilted walls, the maps."""
    lines = [
        "# The limit: what a passive brake law could reach",
        "",
        "Generated by `python -m passive_haptic_lab.reproduction.limit` from the files in "
        "`docs/results/` (the commands that made them: that module's docstring); never edited by "
        "hand. The leaderboard ranks the laws written so far; this page asks how far the best of "
        "them is from what the device allows, and maps which walls each law renders.",
        "",
    ]
    lines += render_oracle(data["oracle"])
    lines += render_tilted(data["tilted"])
    return lines + render_maps(data["maps"], data["link"])


def report_section() -> list[str]:
    """The report's pointer to the page (the page renders from committed files, the report
    from its own runs)."""
    return [
        "## The limit",
        "",
        "What a passive brake law could reach on each task (the privileged `oracle`), the walls "
        "turned −12° … +12° answered by search, and the renderable-stiffness map of every law: "
        "[limit.md](limit.md), generated from the result files in `docs/results/`.",
        "",
    ]


def main(argv: list[str] | None = None) -> int:
    import argparse

    from passive_haptic.output.files import atomic_path

    parser = argparse.ArgumentParser(description="docs/limit.md from the result files in docs/results")
    parser.add_argument("--results", type=pathlib.Path, default=RESULTS_DIR)
    parser.add_argument("--out", type=pathlib.Path, default=PAGE)
    parser.add_argument("--figure", action="store_true", help=f"also draw RESULTS/{FIGURE}")
    args = parser.parse_args(argv)
    data = compute(args.results)
    if args.figure and data["oracle"] is not None:
        from passive_haptic.suite import limit as suite_limit

        with atomic_path(args.results / FIGURE) as tmp:
            figure = suite_limit.limit_figure(data["oracle"]["rows"], data["oracle"]["scenarios"])
            figure.savefig(tmp, dpi=80, format="png")
    with atomic_path(args.out) as tmp:
        tmp.write_text(page_text(data, args.results, args.out), encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


def page_text(data: dict[str, Any], results_dir: pathlib.Path, page: pathlib.Path) -> str:
    """The page's Markdown for `compute(results_dir)`, its links relative to where `page` lies."""
    data = data | {"link": os.path.relpath(results_dir, page.parent)}
    return "\n".join(render(data)).rstrip() + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
