"""The report's limit section renders what the committed result files hold, cell by cell."""

import csv

from passive_haptic_lab.reproduction import limit

COLUMNS = [
    "run", "wall.stiffness_N_per_m", "wall.update_rate_hz", "seed", "controller",
    "smooth", "passive", "on_surface", "free", "all", "worst_criterion", "worst_bound",
    "missed_bounds", "git_commit", "error",
]  # fmt: skip


def _write_map(folder, rows):
    folder.mkdir(parents=True)
    with (folder / "map.csv").open("w", newline="", encoding="utf-8") as f:
        f.write("# provenance comment\n")
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        for i, r in enumerate(rows):
            w.writerow({"run": i, "git_commit": "a" * 40, "error": ""} | r)


def _row(k, rate, seed, ok, crit="", bound="", miss="{}"):
    flags = {c: "true" for c in ("smooth", "passive", "on_surface", "free")}
    if not ok:
        flags[crit] = "false"
    return {
        "wall.stiffness_N_per_m": k, "wall.update_rate_hz": rate, "seed": seed, "controller": "law",
        **flags, "all": "true" if ok else "false", "worst_criterion": "" if ok else crit,
        "worst_bound": bound, "missed_bounds": miss,
    }  # fmt: skip


def test_cells_show_passes_and_the_limiting_criterion(tmp_path):
    rows = [_row(1e5, 50, s, True) for s in (0, 1)] + [
        _row(1e3, 50, s, False, "on_surface", "on_surface: in ≤ s [mm]", '{"on_surface: in ≤ s [mm]": 0.5}')
        for s in (0, 1)
    ]
    _write_map(tmp_path / "map_plain_wall_50hz", rows)
    data = limit.compute(tmp_path)
    text = "\n".join(limit.render(data))
    assert "| 1e5 | **2/2** |" in text
    assert "| 1e3 | 0/2 on_surface: in |" in text
    assert "meets every criterion on every seed in 1 of 2 cells (k = 1e5 (every rate))" in text
    assert "limited by *on_surface* in 1 (k = 1e3 (every rate))" in text
    assert "aaaaaaaaaaaa" in text  # the commit the rows were made at


def test_a_missing_map_is_said_not_invented(tmp_path):
    text = "\n".join(limit.render(limit.compute(tmp_path)))
    assert "No map in docs/results" in text and "| k [N/m]" not in text


def test_the_shipped_limit_page_is_what_the_committed_results_give():
    """docs/limit.md is generated from docs/results (regenerate:
    `python -m passive_haptic_lab.reproduction.limit`); rendered here in memory (a file beside
    the page would be seen by the tests that read docs/ in parallel)."""
    fresh = limit.page_text(limit.compute(limit.RESULTS_DIR), limit.RESULTS_DIR, limit.PAGE)
    assert limit.PAGE.read_text(encoding="utf-8") == fresh
