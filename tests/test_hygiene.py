"""The project's checks as configured: CI runs every test (the `slow` ones too), mypy over the
whole package, the same commands as pre-commit; the `slow` marker is declared and used."""

import pathlib
import re
import shlex
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]
CI = ROOT / ".ci" / "run"
PRE_COMMIT = ROOT / ".pre-commit-config.yaml"


def _ci_commands(text: str) -> list[list[str]]:
    """The commands .ci/run runs (comments and blank lines left out)."""
    return [
        shlex.split(line) for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")
    ]


def _pre_commit_entries(text: str) -> dict[str, list[str]]:
    """{hook id: its entry, split} from the local hooks (a tiny reader for this file's shape)."""
    hooks, current = {}, None
    for line in text.splitlines():
        m = re.match(r"\s*- id:\s*(\S+)", line)
        if m:
            current = m.group(1)
        m = re.match(r"\s*entry:\s*(.+)", line)
        if m and current:
            hooks[current] = shlex.split(m.group(1))
    return hooks


def test_ci_runs_every_test_without_deselecting_slow_ones():
    pytest_lines = [c for c in _ci_commands(CI.read_text()) if c[:3] == ["python", "-m", "pytest"]]
    assert len(pytest_lines) == 1
    assert not {"-m", "-k", "--deselect", "--ignore"} & set(pytest_lines[0][3:]), pytest_lines[0]


def test_ci_and_pre_commit_run_mypy_over_the_whole_package():
    mypy = [c for c in _ci_commands(CI.read_text()) if c and c[0] == "mypy"]
    assert len(mypy) == 1 and mypy[0][-2:] == ["passive_haptic", "passive_haptic_lab"], mypy
    assert _pre_commit_entries(PRE_COMMIT.read_text())["mypy"] == mypy[0]


def test_pre_commit_runs_ruff_check_and_the_format_check():
    hooks = _pre_commit_entries(PRE_COMMIT.read_text())
    assert hooks["ruff"] == ["ruff", "check"]
    assert hooks["ruff-format"] == ["ruff", "format", "--check"]
    ci = CI.read_text()
    assert re.search(r"^ruff check passive_haptic passive_haptic_lab tests benchmarks examples$", ci, re.M)
    assert re.search(
        r"^ruff format --check passive_haptic passive_haptic_lab tests benchmarks examples$", ci, re.M
    )


def test_ruff_format_is_configured_at_the_lint_line_length():
    ruff = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]
    assert ruff["format"]["quote-style"] == "double"
    assert ruff["line-length"] == 110


def test_the_slow_marker_is_declared_and_used():
    markers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["markers"]
    assert any(m.startswith("slow:") for m in markers)
    used = [
        p.name
        for p in (ROOT / "tests").glob("test_*.py")
        if "@pytest.mark.slow" in p.read_text(encoding="utf-8")
    ]
    assert len(used) >= 3, used


def test_the_readers_see_what_they_are_given():
    """The helpers above are not vacuous."""
    assert _ci_commands("# x\nmypy --follow-imports=silent a\n\n") == [
        ["mypy", "--follow-imports=silent", "a"]
    ]
    yaml = "  - id: a\n    entry: ruff check\n  - id: b\n    entry: mypy x\n"
    assert _pre_commit_entries(yaml) == {"a": ["ruff", "check"], "b": ["mypy", "x"]}


def test_ci_runs_the_readme_test_command():
    """The README's second command ends in the test command CI runs, word for word."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    tests = [b for b in blocks if '".[test]"' in b]
    assert len(tests) == 1, tests
    readme_pytest = shlex.split(tests[0].split("&&")[-1])
    ci_pytest = [c for c in _ci_commands(CI.read_text()) if c[:3] == ["python", "-m", "pytest"]]
    assert ci_pytest == [readme_pytest]
