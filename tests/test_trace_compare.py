"""Two identical runs give `.rrd` files that `rerun rrd compare` accepts (no NaN sample is
logged: γ is left out where Fd or Fc is zero), and two different runs do not."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest

from passive_haptic import cli
from passive_haptic.cli import overrides
from passive_haptic.output import trace
from passive_haptic.sim.runner import run_scenario

pytestmark = pytest.mark.slow  # four traced runs and the rerun CLI; the fast check that no NaN
# sample is logged is tests/test_trace.py::test_scalar_series_equal_the_recorded_arrays

RERUN = str(pathlib.Path(sys.executable).parent / "rerun")


def _compare(a, b) -> subprocess.CompletedProcess:
    return subprocess.run(
        [RERUN, "rrd", "compare", str(a), str(b)], capture_output=True, text=True, timeout=300
    )


def _traces(tmp_path, name, *extra_b):
    paths = []
    for label, extra in (("a", ()), ("b", extra_b)):
        path = tmp_path / f"{label}.rrd"
        assert cli.main(["run", name, "--set", "duration_s=0.5", "--rrd", str(path), *extra]) == 0
        paths.append(path)
    return paths


@pytest.mark.parametrize("name", ["plain_wall_50hz", "five_bar_plain_wall"])
def test_identical_runs_give_traces_rerun_compares_equal(tmp_path, capsys, name):
    # The run has ticks where γ is undefined (NaN in the recording), the case that failed.
    rec = run_scenario(overrides.load(name, ["duration_s=0.5"])).recording
    assert np.isnan(trace.approx_angle_deg(rec)).any()
    a, b = _traces(tmp_path, name)
    check = _compare(a, b)
    assert check.returncode == 0, check.stdout[-2000:] + check.stderr[-2000:]
    # What the trace holds of γ: exactly its finite samples, at their ticks.
    times, values = trace.read_scalars(a)["controller/approx_angle_deg"]
    gamma = trace.approx_angle_deg(rec)
    finite = np.isfinite(gamma)
    assert np.all(np.isfinite(values)) and len(values) == finite.sum()
    np.testing.assert_array_equal(times, np.round(rec["t_s"][finite] * 1e9).astype(np.int64))
    np.testing.assert_array_equal(values, gamma[finite])


def test_different_runs_are_told_apart(tmp_path, capsys):
    a, b = _traces(tmp_path, "plain_wall_50hz", "--controller", "direct")
    assert _compare(a, b).returncode != 0
