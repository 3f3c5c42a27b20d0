"""The `oracle` (privileged reference, not a deployable law): the Core's command hook, the
rollout cost, the search against brute-force enumeration, determinism, the labels, and (slow) its
score against every built-in law on the plain walls and a run on a five-bar task."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic import resources
from passive_haptic.analysis import criteria, metrics
from passive_haptic.control.controllers import BUILTIN, registry
from passive_haptic.world import walls
from passive_haptic.sim import oracle
from passive_haptic.sim.core import Core
from passive_haptic.sim.recording import layout


def _short(name="plain_wall_50hz", duration_s=0.2, **overrides):
    return ph.load_scenario(name).with_overrides({"duration_s": duration_s, **overrides})


# -- the Core's command hook -------------------------------------------------------------------
def test_given_commands_drive_the_same_physics_as_the_fme_torques():
    """`end_tick(commands=c)` with the torques the `none` pipeline commands gives the same
    physics bit for bit (positions, velocities, brake torques, displayed force)."""
    scenario = _short(duration_s=0.15)
    ref = ph.run_scenario(scenario, controller="none").recording
    core = Core(scenario, "none")
    tau_max = scenario.device.brake_max_torque_N_m
    for _ in range(scenario.n_ticks):
        core.begin_tick()
        cmd = [min(abs(t), tau_max) for t in core.tick_context.tau_out]
        core.end_tick(commands=cmd)
    core.recording.n = core.k
    rec = core.recording
    assert (ref["brake_command_N_m"] != 0).any(), "the run never braked: nothing compared"
    for name in ("handle_pos_m", "handle_vel_m_per_s", "brake_torque_N_m", "displayed_force_N"):
        assert np.array_equal(rec[name], ref[name]), name
    assert np.array_equal(rec["brake_command_N_m"], ref["brake_command_N_m"])


def test_given_commands_are_clipped_and_bad_ones_refused():
    core = Core(_short(), "none")
    core.begin_tick()
    core.end_tick(commands=[-0.5, 7.0])
    row = core.recording.table[0, core.recording.columns["brake_command_N_m"]]
    assert row.tolist() == [0.0, core.scenario.device.brake_max_torque_N_m]
    assert core.recording.table[0, core.recording.columns["alpha"]] == 0.5
    core.begin_tick()
    with pytest.raises(ValueError, match="non-finite brake command"):
        core.end_tick(commands=[math.nan, 0.0])
    with pytest.raises(ValueError, match="3 brake commands for a device with 2 brakes"):
        core.end_tick(commands=[0.0, 0.0, 0.0])


# -- the cost ----------------------------------------------------------------------------------
def _rows(scenario, pos, vel=(0.0, 0.0), fh=(0.0, 1.5), w=None):
    """Synthetic recorded rows at positions `pos` (n, 2) with one velocity and hand force."""
    columns, width = layout(2)
    pos = np.asarray(pos, float)
    n = len(pos)
    rows = np.zeros((n, width))
    rows[:, columns["t_s"]] = 1.0 + np.arange(n) * scenario.control_period_s
    rows[:, columns["handle_pos_m"]] = pos
    rows[:, columns["handle_vel_m_per_s"]] = vel
    rows[:, columns["hand_force_N"]] = fh
    wall = walls.make_wall(scenario.wall)
    rows[:, columns["penetration_m"]] = wall.penetration(pos)
    rows[:, columns["passivity_displayed_J"]] = 0.0 if w is None else w
    return rows, columns


def _cost(scenario):
    return oracle.Cost(scenario, walls.make_wall(scenario.wall), layout(2)[0])


def _pressing_history():
    return oracle.History(scanned=1000, first_contact_t_s=0.5, armed=False, entries=1)


def test_cost_is_small_on_the_surface_at_the_reference_speed_and_grows_with_each_criterion():
    scenario = ph.load_scenario("plain_wall_50hz")
    cost = _cost(scenario)
    v = cost.v
    assert v == pytest.approx(0.03, rel=0.02)
    y0 = 0.225
    on = np.column_stack((np.linspace(0.06, 0.061, 30), np.full(30, y0 + 1e-5)))
    rows, _ = _rows(scenario, on, vel=(v, 0.0))
    good = cost.terms(rows, _pressing_history(), 0.0)
    assert all(value < 1e-3 for value in good.values()), good
    # 2 mm deep: beyond s = 1 mm.
    deep, _ = _rows(scenario, on + [0.0, 0.002], vel=(v, 0.0))
    t = cost.terms(deep, _pressing_history(), 0.0)
    assert t["surface"] == pytest.approx(4.0, rel=0.02) and t["surface_excess"] == pytest.approx(
        1.0, rel=0.05
    )
    # 2 mm off the surface while pressing.
    off, _ = _rows(scenario, on - [0.0, 0.002], vel=(v, 0.0))
    t = cost.terms(off, _pressing_history(), 0.0)
    assert t["surface"] == pytest.approx(4.0, rel=0.02) and t["surface_excess"] == pytest.approx(
        1.0, rel=0.05
    )
    # Chatter at v/10 normal speed costs 1 per tick; stall when crawling.
    chat, _ = _rows(scenario, on, vel=(v, v / 10))
    assert cost.terms(chat, _pressing_history(), 0.0)["chatter"] == pytest.approx(1.0)
    stuck, _ = _rows(scenario, on, vel=(0.0, 0.0))
    assert cost.terms(stuck, _pressing_history(), 0.0)["stall"] == pytest.approx(1.0)
    # Drag: the hand pulling F/2 along the wall costs 1 per tick.
    drag, _ = _rows(scenario, on, vel=(v, 0.0), fh=(1.5, 1.5))
    assert cost.terms(drag, _pressing_history(), 0.0)["drag"] == pytest.approx(1.0)
    # Displayed energy: a drop of F·s = 3 mJ costs 1.
    energy, _ = _rows(scenario, on, vel=(v, 0.0), w=np.linspace(0.0, -3e-3, 30))
    assert cost.terms(energy, _pressing_history(), 0.0)["energy"] == pytest.approx(1.0)
    assert cost.terms(energy, _pressing_history(), 1e-3)["energy"] == pytest.approx(4.0 / 3.0)


def test_cost_counts_reentries_not_the_first_entry():
    scenario = ph.load_scenario("plain_wall_50hz")
    cost = _cost(scenario)
    y = np.array([0.2245, 0.2252, 0.2245, 0.2252, 0.2245, 0.2252])
    pos = np.column_stack((np.full(6, 0.06), y))
    rows, columns = _rows(scenario, pos)
    gap = 0.225 - y
    assert len(metrics.contact_entries(rows[:, columns["penetration_m"]], gap)) == 3
    assert cost.terms(rows, oracle.History(), 0.0)["entries"] == 2.0  # the first entry is free
    assert cost.terms(rows, _pressing_history(), 0.0)["entries"] == 3.0


# -- the search --------------------------------------------------------------------------------
ORACLE_TINY = {"controller.oracle_horizon_ticks": 4, "controller.oracle_knots": 1}
K0 = 60  # ticks of released brakes before the search: the handle is 1.5 mm from the wall


def _released_core(scenario, ticks):
    core = Core(scenario, "oracle")
    for _ in range(ticks):
        core.begin_tick()
        core.end_tick(commands=[0.0] * core.nb)
    core.recording.n = core.k
    return core


def _history_of(core):
    rec = core.recording
    pen = rec["penetration_m"]
    gap = core.wall.signed_gap(rec["handle_pos_m"])
    entries = metrics.contact_entries(pen, gap)
    first = float(rec["t_s"][int(np.argmax(pen > 0))]) if (pen > 0).any() else None
    armed = True
    for g in (-gap).tolist():
        if armed and g > metrics.CONTACT_HYSTERESIS_M:
            armed = False
        elif not armed and -g > metrics.CONTACT_HYSTERESIS_M:
            armed = True
    return oracle.History(core.k, first, armed, len(entries))


def _brute_force_cost(scenario, cand, k0):
    """J of a candidate by a fresh run from tick 0 (no snapshot, no rollout copy)."""
    core = _released_core(scenario, k0)
    history, w_before = _history_of(core), core.passivity_disp
    cost = _cost(scenario)
    balance = oracle.Balance(core, cost)
    H, K = core.controller.horizon_ticks, core.controller.knots
    tau = scenario.device.brake_max_torque_N_m
    for row in oracle.interpolation(H, K) @ cand.levels:
        core.begin_tick()
        oracle.apply(core, balance, row.tolist(), cand.full.tolist(), tau)
    return cost(core.recording.table[k0 : k0 + H], history, w_before)


def _grid(knots):
    """Per brake: a level 0 or 1 at each knot, or held full: (2^K + 1)² candidates."""
    per_brake = [(lv, False) for lv in itertools.product((0.0, 1.0), repeat=knots)] + [((0.0,) * knots, True)]
    return [
        oracle.Candidate(np.array([a[0], b[0]], float).T.copy(), np.array([a[1], b[1]]))
        for a, b in itertools.product(per_brake, repeat=2)
    ]


@pytest.mark.parametrize("k0", [80, 95])
def test_search_equals_brute_force_enumeration_of_a_tiny_horizon(k0):
    """Horizon 2 ticks, two knots (one per tick), per brake release / balance (ℓ = 1) per tick or
    full: 25 plans; the search (rollouts on a restored copy) picks the plan that fresh runs from
    tick 0 rank first, with the same cost bit for bit."""
    scenario = _short(
        duration_s=0.2,
        **{
            "controller.oracle_horizon_ticks": 2,
            "controller.oracle_knots": 2,
            "controller.oracle_replan_ticks": 1,
        },
    )
    grid = _grid(2)
    assert len(grid) == 25
    core = _released_core(scenario, k0)
    planner = oracle.Planner(core)
    best = planner.search(grid[0], None, _history_of(core), cands=grid)
    brute = [_brute_force_cost(scenario, cand, k0) for cand in grid]
    assert len(set(brute)) > 2, "every plan costs the same: the case decides nothing"
    chosen = grid[int(np.argmin(brute))]
    assert np.array_equal(best.levels, chosen.levels) and np.array_equal(best.full, chosen.full)
    assert planner.best_cost == min(brute)


def test_sampling_search_is_no_worse_than_the_exhaustive_release_or_full_plans():
    """With constant levels (K = 1) and no random samples, the structured candidates from a
    released nominal hold every release/full combination: the search's best is the brute-force
    optimum over those four plans or better (it also tries ℓ = 1), and random samples never make
    it worse."""
    scenario = _short(duration_s=0.2, **ORACLE_TINY)
    core = _released_core(scenario, K0)
    planner = oracle.Planner(core)
    core.controller.samples = 0
    released = oracle.Candidate(np.zeros((1, 2)), np.zeros(2, dtype=bool))
    planner.search(released, np.random.default_rng(0), _history_of(core))
    plans = [
        oracle.Candidate(np.zeros((1, 2)), np.array(f)) for f in itertools.product((False, True), repeat=2)
    ]
    brute = [_brute_force_cost(scenario, cand, K0) for cand in plans]
    assert len(set(brute)) > 1
    structured = planner.best_cost
    assert structured <= min(brute)
    core.controller.samples = 20
    planner.search(released, np.random.default_rng(0), _history_of(core))
    assert planner.best_cost <= structured


def test_plan_interpolation_and_shift():
    B = oracle.interpolation(5, 3)
    assert np.allclose(B @ np.array([0.0, 1.0, 0.0]), [0.0, 0.5, 1.0, 0.5, 0.0])
    assert np.allclose(B.sum(axis=1), 1.0)
    S = oracle.shift(5, 3, 2)  # two ticks later: knots at t = 2, 4, 4 (last held)
    assert np.allclose(S @ np.array([0.0, 1.0, 0.0]), [1.0, 0.0, 0.0])
    assert np.allclose(oracle.interpolation(4, 1), 1.0)


# -- runs --------------------------------------------------------------------------------------
def test_same_seed_same_run_and_snapshot_restores_the_search():
    scenario = _short(duration_s=0.12)
    a = ph.run_scenario(scenario, controller="oracle").recording
    b = ph.run_scenario(scenario, controller="oracle").recording
    assert np.array_equal(a.table[: a.n], b.table[: b.n])
    sim = ph.Simulation(scenario, controller="oracle")
    sim.step(70)
    saved = sim.snapshot()
    sim.step(50)
    first = sim.recording.table[70:120].copy()
    sim.restore(saved)
    sim.step(50)
    assert np.array_equal(sim.recording.table[70:120], first)


def test_oracle_is_registered_privileged_and_labelled():
    assert "oracle" in registry.names() and "oracle" not in BUILTIN
    assert registry.get("oracle").privileged
    with pytest.raises(ValueError):
        registry.unregister("oracle")
    out = subprocess.run(
        [sys.executable, "-m", "passive_haptic", "list"], capture_output=True, text=True, check=True
    ).stdout
    line = next(ln for ln in out.splitlines() if ln.split()[:1] == ["oracle"])
    assert "privileged reference, not a deployable law" in line


def test_cli_runs_the_oracle():
    out = subprocess.run(
        [sys.executable, "-m", "passive_haptic", "run", "plain_wall_50hz", "--controller", "oracle",
         "--set", "duration_s=0.1"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "oracle" in out.stdout


def _score(verdict):
    return sum(verdict[c] for c in criteria.CRITERIA)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["plain_wall_50hz", "plain_wall_20hz"])
def test_oracle_scores_at_least_as_well_as_every_builtin_law_on_the_plain_walls(name):
    """Over the first 1 s (the first contact at ~0.07 s, then 0.9 s of sliding: long enough
    that six of the eight laws miss a criterion, on both walls, as over 1.5 s). The full 4 s
    runs of every seed are `docs/results/suite_oracle.csv` (`plane_50hz`, `plane_20hz`)."""
    scenario = ph.load_scenario(name).with_overrides({"duration_s": 1.0})
    result = ph.run_scenario(scenario, controller="oracle")
    mine = ph.judge(result)
    for law in BUILTIN:
        theirs = ph.judge(ph.run_scenario(scenario, controller=law))
        assert _score(mine) >= _score(theirs), (law, mine, theirs)
        assert mine["all"] or not theirs["all"], (law, mine, theirs)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["suite_five_bar/plane_50hz", "suite_five_bar_pter/plane_50hz"])
def test_oracle_runs_on_a_five_bar_task(name):
    """The search on m = 2 and m = 4 brakes through its first contact (the oracle brakes on the
    approach: it reaches the wall at 0.19 s on two brakes, 0.33 s on four), with the shipped
    horizon and knots (what it plans, not how well: the plain walls' test above)."""
    scenario = ph.load_scenario(name).with_overrides({"duration_s": 0.4})
    result = ph.run_scenario(scenario, controller="oracle")
    assert result.completed
    rec = result.recording
    assert rec["brake_command_N_m"].shape[1] == (4 if "pter" in name else 2)
    assert (rec["penetration_m"] > 0).any(), "the oracle never reached the wall"
    assert rec["brake_energy_J"][-1] <= 0.0


# -- the limit on the board ----------------------------------------------------------------------
def _board_row(controller, task="plane", seed=0, **metrics):
    from tests.test_suite import _row

    return _row(controller=controller, task=task, seed=seed, **metrics)


def test_the_board_puts_the_oracle_on_top_marked_and_the_limit_sets_laws_beside_it():
    from passive_haptic.suite import leaderboard, limit

    task = ph.load_scenario("plain_wall_m8_50hz")
    rows = [
        _board_row("direct", chatter_rms_m_per_s=5e-3),
        _board_row("direct", seed=1, chatter_rms_m_per_s=7e-3),
        _board_row("oracle", chatter_rms_m_per_s=1e-3),
        _board_row("oracle", seed=1, chatter_rms_m_per_s=1e-3),
        _board_row("sdof", error="diverged"),
    ]
    board = leaderboard.leaderboard(rows, {"plane": task})
    assert [r.controller for r in board] == ["oracle", "direct", "sdof"]
    text = leaderboard.format_board(board)
    assert text.splitlines()[1].startswith("oracle*") and leaderboard.PRIVILEGED_NOTE in text
    assert "*" not in leaderboard.format_board(board[1:])
    (t,) = limit.limit_table(rows, {"plane": task})
    chatter = "smooth: chatter ≤ v/10 [mm/s]"
    v10 = criteria.thresholds(task, criteria.reference_speed(rows[0], task))["chatter_m_per_s"]
    assert t.reference_margin[chatter] == pytest.approx(1e3 * (v10 - 1e-3))
    assert t.difference["direct"][chatter] == pytest.approx(-5.0)  # 6 mm/s mean against 1 mm/s
    assert t.difference["sdof"][chatter] == -math.inf  # a failed run misses every bound
    assert t.met["oracle"]["all"] == 1.0 and t.met["direct"]["smooth"] == 0.0
    out = limit.format_limit([t])
    assert "privileged reference" in out and "-5" in out
    # No oracle run on a task: no limit row for it.
    assert limit.limit_table(rows[:2], {"plane": task}) == []


def test_suite_runs_the_oracle_only_when_asked(tmp_path, capsys):
    from passive_haptic.cli.app import main as cli_main
    from passive_haptic.cli.suite import parse_controllers

    assert "oracle" not in parse_controllers(None)
    assert parse_controllers("oracle,direct") == ["oracle", "direct"]
    folder = tmp_path / "suite"
    folder.mkdir()
    text = (resources.scenarios_dir() / "suite" / "plane_50hz.toml").read_text()
    (folder / "plane_50hz.toml").write_text(text.split("\n[expect]")[0] + "\n")
    out, plot = tmp_path / "r.csv", tmp_path / "limit.png"
    args = ["suite", str(folder), "--controllers", "direct,oracle", "--seeds", "0", "--workers", "1"]
    code = cli_main([*args, "--set", "duration_s=0.4", "--out", str(out), "--limit-plot", str(plot)])
    assert code == 0
    printed = capsys.readouterr().out
    assert printed.splitlines()[1].startswith("oracle*")
    assert "the limit: margins of the oracle" in printed
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code = cli_main(
        ["suite", str(folder), "--controllers", "direct", "--out", str(out), "--limit-plot", str(plot)]
    )
    assert code == 2
    assert "--limit-plot needs the oracle" in capsys.readouterr().err


def test_paths_that_cannot_plan_refuse_the_oracle():
    from passive_haptic.errors import ScenarioError
    from passive_haptic.sim.reference import run_reference
    from passive_haptic.environments.policies import ControllerPolicy

    scenario = _short()
    with pytest.raises(ScenarioError, match="privileged reference"):
        run_reference(scenario, controller="oracle")
    with pytest.raises(ScenarioError, match="privileged reference"):
        ControllerPolicy("oracle", scenario)


def test_a_replan_interval_beyond_the_horizon_is_bad_input():
    out = subprocess.run(
        [sys.executable, "-m", "passive_haptic", "run", "plain_wall_50hz", "--controller", "oracle",
         "--set", "controller.oracle_horizon_ticks=5", "--set", "controller.oracle_replan_ticks=6"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 2
    assert "'controller.oracle_replan_ticks' (6) must not exceed" in out.stderr
    assert "Traceback" not in out.stderr


def test_the_tilted_wall_sweep_turns_the_wall_as_the_shipped_m8_task():
    from passive_haptic_lab.experiments import tilted_wall_oracle as module

    shipped = ph.load_scenario("plain_wall_m8_20hz")
    mine = module.tilted(ph.load_scenario("plain_wall_50hz"), -8.0, 20, None)
    assert np.allclose(mine.wall.normal, shipped.wall.normal, atol=1e-12)
    assert np.allclose(mine.wall.point_m, shipped.wall.point_m)
    assert np.allclose(mine.operator.direction, shipped.operator.direction, atol=1e-12)
    assert mine.wall.update_rate_hz == 20
    tasks = module.build_tasks([-4.0, 4.0], [20, 50], [0, 1], duration_s=0.1)
    assert len(tasks) == 8 and {t.controller for t in tasks} == {"oracle"}
    assert {(t.params["angle_deg"], t.params["rate_hz"], t.params["seed"]) for t in tasks} == {
        (a, r, s) for a in (-4.0, 4.0) for r in (20, 50) for s in (0, 1)
    }
