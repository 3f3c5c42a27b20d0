"""The one benchmark runner (`python -m benchmarks`): names, stamps, bad input, no machine paths."""

import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _run(*args):
    return subprocess.run(
        [sys.executable, "-m", "benchmarks", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )


def test_list_names_every_benchmark_module():
    from benchmarks.__main__ import BENCHMARKS

    out = _run("--list")
    assert out.returncode == 0, out.stderr
    for name, (module, _, _) in BENCHMARKS.items():
        assert name in out.stdout
        assert (ROOT / "benchmarks" / f"{module}.py").is_file()


def test_unknown_benchmark_is_named_and_exits_2():
    out = _run("no_such_bench")
    assert out.returncode == 2
    assert "unknown benchmark 'no_such_bench'" in out.stderr
    assert "Traceback" not in out.stderr


def test_stamp_names_version_commit_date_and_command():
    from benchmarks.__main__ import stamp

    line = stamp("python -m benchmarks bench")
    assert re.match(
        r"# passive_haptic \S+ · commit ([0-9a-f]{12}|none) · \d{4}-\d\d-\d\dT\d\d:\d\dZ · mujoco \S+ · "
        r"python -m benchmarks bench$",
        line,
    ), line


def test_runner_writes_the_stamped_output(tmp_path, monkeypatch):
    import types

    from benchmarks import __main__ as runner

    fake = types.ModuleType("benchmarks.fake_bench")
    fake.main = lambda: print("table row 1.00")  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "benchmarks.fake_bench", fake)
    monkeypatch.setitem(runner.BENCHMARKS, "fake_bench", ("fake_bench", "a test", "0 s"))
    monkeypatch.setattr(runner, "HERE", tmp_path)
    assert runner.main(["fake_bench"]) == 0
    text = (tmp_path / "fake_bench.txt").read_text(encoding="utf-8")
    first, second = text.splitlines()[:2]
    assert first.startswith("# passive_haptic ") and first.endswith("python -m benchmarks fake_bench")
    assert second == "table row 1.00"
    assert not list(tmp_path.glob("*.part"))


@pytest.mark.parametrize("path", sorted((ROOT / "benchmarks").glob("*.[tj][xs][to]*")), ids=lambda p: p.name)
def test_checked_in_outputs_hold_no_machine_paths(path):
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"(/work/|/home/|/Users/|/tmp/|[A-Z]:\\\\)", text), path.name
