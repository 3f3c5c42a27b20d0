"""Progress displays on stderr, all drawn by tqdm.

One helper, `bar`, makes every progress display of the command line (`run`, `compare`, `sweep`,
`suite`): a live bar on a terminal, and, when stderr is not a terminal (a log, a pipe, a test),
whole lines instead of carriage-return rewrites, so a reader waiting for a line gets one.

Two callables built on it plug into the runner and the sweep: `RunProgress` (fraction of a
run simulated, `run_scenario(progress=...)`) and `SweepProgress` (runs done, `run_sweep(progress=
...)`). Both open their bar at the first report, so a first line means the work is under way
(the SIGINT tests wait for it).
"""

from __future__ import annotations

import sys
from typing import IO, Any

from tqdm import tqdm

LOG_MIN_INTERVAL_S = 1.0
"""Shortest wall time between two lines written to a log (stderr not a terminal)."""


class LineStream:
    """A file for tqdm that turns its carriage-return rewrites into whole lines.

    tqdm redraws a bar by writing `"\\r" + text + padding`; in a log that gives one endless line.
    This stream writes each non-blank text as its own line (trailing blanks dropped) and skips a
    line equal to the one before (tqdm redraws the final state when it closes).
    """

    def __init__(self, stream: IO[str]):
        self.stream = stream
        self._last = ""

    def write(self, text: str) -> int:
        for line in text.replace("\r", "\n").split("\n"):
            line = line.rstrip()
            if line and line != self._last:
                self.stream.write(line + "\n")
                self._last = line
        return len(text)

    def flush(self) -> None:
        self.stream.flush()

    @property
    def encoding(self) -> str:
        return getattr(self.stream, "encoding", None) or "utf-8"


def is_terminal(stream: Any) -> bool:
    """Whether `stream` is an interactive terminal."""
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def bar(
    *,
    total: float,
    desc: str = "",
    unit: str = "it",
    bar_format: str | None = None,
    enabled: bool = True,
    leave: bool = True,
    initial: float = 0,
    log_miniters: float | None = None,
    stream: IO[str] | None = None,
) -> tqdm:
    """A tqdm bar on stderr: redrawn in place on a terminal, a line per update otherwise.

    Args:
      total: the amount the bar goes to (runs, simulated seconds).
      desc: the text before the bar.
      unit: the unit of `total`.
      bar_format: tqdm's format string (None: tqdm's default).
      enabled: False gives a disabled bar (every call is a no-op).
      leave: keep the final state on screen when the bar closes.
      initial: the amount already done when the bar opens.
      log_miniters: in a log, write a line only every this much progress (None: every
        update at least `LOG_MIN_INTERVAL_S` apart).
      stream: where to draw (default: `sys.stderr` at the time of the call).

    Returns:
      The tqdm instance; call `.update(n)` or set `.n` and `.refresh()`, then `.close()`.
    """
    stream = stream if stream is not None else sys.stderr
    tty = is_terminal(stream)
    options: dict[str, Any] = {}
    if not tty:
        if log_miniters is None:
            options["mininterval"] = LOG_MIN_INTERVAL_S
        else:
            options.update(mininterval=0.0, miniters=log_miniters)
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        bar_format=bar_format,
        disable=not enabled,
        leave=leave,
        initial=initial,
        file=stream if tty else LineStream(stream),
        dynamic_ncols=tty,
        ncols=None if tty else 100,
        **options,
    )


class RunProgress:
    """The simulated share of one run as a tqdm bar in simulated seconds.

    Called by the runner with the fraction done (0..1); the bar opens at the first call (the
    control loop is running by then), so its first line reads e.g.
    `plain_wall:   2% of 120 s simulated |...| 00:03<02:10`.
    """

    FORMAT = "{desc}: {percentage:3.0f}% of {total:g} s simulated |{bar}| {elapsed}<{remaining}"

    def __init__(self, name: str, duration_s: float, desc: str | None = None, leave: bool = True):
        self.name, self.duration_s = name, duration_s
        self.desc = name if desc is None else desc
        self.leave = leave
        self._bar: tqdm | None = None

    def __call__(self, fraction: float) -> None:
        done_s = min(max(fraction, 0.0), 1.0) * self.duration_s
        if self._bar is None:
            self._bar = bar(
                total=self.duration_s,
                desc=self.desc,
                unit="s",
                bar_format=self.FORMAT,
                initial=done_s,
                leave=self.leave,
            )
            return
        self._bar.update(done_s - self._bar.n)

    def close(self) -> None:
        """Ends the bar (a newline on a terminal); safe to call when it never opened."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


class SweepProgress:
    """Runs done out of a sweep's total as a tqdm bar: `run_sweep(progress=SweepProgress())`.

    Called with (done, total, failed) after each finished run. On a terminal the bar is redrawn
    in place; in a log a line is written per tenth of the runs (and for the first run), e.g.
    `sweep:  10%|###       | 30/300 runs, 2 failed [00:12<01:48]`.
    """

    FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} runs{postfix} [{elapsed}<{remaining}]"

    def __init__(self, desc: str = "sweep", stream: IO[str] | None = None):
        self.desc, self.stream = desc, stream
        self._bar: tqdm | None = None

    def __call__(self, done: int, total: int, failed: int) -> None:
        if self._bar is None:  # opens showing the first finished run
            self._bar = bar(
                total=total,
                desc=self.desc,
                unit="runs",
                bar_format=self.FORMAT,
                initial=done,
                log_miniters=max(1, total // 10),
                stream=self.stream,
            )
        if failed:
            self._bar.set_postfix_str(f"{failed} failed", refresh=False)
        if done != self._bar.n:
            self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        """Ends the bar; safe to call when it never opened or already closed."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


__all__ = ["LineStream", "RunProgress", "SweepProgress", "bar", "is_terminal"]
