"""`run --gif FILE`: an animation of the 2-D scene (links, path, wall, force arrows)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from passive_haptic import cli
from passive_haptic.cli import overrides
from passive_haptic.output.figures import scene
from passive_haptic.sim.runner import run_scenario


@pytest.mark.slow
@pytest.mark.parametrize("name", ["plain_wall_50hz", "five_bar_plain_wall"])
def test_a_short_run_writes_an_animated_gif(tmp_path, capsys, name):
    gif = tmp_path / "scene.gif"
    assert cli.main(["run", name, "--set", "duration_s=0.3", "--gif", str(gif)]) == 0
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 1
        assert im.n_frames == len(scene.frame_rows(np.arange(300) * 1e-3)[0])  # 1/25 s apart
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert first.shape == last.shape and not np.array_equal(first, last)  # the scene moves
    assert f"animation: {gif}" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.gif"]  # no temporary left


@pytest.mark.parametrize("name", ["plain_wall_50hz", "five_bar_pter_plain_wall"])
def test_write_gif_writes_the_frames_it_reports(tmp_path, name):
    result = run_scenario(overrides.load(name, ["duration_s=0.1"]))
    gif = tmp_path / "s.gif"
    frames = scene.write_gif(result, gif, max_frames=3, dpi=30)
    with Image.open(gif) as im:
        assert im.n_frames == frames == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.gif"]


def test_a_wrong_gif_name_fails_before_the_run(tmp_path, capsys):
    target = tmp_path / "scene.png"
    assert cli.main(["run", "plain_wall_50hz", "--gif", str(target)]) == 2
    assert "--gif" in capsys.readouterr().err and not target.exists()
    missing = tmp_path / "nowhere" / "scene.gif"
    assert cli.main(["run", "plain_wall_50hz", "--gif", str(missing)]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_frames_play_in_real_time_and_long_runs_are_sped_up():
    t = np.arange(2000) * 1e-3  # 2 s at 1 kHz
    rows, speedup = scene.frame_rows(t, fps=25.0)
    assert speedup == 1.0 and rows[0] == 0 and rows[-1] == len(t) - 1
    assert np.allclose(np.diff(t[rows])[:-1], 0.04)
    long_t = np.arange(600_000) * 1e-3  # 600 s
    rows, speedup = scene.frame_rows(long_t, fps=25.0, max_frames=500)
    assert len(rows) <= 501 and speedup == pytest.approx(600 * 25 / 499, rel=1e-3)
    assert scene.frame_rows(np.zeros(0))[0].size == 0


def test_arrows_are_log_scaled_along_the_force():
    vec = scene.arrow_vectors_mm(np.array([[1.0, 0.0], [0.0, -999.0], [0.0, 0.0], [np.nan, 1.0]]))
    assert vec[0] == pytest.approx([scene.ARROW_MM_PER_DECADE * np.log10(2.0), 0.0])
    assert vec[1] == pytest.approx([0.0, -3 * scene.ARROW_MM_PER_DECADE])
    assert np.all(vec[2] == 0.0) and np.all(np.isfinite(vec[3]))


@pytest.mark.parametrize("name", ["plain_wall_50hz", "five_bar_plain_wall"])
def test_the_links_reach_the_recorded_handle(name):
    result = run_scenario(overrides.load(name, ["duration_s=0.2"]))
    frames = scene.scene_frames(result)
    for segments, row in zip(frames.links_mm, frames.rows):
        tips = segments[:, 1]
        handle = frames.handle_mm[row]
        # Every chain ends at the handle (the five-bar's two, the arm's one).
        assert np.min(np.linalg.norm(tips - handle, axis=1)) < 1e-6
        ends = np.linalg.norm(tips - handle, axis=1) < 1e-6
        assert ends.sum() == (2 if name.startswith("five_bar") else 1)
