"""Re-tune `direct_impedance` and `indirect_robust` on the tuning set; report on both sets.

Issue 16, item 5. The sets are `passive_haptic_lab/tuning_sets.py` (committed before any
tuning). Every run is judged by `passive_haptic.judge` (smooth, passive, on_surface, free, all).

* `search`: for each law, a coordinate search on the *tuning set only*: from a start point, each
  constant in turn takes each of a few candidate values (others fixed) and keeps the best, two
  passes. Best = most runs meeting `all`, then most criterion passes summed over the four;
  a tie keeps the value in force. Every candidate's shares are printed. The candidates are
  dimensionless factors of quantities the law derives at run time from its device, its virtual
  environment and the measured hand force (the laws' docstrings say how), plus the laws'
  structural switches; none is a number of the shipped hand or wall.
* `report`: each law before (the laws of `--before REV`, run from a temporary git worktree of
  that commit) and after (the laws of this checkout, their defaults) on the tuning and the
  held-out set: the share of runs meeting each criterion and all; then, for the held-out set,
  every run after the re-tune with the criteria it fails and its metrics.
* `all`: search, then report, then whether the defaults in the code are the search's choice.

One process, one core (about 10 s for the tuning set, 25 s for the held-out set per law):

    python -m passive_haptic_lab.experiments.retune_extensions all --before fe035a4 \\
        > passive_haptic_lab/experiments/retune_extensions.txt
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
CRITERIA = ("smooth", "passive", "on_surface", "free", "all")
METRICS = (
    "first_contact_penetration_m",
    "surface_error_in_max_m",
    "surface_error_out_max_m",
    "contact_count",
    "chatter_rms_m_per_s",
    "stall_fraction",
    "passivity_displayed_min_J",
    "travel_fraction",
)
LAWS = ("direct_impedance", "indirect_robust")

# The search: start point and candidates per [controller] key, in search order. Start: the
# law's structure switches on, its constants at the values that reproduce the old law's numbers
# in the new, derived form (e.g. T_i = 0.05 s = 5.5 brake time constants of 9.1 ms).
SEARCH = {
    "direct_impedance": (
        {
            "local_contact": True,
            "first_contact_brake": True,
            "cancel_hand_force": "filtered",
            "reference_depth_counts": 8.0,
            "stiffness_ratio": 1.0,
            "damping_time_ratio": 5.0,
            "push_filter_ratio": 11.0,
            "tank_reserve_counts": 1.0,
        },
        {
            "local_contact": [True, False],
            "first_contact_brake": [True, False],
            "cancel_hand_force": ["filtered", "raw"],
            "reference_depth_counts": [4.0, 8.0, 16.0, 32.0],
            "stiffness_ratio": [0.25, 0.5, 1.0, 2.0, 4.0],
            "damping_time_ratio": [1.0, 2.5, 5.0, 10.0, 20.0],
            "push_filter_ratio": [3.0, 11.0, 33.0],
            "tank_reserve_counts": [0.0, 1.0, 4.0],
        },
    ),
    "indirect_robust": (
        {
            "local_contact": True,
            "select_brake": True,
            "depth_ratio": 0.6,
            "depth_gain": 1.5,
            "derivative_time_ratio": 1.1,
            "integral_time_ratio": 5.5,
            "rate_filter_ratio": 1.7,
            "stuck_rate_ratio": 1.0,
        },
        {
            "local_contact": [True, False],
            "select_brake": [True, False],
            "depth_ratio": [0.4, 0.6, 0.8, 0.9],
            "depth_gain": [0.5, 0.7, 1.0, 1.5, 2.0],
            "derivative_time_ratio": [0.0, 0.5, 1.1, 2.2, 4.4],
            "integral_time_ratio": [2.7, 5.5, 11.0, 22.0],
            "rate_filter_ratio": [1.7, 3.0, 5.7, 10.0, 20.0],
            "stuck_rate_ratio": [0.5, 1.0, 2.0],
        },
    ),
}
PASSES = 3


def _tuning_sets():
    """The sets, loaded from this checkout's file (also when `passive_haptic` is an older one)."""
    path = ROOT / "passive_haptic" / "studies" / "tuning_sets.py"
    spec = importlib.util.spec_from_file_location("_tuning_sets", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def evaluate(set_name: str, law: str, params: dict) -> list[dict]:
    """One row per case of the set: label, device, verdicts and metrics (failed runs: no metrics)."""
    import passive_haptic as ph

    ts = _tuning_sets()
    rows = []
    for case in ts.SETS[set_name]:
        scenario = ts.scenario(case).with_overrides({f"controller.{k}": v for k, v in params.items()})
        row = {"case": ts.label(case), "task": case[0]}
        try:
            result = ph.run_scenario(scenario, controller=law)
            row.update(ph.judge(result))
            row.update({k: result.metrics.get(k) for k in METRICS})
        except Exception as err:  # a run that fails meets no criterion
            row.update(dict.fromkeys(CRITERIA, False), error=f"{type(err).__name__}: {err}")
        rows.append(row)
    return rows


def counts(rows: list[dict]) -> dict[str, int]:
    return {c: sum(bool(r[c]) for r in rows) for c in CRITERIA}


def score(rows: list[dict]) -> tuple[int, int]:
    n = counts(rows)
    return n["all"], sum(n[c] for c in CRITERIA[:-1])


def _shares(rows: list[dict]) -> str:
    n, k = counts(rows), len(rows)
    return " ".join(f"{c} {n[c]:>2}/{k}" for c in CRITERIA)


def search(law: str, out) -> dict:
    """The coordinate search on the tuning set; prints every candidate; returns the best point."""
    start, candidates = SEARCH[law]
    point = dict(start)
    cache: dict[str, tuple[tuple[int, int], list[dict]]] = {}

    def run(p: dict):
        key = json.dumps(p, sort_keys=True)
        if key not in cache:
            rows = evaluate("tuning", law, p)
            cache[key] = (score(rows), rows)
        return cache[key]

    best_score, rows = run(point)
    print(f"\n## search: {law} (tuning set, {len(rows)} runs)", file=out)
    print(f"start {json.dumps(point)}\n  {_shares(rows)}", file=out)
    for n_pass in range(1, PASSES + 1):
        changed = False
        for key, values in candidates.items():
            for value in values:
                if value == point[key]:
                    continue
                trial = dict(point, **{key: value})
                trial_score, trial_rows = run(trial)
                mark = ""
                if trial_score > best_score:
                    point, best_score, changed, mark = trial, trial_score, True, "  <- better"
                print(f"pass {n_pass} {key} = {value!r:<12} {_shares(trial_rows)}{mark}", file=out)
            out.flush()
        if not changed:
            break
    print(f"chosen {json.dumps(point)}\n  {_shares(cache[json.dumps(point, sort_keys=True)][1])}", file=out)
    print(f"  ({len(cache)} configurations run)", file=out)
    return point


def _in_tree(rev: str, argv: list[str]) -> list[dict]:
    """This script's JSON-line output for `argv`, run on the package of commit `rev` (its tree
    exported to a temporary folder)."""
    with tempfile.TemporaryDirectory(prefix="retune_before_") as tmp:
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        env = dict(os.environ, PYTHONPATH=tmp, MUJOCO_GL="disabled")
        proc = subprocess.run(
            [sys.executable, __file__, *argv], env=env, check=True, capture_output=True, text=True, cwd=tmp
        )
        return [json.loads(line) for line in proc.stdout.splitlines() if line]


def _before_rows(rev: str, law: str) -> dict[str, list[dict]]:
    """Both sets under the laws of commit `rev`."""
    return {s: _in_tree(rev, ["evaluate", "--law", law, "--set", s]) for s in ("tuning", "held_out")}


# The measurements behind the corrected docstring statements (`claims`): (law, scenario,
# overrides). 5000 counts/rev: the case for "the tank cannot make the wall softer".
CLAIM_RUNS = [
    (law, name, {"device.encoder_counts_per_rev": 5000, "controller.impedance_energy_tank": tank})
    for law in ("direct_impedance",)
    for name in ("plain_wall_50hz", "plain_wall_20hz")
    for tank in (True, False)
] + [
    ("indirect_robust", name, {})
    for name in ("plain_wall_50hz", "plain_wall_20hz", "suite/friction_wall", "suite/disc_convex")
]


def _drawdown(w) -> float:
    """The largest fall of an observer after a peak, max over t of (max_{t' ≤ t} W(t') − W(t))."""
    import numpy as np

    w = np.asarray(w, float)
    return float(np.max(np.maximum.accumulate(w) - w)) if len(w) else 0.0


def claim_rows() -> list[dict]:
    """One row per CLAIM_RUNS entry: the depth and the observers' largest falls (seed 0)."""
    import passive_haptic as ph

    rows = []
    for law, name, overrides in CLAIM_RUNS:
        result = ph.run_scenario(ph.load_scenario(name).with_overrides(overrides), controller=law)
        rec = result.recording
        rows.append(
            {
                "law": law,
                "scenario": name,
                "overrides": overrides,
                "max_penetration_m": result.metrics["max_penetration_m"],
                "drawdown_command_J": _drawdown(rec["passivity_J"]),
                "drawdown_displayed_J": _drawdown(rec["passivity_displayed_J"]),
                "passivity_displayed_min_J": result.metrics["passivity_displayed_min_J"],
            }
        )
    return rows


def normal_counts() -> list[tuple[str, float, float, float]]:
    """(task, min, median, max) of one encoder count along n at the handle, in contact, per
    device (the `normal_count_m` every extension derives its depths from)."""
    import numpy as np

    import passive_haptic as ph
    from passive_haptic.control.controllers import registry
    from passive_haptic.control.controllers.local_contact import normal_count_m
    from passive_haptic.control.controllers.none import NoControl

    seen: list[float] = []

    class _Count(NoControl):
        name = "_retune_count"
        reads_device_arrays = True

        def alpha(self, s):
            if s.gap_m < 0.0:
                seen.append(normal_count_m(s, self.device.encoder_quantum_rad))
            return 1.0

    registry.register(_Count)
    out = []
    try:
        for task in (
            "suite/plane_50hz",
            "suite/square_corners",
            "suite_five_bar/plane_50hz",
            "suite_five_bar_pter/plane_50hz",
        ):
            seen.clear()
            ph.run_scenario(ph.load_scenario(task), controller=_Count.name)
            v = np.array(seen)
            out.append((task, float(v.min()), float(np.median(v)), float(v.max())))
    finally:
        registry.unregister(_Count.name)
    return out


def claims(before: str, out) -> None:
    """The measurements the corrected docstrings quote."""
    print("\n## measurements behind the corrected statements (seed 0)", file=out)
    print("\none encoder count of the handle along the wall normal, in contact (40000 counts/rev):", file=out)
    for task, lo, med, hi in normal_counts():
        print(f"  {task:<34} {1e6 * lo:.1f} … {1e6 * hi:.1f} µm (median {1e6 * med:.1f})", file=out)
    rows = {"before": _in_tree(before, ["claim-rows"]), "after": claim_rows()}
    print("\ndirect_impedance, 5000 counts/rev: max penetration with and without the energy tank", file=out)
    for when in ("before", "after"):
        for r in rows[when]:
            if r["law"] != "direct_impedance":
                continue
            tank = r["overrides"]["controller.impedance_energy_tank"]
            print(
                f"  {when:<7}{r['scenario']:<18} tank {'on ' if tank else 'off'} "
                f"max depth {1e3 * r['max_penetration_m']:.2f} mm, displayed W min "
                f"{1e3 * r['passivity_displayed_min_J']:.2f} mJ",
                file=out,
            )
    print(
        "\nindirect_robust: largest fall of the observers after a peak (energy given back in one"
        "\nexcursion or a run of them), command observer W (SPEC §5) and displayed observer",
        file=out,
    )
    for when in ("before", "after"):
        for r in rows[when]:
            if r["law"] != "indirect_robust":
                continue
            print(
                f"  {when:<7}{r['scenario']:<22} W {1e3 * r['drawdown_command_J']:.2f} mJ, "
                f"displayed {1e3 * r['drawdown_displayed_J']:.2f} mJ",
                file=out,
            )


def _fmt(row: dict) -> str:
    if row.get("error"):
        return row["error"][:80]

    def mm(k):
        v = row.get(k)
        return "nan" if v is None else f"{1e3 * v:.2f}"

    return (
        f"first {mm('first_contact_penetration_m')} in {mm('surface_error_in_max_m')} "
        f"out {mm('surface_error_out_max_m')} mm, n {row.get('contact_count')}, "
        f"chatter {mm('chatter_rms_m_per_s')} mm/s, stall {row.get('stall_fraction') or 0:.2f}, "
        f"W {mm('passivity_displayed_min_J')} mJ, travel {row.get('travel_fraction') or 0:.2f}"
    )


def report(before: str, out) -> None:
    """Before/after shares on both sets, then the held-out runs after the re-tune."""
    results = {}
    for law in LAWS:
        results[law] = {"before": _before_rows(before, law)}
        results[law]["after"] = {s: evaluate(s, law, {}) for s in ("tuning", "held_out")}
    print(f"\n## before ({before}) and after (this checkout's defaults)", file=out)
    print("share of runs meeting each criterion (runs meeting it / runs)\n", file=out)
    head = f"{'law':<17}{'set':<10}{'':<8}" + "".join(f"{c:>12}" for c in CRITERIA)
    print(head, file=out)
    for law in LAWS:
        for set_name in ("tuning", "held_out"):
            for when in ("before", "after"):
                rows = results[law][when][set_name]
                n, k = counts(rows), len(rows)
                cells = "".join(f"{f'{100 * n[c] / k:.0f}% ({n[c]})':>12}" for c in CRITERIA)
                print(f"{law:<17}{set_name:<10}{when:<8}{cells}", file=out)
        print(
            f"{'':<17}(tuning {len(results[law]['after']['tuning'])} runs, held-out "
            f"{len(results[law]['after']['held_out'])} runs)",
            file=out,
        )
    for law in LAWS:
        print(f"\n## {law}, held-out set: where it fails, before → after", file=out)
        rows_b = results[law]["before"]["held_out"]
        rows_a = results[law]["after"]["held_out"]
        for c in CRITERIA[:-1]:
            fb = sorted({r["task"] for r in rows_b if not r[c]})
            fa = sorted({r["task"] for r in rows_a if not r[c]})
            print(
                f"  {c:<11} before {sum(not r[c] for r in rows_b):>2} runs, after "
                f"{sum(not r[c] for r in rows_a):>2} runs: {', '.join(fa) or '-'}",
                file=out,
            )
            del fb
        print("\n  every held-out run, after (before's verdict in brackets):", file=out)
        for rb, ra in zip(rows_b, rows_a, strict=True):
            fails = [c for c in CRITERIA[:-1] if not ra[c]]
            was = "all" if rb["all"] else ",".join(c for c in CRITERIA[:-1] if not rb[c])
            verdict = "all" if ra["all"] else "fails " + ",".join(fails)
            print(f"  {ra['case']:<70} {verdict:<28} [{was}]  {_fmt(ra)}", file=out)


def _stamp(out) -> None:
    import mujoco

    def git(*args):
        try:
            return subprocess.run(
                ["git", "-C", str(ROOT), *args], capture_output=True, text=True
            ).stdout.strip()
        except OSError:
            return ""

    dirty = " (with uncommitted changes)" if git("status", "--porcelain", "--untracked-files=no") else ""
    print("# passive_haptic_lab/experiments/retune_extensions.py", file=out)
    print(f"# commit {git('rev-parse', 'HEAD') or 'unknown'}{dirty}", file=out)
    print(f"# date {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}", file=out)
    print(f"# mujoco {mujoco.__version__}, python {sys.version.split()[0]}", file=out)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("search", "report", "claims", "all", "evaluate", "claim-rows"))
    parser.add_argument("--before", default="fe035a4", help="the commit whose laws are 'before'")
    parser.add_argument("--law", choices=LAWS, help="one law only (search, evaluate)")
    parser.add_argument("--set", dest="set_name", default="tuning", help="evaluate: the set")
    args = parser.parse_args(argv)
    out = sys.stdout
    if args.mode == "evaluate":  # one set, JSON lines (used by `report` for the old laws)
        for row in evaluate(args.set_name, args.law, {}):
            print(json.dumps(row))
        return
    if args.mode == "claim-rows":  # JSON lines (used by `claims` for the old laws)
        for row in claim_rows():
            print(json.dumps(row))
        return
    _stamp(out)
    t0 = time.time()
    chosen = {}
    if args.mode in ("search", "all"):
        for law in [args.law] if args.law else LAWS:
            chosen[law] = search(law, out)
    if args.mode in ("report", "all"):
        report(args.before, out)
    if args.mode in ("claims", "all"):
        claims(args.before, out)
    if chosen:
        from passive_haptic.control.controllers import registry

        print("\n## the code's defaults against the search's choice", file=out)
        for law, point in chosen.items():
            defaults = {k.name: k.default for k in registry.get(law).PARAMETERS}
            diff = {k: (defaults.get(k), v) for k, v in point.items() if defaults.get(k) != v}
            print(f"  {law}: {'same' if not diff else f'differ (default, chosen): {diff}'}", file=out)
    print(f"\n# {time.time() - t0:.0f} s", file=out)


if __name__ == "__main__":
    main()
