"""One trace writer for any device and any m (passive_haptic/output/trace.py): the per-brake
entities `device/brake{i}/…` for i = 1 … m hold the recorded columns, the 2m reference arrows
go out for every device, the two-brake passive FMEs (quadrants) only where m = 2."""

import numpy as np
import pytest

import passive_haptic as ph
from passive_haptic.output import trace, trace_layout, trace_read


@pytest.mark.parametrize("name,m", [("five_bar_plain_wall", 2), ("five_bar_pter_plain_wall", 4)])
def test_trace_of_m_brakes_holds_every_brake_and_the_recorded_values(tmp_path, name, m):
    scenario = ph.load_scenario(name).with_overrides({"duration_s": 0.3})
    result = ph.run_scenario(scenario, controller="direct")
    rec = result.recording
    assert rec.n_brakes == m
    path = tmp_path / "run.rrd"
    trace.write_trace(path, result)
    series = trace.read_scalars(path)
    want = set(trace_layout.scalars(m)) | set(trace_layout.derived(m))
    assert set(series) == want
    assert f"device/brake{m + 1}/torque_N_m" not in series
    for i in range(m):
        _, torque = series[f"device/brake{i + 1}/torque_N_m"]
        np.testing.assert_array_equal(
            torque, np.column_stack([rec["brake_command_N_m"][:, i], rec["brake_torque_N_m"][:, i]])
        )
    entities = trace_read.entity_paths(path)
    assert "world/handle/fme/reference" in entities
    assert ("world/handle/fme/quadrants" in entities) == (m == 2)
    assert ("world/handle/fme/available" in entities) == (m == 2)


def test_reference_arrows_and_styles_scale_with_m():
    assert trace_layout.reference_labels(3) == ("R1+", "R1-", "R2+", "R2-", "R3+", "R3-")
    assert trace_layout.SCALARS == trace_layout.scalars(2)
    four = trace_layout.scalars(4)
    assert "device/brake4/shaft_speed_rad_per_s" in four and "device/brake5/torque_N_m" not in four
    assert trace_layout.series_names("device/brake3/torque_N_m", 4) == (
        "commanded τ3 [N·m]",
        "actual τ3 [N·m]",
    )
