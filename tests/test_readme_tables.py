"""README.md's leaderboard is generated from the committed suite results
(`python -m passive_haptic.suite.board_markdown --table-only --update README.md docs/results/suite.csv`)."""

import pytest

from passive_haptic.suite import board_markdown
from tests.conftest import ROOT


def test_readme_leaderboard_is_the_committed_suite_results():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split(board_markdown.BEGIN, 1)[1].split(board_markdown.END, 1)[0].strip()
    assert block == board_markdown.from_csv(ROOT / "docs" / "results" / "suite.csv", failures=False).strip()


def test_update_marked_block_keeps_the_rest(tmp_path):
    from passive_haptic.output import files

    page = tmp_path / "README.md"
    page.write_text(f"a\n{board_markdown.BEGIN}\nold\n{board_markdown.END}\nb\n", encoding="utf-8")
    files.update_marked_block(page, board_markdown.BEGIN, board_markdown.END, "new")
    assert page.read_text(encoding="utf-8") == f"a\n{board_markdown.BEGIN}\nnew\n{board_markdown.END}\nb\n"
    page.write_text("no markers\n", encoding="utf-8")
    with pytest.raises(ValueError, match="no <!-- leaderboard:begin -->"):
        files.update_marked_block(page, board_markdown.BEGIN, board_markdown.END, "new")


def test_readme_commands_table_is_the_parser():
    from passive_haptic.cli import commands_markdown

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split(commands_markdown.BEGIN, 1)[1].split(commands_markdown.END, 1)[0].strip()
    assert block == commands_markdown.markdown().strip()


def test_commands_table_names_every_command_and_its_required_options():
    from passive_haptic.cli import app, commands_markdown

    block = commands_markdown.markdown()
    for name in app.COMMANDS:
        assert f"| `passive-haptic {name}" in block
    assert "`passive-haptic sweep SCENARIO --grid KEY=V1,V2,... --out FILE.csv [options]`" in block


def test_readme_stays_short():
    assert len((ROOT / "README.md").read_text(encoding="utf-8").splitlines()) <= 200
