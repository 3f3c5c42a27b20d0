"""The scripts in examples/ run as a user would run them (a subprocess, from an empty folder)."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def _run(script, *args, cwd):
    env = os.environ | {
        "MUJOCO_GL": "disabled",
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.slow
def test_my_controller_registers_and_runs_beside_the_built_ins(tmp_path):
    done = _run("my_controller.py", "--duration", "1.0", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert [ln.split()[0] for ln in lines] == ["none", "soft_exit", "direct"]
    soft = lines[1]
    assert "alpha mean 1 " not in soft + " "  # its α is not the no-control α = 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_small_study_writes_its_png_into_the_given_folder(tmp_path):
    out = tmp_path / "out"
    done = _run("small_study.py", str(out), "--seeds", "2", "--duration", "0.5", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    png = out / "small_study.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert "F/T noise" in done.stdout
