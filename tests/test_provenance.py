"""Every output's provenance (SPEC §9): `run --json`, the `--signals` CSV, the suite and sweep
tables and the report carry `package_version`, `git_commit`, `mujoco_version`,
`scenario_sha256`, `seed` and `overrides`; and `passive_haptic.build_physics(scenario)` is the
`Physics` a run compiles."""

import csv
import hashlib
import importlib.metadata
import json
import pathlib
import shutil
import subprocess

import mujoco
import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.cli.app import main as cli_main
from passive_haptic.output import provenance as prov
from passive_haptic.output.signals import column_names, read_csv
from passive_haptic.suite import sweep
from passive_haptic_lab.reproduction import render
from tests.conftest import ROOT, minimal_document

TASK = "plane_50hz"
SHORT = ["--set", "duration_s=0.3"]
HAS_GIT = shutil.which("git") is not None


def _sha256(path) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def _version() -> str:
    try:
        return importlib.metadata.version("passive_haptic")
    except importlib.metadata.PackageNotFoundError:  # imported from a source tree, not installed
        return ph.__version__


def _head_commit() -> str | None:
    if not HAS_GIT:
        return None
    out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, timeout=10)
    return out.stdout.strip() if out.returncode == 0 else None


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(prov.skip_comments(f)))


def test_run_json_has_the_provenance_object(tmp_path):
    out = tmp_path / "m.json"
    args = ["run", TASK, *SHORT, "--set", "seed=3", "--controller", "direct", "--json", str(out)]
    assert cli_main(args) == 0
    data = json.loads(out.read_text())
    assert data["scenario"] == TASK and data["controller"] == "direct" and "max_penetration_m" in data
    p = data["provenance"]
    assert list(p) == list(prov.FIELDS)
    assert p["package_version"] == _version()
    assert p["mujoco_version"] == mujoco.__version__
    assert p["scenario_sha256"] == _sha256(ph.load_scenario(TASK).source)
    assert p["seed"] == 3
    assert p["overrides"] == {"duration_s": 0.3, "seed": 3, "controller.kind": "direct"}
    assert p["git_commit"] == _head_commit()  # this checkout's HEAD (None without git)


def test_signals_csv_starts_with_the_provenance_and_still_reads_back(tmp_path):
    out, js = tmp_path / "s.csv", tmp_path / "m.json"
    assert cli_main(["run", TASK, *SHORT, "--signals", str(out), "--json", str(js)]) == 0
    lines = out.read_text(encoding="utf-8").splitlines()
    assert lines[: len(prov.FIELDS)] == [f"# {k}: {json.dumps(v)}" for k, v in prov.read_header(out).items()]
    assert lines[len(prov.FIELDS)].split(",") == column_names()
    assert prov.read_header(out) == json.loads(js.read_text())["provenance"]
    assert prov.read_header(out)["overrides"] == {"duration_s": 0.3}
    cols = read_csv(out)
    assert list(cols) == column_names() and len(cols["t_s"]) == 300
    assert np.loadtxt(out, delimiter=",", skiprows=len(prov.FIELDS) + 1).shape[0] == 300


def test_signals_parquet_carries_the_provenance_as_metadata(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "s.parquet"
    assert cli_main(["run", TASK, *SHORT, "--signals", str(out)]) == 0
    meta = {
        k.decode(): json.loads(v)
        for k, v in pq.read_schema(out).metadata.items()
        if k.decode() in prov.FIELDS
    }
    assert set(meta) == set(prov.FIELDS) and meta["overrides"] == {"duration_s": 0.3}


def test_suite_csv_carries_the_provenance_per_row(tmp_path):
    folder = tmp_path / "suite"
    folder.mkdir()
    task_file = ph.load_scenario(TASK).source
    shutil.copy(task_file, folder / f"{TASK}.toml")
    out = tmp_path / "r.csv"
    args = ["suite", str(folder), "--controllers", "none", "--seeds", "1", "--workers", "1", *SHORT]
    assert cli_main([*args, "--out", str(out)]) == 0
    (row,) = _rows(out)
    assert list(row)[-1] == "error" and row["error"] == ""
    assert row["package_version"] == _version()
    assert row["mujoco_version"] == mujoco.__version__
    assert row["git_commit"] == (_head_commit() or "")
    assert row["scenario_sha256"] == _sha256(task_file)
    assert row["seed"] == "1"
    assert json.loads(row["overrides"]) == {"duration_s": 0.3, "seed": 1, "controller.kind": "none"}


@pytest.mark.slow
def test_sweep_csv_carries_the_provenance_per_row(tmp_path):
    out = tmp_path / "s.csv"
    args = ["sweep", TASK, "--grid", "duration_s=0.2,0.3", "--controllers", "none", "--workers", "1"]
    assert cli_main([*args, "--out", str(out)]) == 0
    rows = _rows(out)
    assert [json.loads(r["overrides"]) for r in rows] == [
        {"duration_s": 0.2, "controller.kind": "none"},
        {"duration_s": 0.3, "controller.kind": "none"},
    ]
    seed = str(ph.load_scenario(TASK).seed)
    for row in rows:
        assert set(prov.FIELDS) <= set(row) and list(row)[-1] == "error"
        assert row["seed"] == seed and row["scenario_sha256"] == _sha256(ph.load_scenario(TASK).source)
        assert row["mujoco_version"] == mujoco.__version__
    assert not set(prov.FIELDS) & set(sweep.metric_columns([{"max_penetration_m": 0.0, **rows[0]}]))


def test_scenario_remembers_its_file_hash_and_every_override():
    base = ph.load_scenario(TASK)
    assert base.source_sha256 == _sha256(base.source) and base.overrides == ()
    s = base.with_overrides({"duration_s": 0.3}).with_overrides({"seed": 2, "duration_s": 0.4})
    assert s.source_sha256 == base.source_sha256 and s.duration_s == 0.4
    assert dict(s.overrides) == {"duration_s": 0.4, "seed": 2}
    p = prov.provenance(s, controller="indirect")
    assert p["seed"] == 2 and p["overrides"] == {"duration_s": 0.4, "seed": 2, "controller.kind": "indirect"}
    inline = ph.scenario_from_dict(minimal_document())
    assert inline.source_sha256 is None and prov.provenance(inline)["scenario_sha256"] is None


def test_git_commit_is_none_outside_a_checkout(tmp_path):
    copy = tmp_path / "passive_haptic"
    copy.mkdir()
    shutil.copy(pathlib.Path(ph.__file__), copy / "__init__.py")
    assert prov.git_commit(copy) is None
    assert prov.git_commit(tmp_path / "missing") is None
    assert prov.provenance(ph.load_scenario(TASK), directory=copy)["git_commit"] is None


@pytest.mark.skipif(not HAS_GIT, reason="git is not installed")
def test_git_commit_needs_the_package_tracked_by_the_checkout(tmp_path):
    """A copy inside some other repository (a virtualenv in a project) is not that project's
    commit; a tracked package is."""
    repo = tmp_path / "repo"
    for where in ("tracked", "untracked"):
        (repo / where / "passive_haptic").mkdir(parents=True)
        shutil.copy(pathlib.Path(ph.__file__), repo / where / "passive_haptic" / "__init__.py")
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@example.com", "-c", "commit.gpgsign=false"]
    subprocess.run([*git, "init", "-q"], cwd=repo, check=True, timeout=10)
    subprocess.run([*git, "add", "tracked"], cwd=repo, check=True, timeout=10)
    subprocess.run([*git, "commit", "-q", "-m", "x"], cwd=repo, check=True, timeout=10)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout
    assert prov.git_commit(repo / "tracked" / "passive_haptic") == head.strip()
    assert prov.git_commit(repo / "untracked" / "passive_haptic") is None


def test_report_header_and_closing_section_carry_the_provenance():
    p = prov.software() | {"seed": [0, 1], "scenario_sha256": {"plain_wall_50hz": "ab" * 32}}
    text = render.render([], None, "fig", partial=True, provenance=p)
    head = text.split("## How to read it")[0]
    assert "`package_version`" in head and mujoco.__version__ in head and "noise seeds 0, 1" in head
    assert f"| `plain_wall_50hz` | `{'ab' * 32}` |" in text.split("## Provenance")[1]
    text = render.render([], None, "fig", partial=True, provenance=p | {"git_commit": None})
    assert "not run from a git checkout" in text
    assert "Provenance" not in render.render([], None, "fig", partial=True)


@pytest.mark.parametrize("name", [TASK, "five_bar_plain_wall"])
def test_build_physics_is_the_physics_a_run_compiles(name):
    scenario = ph.load_scenario(name).with_overrides({"duration_s": 0.05})
    physics = ph.build_physics(scenario)
    ran = ph.run_scenario(scenario).physics
    assert physics.model.opt.timestep == scenario.device.timestep_s == ran.model.opt.timestep
    assert np.array_equal(physics.model.tendon_solref_fri, ran.model.tendon_solref_fri)
    assert np.array_equal(physics.model.tendon_solimp_fri, ran.model.tendon_solimp_fri)
    assert physics.model.ntendon == ran.model.ntendon and physics.model.nq == ran.model.nq
    by_name = ph.build_physics(name)  # a shipped name (or a path) loads the scenario
    assert by_name.model.opt.timestep == scenario.device.timestep_s
    by_name.named.data.qpos["j1"] = 0.25  # a fresh copy: writing it leaves the next one alone
    again = ph.build_physics(pathlib.Path(scenario.source))  # keep it: named views hold weak refs
    assert again.named.data.qpos["j1"] != 0.25


def test_build_physics_bad_name_is_a_scenario_error():
    with pytest.raises(ph.ScenarioError, match="no such scenario"):
        ph.build_physics("no_such_scenario")
