"""`passive-haptic reproduce`'s work: compute every claim and study as data, then render.

Phase 1 (compute): the claims (`claims.CLAIMS`), the sensitivity studies (`studies.compute_all`)
and every series the figures need (`series.figure_data`), all through one `Context` run cache.
Phase 2 (output): `render.render` writes the Markdown and `figures.draw_all` the figures, from
that data only. Nothing is written under the final names until everything has run: the figures
go to a temporary folder next to `<out>` that then replaces it, and the report is written
atomically. The report holds no timings, so regenerating it on an unchanged tree gives the same
text.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import pathlib
import shutil
import tempfile
from typing import Callable

from passive_haptic.errors import ScenarioError
from passive_haptic.output import provenance
from passive_haptic.output.files import atomic_path
from passive_haptic_lab.reproduction import claims as claims_pkg
from passive_haptic_lab.reproduction import (
    beyond,
    figures,
    instrument,
    mechanisms_report,
    render,
    series,
    studies,
)
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import NOT_REPRODUCED, PARTLY, REPRODUCED
from passive_haptic_lab.reproduction.results import ClaimResult


@dataclasses.dataclass
class Reproduction:
    """Everything the report and its figures are made from (the compute phase's output).

    Attributes:
      results: one ClaimResult per claim run, in claim order.
      studies: the sensitivity studies by name (None for a partial report).
      figure_data: {figure file name: the data it is drawn from}.
      partial: only some claims were run (`--claims`).
      run_count, sim_time_s: simulation runs made and the simulated time they covered.
      provenance: `output.provenance.software()` plus `seed` (the noise seeds) and
        `scenario_sha256` ({scenario name: SHA-256 of its file}, every scenario run).
    """

    results: list[ClaimResult]
    studies: dict | None
    figure_data: dict
    partial: bool
    run_count: int
    sim_time_s: float
    provenance: dict = dataclasses.field(default_factory=dict)

    def verdict_counts(self) -> dict[str, int]:
        return {v: sum(r.verdict == v for r in self.results) for v in (REPRODUCED, PARTLY, NOT_REPRODUCED)}


def parse_claims(text: str | None) -> list[int]:
    """Claim numbers from `--claims` ("3,4"); all of them for None or ""."""
    every = len(claims_pkg.CLAIMS)
    if not text:
        return list(range(1, every + 1))
    try:
        numbers = sorted({int(part) for part in text.split(",") if part.strip()})
    except ValueError:
        raise ScenarioError(f"--claims: expected claim numbers like 3,4, got '{text}'") from None
    bad = [n for n in numbers if not 1 <= n <= every]
    if bad or not numbers:
        raise ScenarioError(f"--claims: claims are numbered 1..{every}, got '{text}'")
    return numbers


def compute(numbers: list[int], progress: Callable[[str], None], ctx: Context | None = None) -> Reproduction:
    """Phase 1: the claims `numbers`, the studies (for a full report) and the figures' data."""
    ctx = ctx or Context(progress=None)
    partial = len(numbers) < len(claims_pkg.CLAIMS)
    results = []
    for i, number in enumerate(numbers):
        progress(f"claim {number} ({i + 1}/{len(numbers)}), {ctx.run_count} runs so far")
        results.append(claims_pkg.CLAIMS[number - 1](ctx))
    computed = None
    if not partial:
        progress("sensitivity studies")
        computed = studies.compute_all(ctx)
        progress("mechanisms")
        computed["mechanisms"] = mechanisms_report.compute(ctx)
        computed["beyond"] = beyond.compute(ctx, progress)
        progress("the instrument: every claim again on the soft friction row")
        computed["instrument"] = instrument.compute(ctx, results, progress)
        computed["limit"] = {}  # the report links docs/limit.md (rendered from docs/results)
    wanted = {image for r in results for image in r.images}
    if computed is not None:
        wanted |= set(series.STUDY_FIGURES)
    progress("figure data")
    data = series.figure_data(ctx, wanted)
    if computed is not None:
        data.update({f"beyond_{k}.png": v for k, v in computed["beyond"]["figures"].items()})
    origin = provenance.software() | {
        "seed": list(ctx.seeds),
        "scenario_sha256": dict(sorted(ctx.scenario_sha256.items())),
    }
    return Reproduction(results, computed, data, partial, ctx.run_count, ctx.sim_time_s, origin)


def write(rep: Reproduction, out: pathlib.Path, progress: Callable[[str], None]) -> pathlib.Path:
    """Phase 2: writes `<out>.md` and `<out>/*.png` from `rep`; returns the report's path."""
    report_path, fig_dir, parent = _paths(out)
    tmp_dir = pathlib.Path(tempfile.mkdtemp(prefix=f".{fig_dir.name}.", dir=parent))
    try:
        progress("figures")
        figures.draw_all(rep.figure_data, tmp_dir, progress)
        progress(f"report ({rep.run_count} runs, {rep.sim_time_s:.0f} s simulated)")
        text = render.render(
            rep.results,
            rep.studies,
            fig_dir.name,
            partial=rep.partial,
            run_count=rep.run_count,
            sim_time_s=rep.sim_time_s,
            provenance=rep.provenance,
        )
        _replace_dir(tmp_dir, fig_dir)
        with atomic_path(report_path) as tmp:
            tmp.write_text(text, encoding="utf-8")
    finally:
        if tmp_dir.exists():
            shutil.rmtree(tmp_dir, ignore_errors=True)
    return report_path


def build(out, claims: str | None, progress: Callable[[str], None]) -> Reproduction:
    """The whole command: checks `out`, computes, writes; Ctrl-C leaves the old files as they
    were (KeyboardInterrupt is re-raised after saying so)."""
    out = pathlib.Path(out)
    report_path, fig_dir, _ = _paths(out)
    numbers = parse_claims(claims)
    try:
        rep = compute(numbers, progress)
    except KeyboardInterrupt:
        progress(f"interrupted: nothing written ({report_path} and {fig_dir}/ unchanged)")
        raise
    write(rep, out, progress)
    progress(
        f"wrote {report_path} and {fig_dir}/: "
        + ", ".join(f"{n} {v}" for v, n in rep.verdict_counts().items())
    )
    return rep


def _paths(out: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path, pathlib.Path]:
    """(report file, figure folder, parent folder) for `--out`; the parent must exist."""
    report_path = out.with_suffix(".md") if out.suffix != ".md" else out
    fig_dir = report_path.with_suffix("")
    parent = report_path.parent if str(report_path.parent) else pathlib.Path(".")
    if not parent.is_dir():
        raise ScenarioError(f"--out: folder {parent} does not exist")
    return report_path, fig_dir, parent


def _replace_dir(new: pathlib.Path, target: pathlib.Path) -> None:
    """Puts folder `new` at `target`, replacing what was there (the old one removed after)."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old.{os.getpid()}")
        os.replace(target, old)
    os.replace(new, target)
    if old is not None:
        with contextlib.suppress(OSError):
            shutil.rmtree(old)
