"""The progress displays (tqdm on stderr): whole lines in a log, in-place redraws on a terminal."""

from __future__ import annotations

import io

from passive_haptic.output import progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_log_gets_whole_lines_not_carriage_returns():
    log = io.StringIO()
    sweep = progress.SweepProgress(stream=log)
    for done in range(1, 21):
        sweep(done, 20, failed=1 if done > 15 else 0)
    text = log.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert " 1/20 runs" in lines[0]  # the first finished run opens the display
    assert " 20/20 runs, 1 failed" in lines[-1]
    # A line per tenth of the runs (2 of 20) and the last, not one per run; no line twice.
    counts = [int(line.split(" runs")[0].split()[-1].split("/")[0]) for line in lines]
    assert counts == sorted(set(counts)) and counts[-1] == 20
    assert len(lines) <= 12 and all(b - a >= 2 for a, b in zip(counts, counts[1:-1]))


def test_a_terminal_gets_a_bar_redrawn_in_place():
    tty = Terminal()
    sweep = progress.SweepProgress(stream=tty)
    for done in range(1, 4):
        sweep(done, 3, failed=0)
    text = tty.getvalue()
    assert text.count("\r") >= 2 and text.endswith("\n")
    assert "3/3 runs" in text


def test_line_stream_drops_padding_blank_redraws_and_repeats():
    out = io.StringIO()
    stream = progress.LineStream(out)
    stream.write("\rfirst   ")
    stream.write("\rfirst")  # the close-time redraw of the same state
    stream.write("\r      \r")
    stream.write("\rsecond\n")
    assert out.getvalue() == "first\nsecond\n"


def test_run_progress_opens_at_the_first_report_and_names_simulated_seconds(monkeypatch):
    log = io.StringIO()
    monkeypatch.setattr("sys.stderr", log)
    run = progress.RunProgress("plain", 3.0)
    assert log.getvalue() == ""  # nothing before the control loop reports
    run(0.25)
    first = log.getvalue().splitlines()[0]
    assert first.startswith("plain:  25% of 3 s simulated")
    run(1.0)
    run.close()
    assert log.getvalue().splitlines()[-1].startswith("plain: 100% of 3 s simulated")
    run.close()  # twice is harmless


def test_a_disabled_bar_writes_nothing():
    log = io.StringIO()
    bar = progress.bar(total=10, enabled=False, stream=log)
    bar.update(5)
    bar.close()
    assert log.getvalue() == ""


def test_run_shows_a_bar_in_a_log_only_when_asked():
    from passive_haptic.cli.overrides import load
    from passive_haptic.cli.run import _progress

    scenario = load("plain_wall_50hz", ["duration_s=30"])
    assert _progress(scenario, always=False) is None  # stderr is not a terminal under pytest
    assert isinstance(_progress(scenario, always=True), progress.RunProgress)
