"""README.md's leaderboard is generated from the committed suite results
(`python -m passive_haptic.studies.board_markdown --update README.md docs/results/suite.csv`)."""

from passive_haptic.studies import board_markdown
from tests.conftest import ROOT


def test_readme_leaderboard_is_the_committed_suite_results():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split(board_markdown.BEGIN, 1)[1].split(board_markdown.END, 1)[0].strip()
    assert block == board_markdown.from_csv(ROOT / "docs" / "results" / "suite.csv").strip()


def test_replace_block_keeps_the_rest():
    text = f"a\n{board_markdown.BEGIN}\nold\n{board_markdown.END}\nb\n"
    assert (
        board_markdown.replace_block(text, "new")
        == f"a\n{board_markdown.BEGIN}\nnew\n{board_markdown.END}\nb\n"
    )
