"""`passive-haptic map` and `passive_haptic.suite.stiffness_map`: the renderable-stiffness map.

End to end through the CLI on a small grid (short runs), the verdicts checked against
`passive_haptic.judge` on a run made apart; bad input fails with a message and writes nothing;
the cell aggregation (share, worst criterion and bound) on synthetic rows whose expected
relative misses are worked out by hand; the figure on synthetic cells."""

import csv
import json
import math

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

import passive_haptic as ph
from passive_haptic import cli
from passive_haptic.analysis import criteria
from passive_haptic.cli.map import figure_name
from passive_haptic.control.controllers import Controller, registry
from passive_haptic.output.figures import stiffness_map as fig_mod
from passive_haptic.suite import stiffness_map as smap
from tests.conftest import SCENARIO_DIR

PLAIN = SCENARIO_DIR / "plain_wall_50hz.toml"
SHORT = ["--set", "duration_s=0.3"]


def _read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


# ---------------------------------------------------------------- the command, end to end


def test_cli_small_map_writes_csv_and_one_figure_per_law(tmp_path, capsys):
    out = tmp_path / "m"
    code = cli.main(
        [
            "map",
            "plain_wall_50hz",
            "--controllers",
            "none,direct",
            "--stiffness",
            "1e4,1e7",
            "--rates",
            "20,50",
            "--seeds",
            "0",
            "--workers",
            "2",
            *SHORT,
            "--out",
            str(out),
        ]
    )
    assert code == 0, capsys.readouterr().err
    rows = _read(out / "map.csv")
    assert len(rows) == 2 * 2 * 1 * 2  # k × f_VE × seeds × controllers
    assert list(rows[0])[:10] == [
        "run",
        "wall.stiffness_N_per_m",
        "wall.update_rate_hz",
        "seed",
        "controller",
        "smooth",
        "passive",
        "on_surface",
        "free",
        "all",
    ]
    assert list(rows[0])[-1] == "error"
    assert {"package_version", "git_commit", "mujoco_version", "scenario_sha256", "overrides"} <= set(rows[0])
    cells = {
        (r["controller"], float(r["wall.stiffness_N_per_m"]), float(r["wall.update_rate_hz"])) for r in rows
    }
    assert cells == {(c, k, f) for c in ("none", "direct") for k in (1e4, 1e7) for f in (20.0, 50.0)}
    for r in rows:
        assert r["error"] == "" and float(r["sim_time_s"]) == pytest.approx(0.3)
        assert json.loads(r["overrides"]) == {
            "duration_s": 0.3,
            "wall.stiffness_N_per_m": float(r["wall.stiffness_N_per_m"]),
            "wall.update_rate_hz": float(r["wall.update_rate_hz"]),
            "seed": 0,
            "controller.kind": r["controller"],
        }
        assert {r[c] for c in criteria.KEYS} <= {"true", "false"}
        assert (r["worst_criterion"] == "") == (r["all"] == "true")
    for name in ("none", "direct"):
        assert (out / f"map_{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["map.csv", "map_direct.png", "map_none.png"]
    printed = capsys.readouterr()
    assert "8/8" in printed.err
    assert "direct: seeds meeting all" in printed.out

    # The verdicts are the criteria's: one cell run apart and judged with passive_haptic.judge.
    row = next(r for r in rows if r["controller"] == "direct" and r["wall.update_rate_hz"] == "20.0")
    scenario = ph.load_scenario(PLAIN).with_overrides(
        {
            "duration_s": 0.3,
            "wall.stiffness_N_per_m": float(row["wall.stiffness_N_per_m"]),
            "wall.update_rate_hz": 20.0,
        }
    )
    verdict = ph.judge(ph.run_scenario(scenario, controller="direct"))
    assert {c: row[c] == "true" for c in criteria.KEYS} == verdict

    # map.csv read back aggregates to the same cells as the rows in memory would.
    back = smap.aggregate(rows, "direct")
    assert len(back) == 4 and all(c.seeds == 1 for c in back)
    assert [c.passed for c in back] == [int(r["all"] == "true") for r in rows if r["controller"] == "direct"]


def test_cli_damping_is_a_third_key(tmp_path):
    out = tmp_path / "m"
    args = ["map", str(PLAIN), "--controllers", "direct", "--stiffness", "1e5", "--rates", "50"]
    args += ["--damping", "0,200", "--seeds", "0", "--workers", "1", *SHORT, "--out", str(out)]
    assert cli.main(args) == 0
    rows = _read(out / "map.csv")
    assert [r["wall.damping_N_s_per_m"] for r in rows] == ["0.0", "200.0"]
    assert list(rows[0])[:5] == [
        "run",
        "wall.stiffness_N_per_m",
        "wall.update_rate_hz",
        "wall.damping_N_s_per_m",
        "seed",
    ]
    assert json.loads(rows[1]["overrides"])["wall.damping_N_s_per_m"] == 200.0
    assert (out / "map_direct.png").is_file()


@pytest.mark.parametrize(
    "args, match",
    [
        (["--controllers", "direct,bogus"], "unknown controller 'bogus'"),
        (["--controllers", "direct,"], "empty controller name"),
        (["--controllers", "direct", "--stiffness", "0"], "must be > 0"),
        (["--controllers", "direct", "--stiffness", "1e3,-1e5"], "must be > 0"),
        (["--controllers", "direct", "--stiffness", "1e3,stiff"], "'stiff' is not a number"),
        (["--controllers", "direct", "--stiffness", "1e3,,1e5"], "empty value"),
        (["--controllers", "direct", "--stiffness", "1e3,inf"], "not a finite number"),
        (["--controllers", "direct", "--rates", "0"], "--rates"),
        (["--controllers", "direct", "--rates", "30"], "does not divide the control rate"),
        (["--controllers", "direct", "--damping", "-5"], "must be ≥ 0"),
        (["--controllers", "direct", "--seeds", "3-1"], "reversed"),
        (["--controllers", "direct", "--workers", "0"], "--workers"),
        (["--controllers", "direct", "--set", "wall.stiffness_N_per_m=1e4"], "set by the map itself"),
        (["--controllers", "direct", "--set", "seed=3"], "set by the map itself"),
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, match):
    out = tmp_path / "m"
    assert cli.main(["map", str(PLAIN), *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    assert not out.exists()


def test_cli_controllers_are_required(tmp_path, capsys):
    out = tmp_path / "m"
    with pytest.raises(SystemExit) as exit_info:  # argparse's own exit, code 2 (cli/app.py)
        cli.main(["map", str(PLAIN), "--out", str(out)])
    assert exit_info.value.code == 2
    assert "--controllers" in capsys.readouterr().err
    assert not out.exists()


def test_cli_a_scenario_without_a_wall_is_bad_input(tmp_path, capsys):
    path = tmp_path / "free.toml"
    path.write_text('name = "free"\n[operator]\nkind = "slide"\n', encoding="utf-8")
    out = tmp_path / "m"
    assert cli.main(["map", str(path), "--controllers", "direct", "--out", str(out)]) == 2
    assert "[wall]" in capsys.readouterr().err
    assert not out.exists()


def test_cli_out_must_be_a_folder(tmp_path, capsys):
    out = tmp_path / "m.csv"
    out.write_text("keep me", encoding="utf-8")
    assert cli.main(["map", str(PLAIN), "--controllers", "direct", "--out", str(out)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert out.read_text(encoding="utf-8") == "keep me"


def test_check_wall_scenario_rejects_a_scenario_without_its_wall_table():
    scenario = ph.load_scenario(PLAIN)
    doc = {k: v for k, v in scenario.document.items() if k != "wall"}
    stripped = type(scenario)(**{**scenario.__dict__, "document": doc})
    with pytest.raises(ph.ScenarioError, match="not a wall scenario"):
        smap.check_wall_scenario(stripped)
    smap.check_wall_scenario(scenario)  # the shipped wall passes


class InterruptsThirdRun(Controller):
    """Simulates Ctrl-C (KeyboardInterrupt) midway through the third run it is used for."""

    name = "map_interrupts_third_run"
    runs = 0

    def reset(self):
        type(self).runs += 1

    def alpha(self, s):
        if type(self).runs == 3 and s.t_s > 0.1:
            raise KeyboardInterrupt
        return 1.0


def test_cli_ctrl_c_keeps_the_finished_runs_and_exits_130(tmp_path, capsys):
    ph.register(InterruptsThirdRun)
    InterruptsThirdRun.runs = 0
    out = tmp_path / "m"
    try:
        code = cli.main(
            [
                "map",
                str(PLAIN),
                "--controllers",
                InterruptsThirdRun.name,
                "--stiffness",
                "1e4,1e7",
                "--rates",
                "50",
                "--seeds",
                "0,1",
                "--workers",
                "1",
                *SHORT,
                "--out",
                str(out),
            ]
        )
    finally:
        registry.unregister(InterruptsThirdRun.name)
    assert code == 130
    rows = _read(out / "map.csv")
    assert [(r["wall.stiffness_N_per_m"], r["seed"]) for r in rows] == [("10000.0", "0"), ("10000.0", "1")]
    assert (out / figure_name(InterruptsThirdRun.name)).is_file()  # the unfinished cell drawn empty
    assert "interrupted: 2 of 4 runs written" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["map.csv", figure_name(InterruptsThirdRun.name)]


@pytest.mark.slow
def test_dask_path_gives_the_rows_of_the_process_pool(tmp_path):
    import distributed  # the test extra installs it

    args = ["map", str(PLAIN), "--controllers", "direct", "--stiffness", "1e4,1e7", "--rates", "50"]
    args += ["--seeds", "0", *SHORT]
    assert cli.main([*args, "--workers", "2", "--out", str(tmp_path / "local")]) == 0
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        assert (
            cli.main([*args, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")]) == 0
        )
    local, dask = _read(tmp_path / "local" / "map.csv"), _read(tmp_path / "dask" / "map.csv")
    skip = {"wall_time_s"}
    assert [{k: v for k, v in r.items() if k not in skip} for r in local] == [
        {k: v for k, v in r.items() if k not in skip} for r in dask
    ]


def test_figure_names_are_file_names():
    assert figure_name("direct") == "map_direct.png"
    assert figure_name("plugins/law.py:Law") == "map_plugins_law.py_Law.png"


# ---------------------------------------------------------------- judging and aggregation, synthetic
#
# plain_wall_50hz's operator: press depth d = 5 mm, F = 3 N, so s = d/5 = 1 mm, the passive
# bound F·s = 3 mJ and the drag bound F/2 = 1.5 N; the synthetic path (0.1 m over 4 s at
# travel 1.0) gives v = 0.025 m/s, so the chatter bound v/10 = 2.5 mm/s.

GOOD = {
    "contact_count": 1,
    "chatter_rms_m_per_s": 0.001,
    "stall_fraction": 0.0,
    "passivity_displayed_min_J": -0.001,
    "surface_error_rms_m": 0.0003,
    "surface_error_in_max_m": 0.0005,
    "surface_error_out_max_m": 0.0,
    "first_contact_penetration_m": 0.0008,
    "travel_fraction": 1.0,
    "tangential_distance_m": 0.1,
    "sim_time_s": 4.0,
    "mean_tangential_hand_force_N": 0.5,
    "wall_friction_drag_N": 0.0,
}
FIRST = GOOD | {"first_contact_penetration_m": 0.0019}  # 0.9 mm over s = 1 mm: r = 0.9
IN_SLIGHT = GOOD | {"surface_error_in_max_m": 0.0011}  # r = 0.1
CHATTER = GOOD | {"chatter_rms_m_per_s": 0.01}  # (10 − 2.5) / 2.5 = 3.0
DRAG = GOOD | {"mean_tangential_hand_force_N": 2.0}  # 0.5 N over 1.5 N: r = 1/3
ENTRIES = GOOD | {"contact_count": 5}  # 3 over 2: r = 1.5
NEVER = GOOD | {"surface_error_rms_m": math.nan}  # never reached the surface: r = ∞
# Held off the wall (as sdof does on the plain wall): no contact, so chatter and stall are
# undefined (NaN, r = ∞ each), and the displayed energy dips to −25.5 mJ: (25.5 − 3) / 3 = 7.5.
OFF_WALL = GOOD | {
    "contact_count": 0,
    "surface_error_rms_m": math.nan,
    "surface_error_in_max_m": 0.0,
    "first_contact_penetration_m": 0.0,
    "surface_error_out_max_m": 0.00076,
    "chatter_rms_m_per_s": math.nan,
    "stall_fraction": math.nan,
    "passivity_displayed_min_J": -0.0255,
}
FIRST_LABEL = "on_surface: first contact ≤ s [mm]"
CHATTER_LABEL = "smooth: chatter ≤ v/10 [mm/s]"


@pytest.fixture(scope="module")
def plain():
    return ph.load_scenario(PLAIN)


def _row(plain, k, f, metrics, seed=0, error="", controller="direct"):
    row = {
        smap.STIFFNESS_KEY: k,
        smap.RATE_KEY: f,
        "seed": seed,
        "controller": controller,
        **({} if error else metrics),
        "error": error,
    }
    return row | smap.judge_row(row, plain)


def test_judge_row_meets_all_on_a_good_run(plain):
    v = smap.judge_row(GOOD | {"controller": "direct", "error": ""}, plain)
    assert {c: v[c] for c in criteria.KEYS} == dict.fromkeys(criteria.KEYS, True)
    assert v["worst_criterion"] == "" and v["worst_bound"] == "" and v["missed_bounds"] == {}


def test_judge_row_relative_misses_are_the_hand_computed_ones(plain):
    v = smap.judge_row(FIRST | {"controller": "direct", "error": ""}, plain)
    assert (v["on_surface"], v["smooth"], v["passive"], v["free"], v["all"]) == (
        False,
        True,
        True,
        True,
        False,
    )
    assert v["missed_bounds"] == {FIRST_LABEL: pytest.approx(0.9)}
    both = CHATTER | {"mean_tangential_hand_force_N": 2.0, "controller": "direct", "error": ""}
    v = smap.judge_row(both, plain)
    assert v["missed_bounds"] == {
        CHATTER_LABEL: pytest.approx(3.0),
        "free: drag ≤ wall's + F/2 [N]": pytest.approx(1 / 3),
    }
    assert (v["worst_criterion"], v["worst_bound"]) == ("smooth", CHATTER_LABEL)
    v = smap.judge_row(ENTRIES | {"controller": "direct", "error": ""}, plain)
    assert v["missed_bounds"] == {"smooth: contacts ≤ 2": pytest.approx(1.5)}
    v = smap.judge_row(NEVER | {"controller": "direct", "error": ""}, plain)
    assert v["missed_bounds"] == {"on_surface: reached the surface": math.inf}
    v = smap.judge_row(OFF_WALL | {"controller": "direct", "error": ""}, plain)
    assert v["missed_bounds"] == {
        "on_surface: reached the surface": math.inf,
        CHATTER_LABEL: math.inf,
        "smooth: stall ≤ 0.2": math.inf,
        "passive: W_disp min ≥ −F·s [mJ]": pytest.approx(7.5),
    }
    # The cause, not its undefined consequences (smooth comes first in the criteria's order).
    assert (v["worst_criterion"], v["worst_bound"]) == ("on_surface", "on_surface: reached the surface")
    assert (v["smooth"], v["passive"], v["on_surface"]) == (False, False, False)


def test_every_bound_of_the_criteria_has_a_scale(plain):
    """A run missing every bound: each label of criteria.margins gets a positive relative miss
    (a new bound added to the criteria without a scale here fails this test)."""
    worst = {
        "contact_count": 9,
        "chatter_rms_m_per_s": 1.0,
        "stall_fraction": 1.0,
        "passivity_displayed_min_J": -1.0,
        "surface_error_rms_m": math.nan,
        "surface_error_in_max_m": 0.01,
        "surface_error_out_max_m": 0.01,
        "first_contact_penetration_m": 0.01,
        "travel_fraction": 0.1,
        "tangential_distance_m": 0.01,
        "sim_time_s": 4.0,
        "mean_tangential_hand_force_N": 10.0,
        "wall_friction_drag_N": 0.0,
    }
    misses = smap.relative_misses(worst, plain, "direct")
    assert set(misses) == set(criteria.margins(worst, plain, "direct"))
    assert all(r > 0 for r in misses.values())


def test_aggregate_a_cell_that_passes_and_cells_that_fail(plain, tmp_path):
    rows = [
        *(_row(plain, 1e5, 50.0, GOOD, seed=s) for s in range(3)),  # passes on every seed
        _row(plain, 1e7, 50.0, FIRST, 0),  # on_surface missed twice, smooth once (by more)
        _row(plain, 1e7, 50.0, IN_SLIGHT | {"chatter_rms_m_per_s": 0.01}, 1),
        _row(plain, 1e7, 50.0, GOOD, 2),
        _row(plain, 1e3, 50.0, FIRST, 0),  # one each: the larger relative miss (chatter 3.0)
        _row(plain, 1e3, 50.0, CHATTER, 1),
        _row(plain, 1e3, 20.0, FIRST, 0),  # a failed run beside a miss: the cell says error
        _row(plain, 1e3, 20.0, GOOD, 1, error="SimulationError: diverged"),
        _row(plain, 1e4, 20.0, NEVER, 0),  # never reached the surface (∞) beats 1.5
        _row(plain, 1e4, 20.0, ENTRIES, 1),
        _row(plain, 1e5, 50.0, FIRST, 0, controller="none"),  # another law: left out
    ]
    cells = {(c.stiffness_N_per_m, c.update_rate_hz): c for c in smap.aggregate(rows, "direct")}
    assert set(cells) == {(1e5, 50.0), (1e7, 50.0), (1e3, 50.0), (1e3, 20.0), (1e4, 20.0)}
    good = cells[(1e5, 50.0)]
    assert (good.seeds, good.passed, good.share, good.missed, good.worst_criterion) == (3, 3, 1.0, {}, "")
    mixed = cells[(1e7, 50.0)]
    assert (mixed.seeds, mixed.passed, mixed.missed) == (3, 1, {"on_surface": 2, "smooth": 1})
    assert (mixed.worst_criterion, mixed.worst_bound) == ("on_surface", FIRST_LABEL)
    tie = cells[(1e3, 50.0)]
    assert (tie.passed, tie.worst_criterion, tie.worst_bound) == (0, "smooth", CHATTER_LABEL)
    crashed = cells[(1e3, 20.0)]
    assert (crashed.passed, crashed.missed, crashed.worst_criterion, crashed.worst_bound) == (
        0,
        {"on_surface": 1, "error": 1},
        "error",
        "",
    )
    never = cells[(1e4, 20.0)]
    assert (never.worst_criterion, never.worst_bound) == ("on_surface", "on_surface: reached the surface")
    assert [c.controller for c in smap.aggregate(rows)].count("none") == 1

    # The same cells from map.csv as written and read back (CSV strings, JSON misses, null = ∞).
    smap.write_csv(tmp_path / "map.csv", rows, smap.MapGrid(seeds=[0, 1, 2]))
    back = smap.aggregate(_read(tmp_path / "map.csv"), "direct")
    assert [
        (c.stiffness_N_per_m, c.update_rate_hz, c.seeds, c.passed, c.missed, c.worst_criterion, c.worst_bound)
        for c in back
    ] == [
        (c.stiffness_N_per_m, c.update_rate_hz, c.seeds, c.passed, c.missed, c.worst_criterion, c.worst_bound)
        for c in cells.values()
    ]


@pytest.mark.parametrize(
    "text, option, kwargs, expected",
    [
        ("1e3,1e5, 1e7", "--stiffness", {}, [1e3, 1e5, 1e7]),
        ("20,50,20", "--rates", {}, [20.0, 50.0]),  # a repeat dropped, order kept
        ("0,200", "--damping", {"inclusive": True}, [0.0, 200.0]),
    ],
)
def test_parse_values(text, option, kwargs, expected):
    assert smap.parse_values(text, option, **kwargs) == expected


def test_parse_values_rejects_zero_unless_inclusive():
    with pytest.raises(ph.ScenarioError, match="--stiffness '0,1': 0 must be > 0"):
        smap.parse_values("0,1", "--stiffness")


# ---------------------------------------------------------------- the figure, synthetic


def _cell(k, f, seeds, passed, worst="", bound="", b=None):
    return smap.Cell("direct", k, f, b, seeds, passed, {}, worst, bound)


def test_map_figure_colours_cells_by_share_and_names_the_worst_criterion(tmp_path):
    cells = [
        _cell(1e3, 20.0, 2, 0, "on_surface", FIRST_LABEL),
        _cell(1e5, 20.0, 2, 2),
        _cell(1e3, 50.0, 2, 1, "smooth", CHATTER_LABEL),
        # (1e5, 50) has no cell: drawn grey, "no runs"
    ]
    fig = fig_mod.map_figure(cells, "direct", "plain_wall_50hz")
    assert isinstance(fig, Figure)
    panel = fig.axes[0]
    assert len(fig.axes) == 2  # one panel and the colour bar
    texts = {
        (round(t.get_position()[0]), round(t.get_position()[1])): t.get_text()
        for t in panel.texts
        if t.get_gid() == "map-cell"
    }
    assert texts == {
        (0, 0): "0/2\non_surface\nfirst contact",
        (1, 0): "2/2",
        (0, 1): "1/2\nsmooth\nchatter",
        (1, 1): "no runs",
    }
    image = panel.images[0]
    share = np.ma.filled(image.get_array().astype(float), np.nan)
    assert share[0, 0] == 0.0 and share[0, 1] == 1.0 and share[1, 0] == 0.5 and math.isnan(share[1, 1])
    cmap = image.get_cmap()
    assert image.to_rgba(1.0) == pytest.approx(cmap(1.0)) and image.to_rgba(0.0) == pytest.approx(cmap(0.0))
    assert to_rgba(cmap(1.0))[1] > to_rgba(cmap(1.0))[0]  # pass is green, fail red
    assert to_rgba(cmap(0.0))[0] > to_rgba(cmap(0.0))[1]
    assert [t.get_text() for t in panel.get_xticklabels()] == ["1e3", "1e5"]
    assert [t.get_text() for t in panel.get_yticklabels()] == ["20", "50"]
    assert fig.get_suptitle().startswith("direct on plain_wall_50hz\n")
    from passive_haptic.output.figures.compare import save_figure

    save_figure(fig, tmp_path / "m.png")
    assert (tmp_path / "m.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_map_figure_draws_a_panel_per_damping_value():
    cells = [_cell(1e3, 50.0, 1, 1, b=b) for b in (200.0, 0.0)]
    fig = fig_mod.map_figure(cells, "direct")
    titles = [ax.get_title() for ax in fig.axes[:2]]
    assert titles == ["wall damping b = 0 N·s/m", "wall damping b = 200 N·s/m"]
    assert len(fig.axes) == 3


def test_map_figure_needs_cells():
    with pytest.raises(ValueError, match="no cells"):
        fig_mod.map_figure([], "direct")


@pytest.mark.parametrize("value, text", [(1e3, "1e3"), (2.5e4, "2.5e4"), (1e7, "1e7"), (500.0, "500")])
def test_stiffness_text(value, text):
    assert fig_mod.stiffness_text(value) == text


def test_cli_controllers_whose_figures_would_collide_are_bad_input(tmp_path, capsys):
    class Colon(InterruptsThirdRun):
        name = "law:one"

    class Underscore(InterruptsThirdRun):
        name = "law_one"

    ph.register(Colon)
    ph.register(Underscore)
    out = tmp_path / "m"
    try:
        code = cli.main(["map", str(PLAIN), "--controllers", "law:one,law_one", "--out", str(out)])
    finally:
        registry.unregister(Colon.name)
        registry.unregister(Underscore.name)
    assert code == 2
    assert "would share the figure map_law_one.png" in capsys.readouterr().err
    assert not out.exists()
