"""The shared per-tick masks (analysis/masks.py) on both sides of every threshold, and the rule
that nothing else in the package re-implements them."""

import io
import os
import pathlib
import re
import tokenize

os.environ.setdefault("MUJOCO_GL", "disabled")

import numpy as np
import pytest

from passive_haptic.analysis import masks

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "passive_haptic"
THRESHOLD = 0.05
ABOVE_TORQUE = np.nextafter(masks.STUCK_TORQUE_N_M, 1.0)


def test_stuck_holds_at_the_stick_threshold_and_not_just_above_it():
    just_above = np.nextafter(THRESHOLD, 1.0)
    rate = np.array([0.0, THRESHOLD, -THRESHOLD, just_above, -just_above])
    assert masks.stuck(rate, np.full(5, 1.0), THRESHOLD).tolist() == [True, True, True, False, False]


def test_stuck_needs_more_than_the_stuck_torque():
    torque = np.array([0.0, masks.STUCK_TORQUE_N_M, ABOVE_TORQUE, 2.0])
    assert masks.stuck(np.zeros(4), torque, THRESHOLD).tolist() == [False, False, True, True]


def test_stuck_keeps_the_shape_of_m_brakes():
    rate = np.array([[0.0, 1.0, 0.0, 0.01], [1.0, 0.0, 0.0, 0.0]])
    torque = np.array([[1.0, 1.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]])
    assert masks.stuck(rate, torque, THRESHOLD).tolist() == [
        [True, False, False, True],
        [False, True, True, True],
    ]


def test_contact_is_strictly_positive_penetration():
    pen = np.array([-1e-3, 0.0, 5e-324, 1e-3])
    assert masks.contact(pen).tolist() == [False, False, True, True]


def test_settled_starts_strictly_after_the_settle_time_from_the_first_contact():
    dt = 0.1
    t = np.arange(10) * dt
    pen = np.array([0, 0, 1, 0, 1, 1, 1, 0, 1, 1], float) * 1e-3  # first contact at t = 0.2
    settle = 0.3
    t[5] = 0.2 + settle  # exactly t_first + settle: not yet settled
    got = masks.settled(t, pen, settle)
    assert got.tolist() == [False] * 6 + [True] * 4
    assert masks.steady_contact(t, pen, settle).tolist() == [False] * 6 + [True, False, True, True]


def test_nothing_is_settled_or_steady_without_contact():
    t = np.arange(5) * 0.5
    pen = np.array([0.0, -1e-3, 0.0, 0.0, 0.0])
    assert not masks.settled(t, pen).any()
    assert not masks.steady_contact(t, pen).any()


def test_recording_helpers_read_the_named_columns_and_rows():
    rec = {
        "shaft_rate_rad_per_s": np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]),
        "brake_torque_N_m": np.array([[1.0, 1.0], [0.0, 1.0], [1.0, 1.0]]),
        "t_s": np.array([0.0, 0.5, 1.0]),
        "penetration_m": np.array([1e-3, 1e-3, 1e-3]),
    }
    assert masks.stuck_of(rec, THRESHOLD, 1).tolist() == [[False, True], [False, True]]
    assert masks.steady_contact_of(rec, 0.4).tolist() == [False, True, True]


@pytest.mark.parametrize(
    "pattern",
    [
        r"(>|>=)\s*(\w+\.)?STUCK_TORQUE_N_M",  # the torque side of `stuck`
        r"<=\s*\w+(\.\w+)*\.stick_threshold_rad_per_s\)",  # the rate side, written inline
        r"\+\s*(\w+\.)?SETTLE_S\)",  # `settled`, written inline
        r"(>|>=)[^,;]*\+\s*(\w+\.)?SETTLE_S\b",  # ... or without brackets
    ],
)
def test_no_module_but_masks_writes_the_rules_inline(package_code_lines, pattern):
    found = [f"{name}:{n}: {code}" for name, n, code in package_code_lines if re.search(pattern, code)]
    assert found == []


@pytest.fixture(scope="module")
def package_code_lines():
    """(file, line number, code) of every package module but masks.py, tokenized once for all
    the patterns above (tokenizing the package is the slow part)."""
    return [
        (str(path.relative_to(PACKAGE)), n, code)
        for path in sorted(PACKAGE.rglob("*.py"))
        if path.name != "masks.py"
        for n, code in _code_lines(path.read_text(encoding="utf-8"))
    ]


def _code_lines(source: str):
    """(line number, the line's code tokens joined): strings and comments left out."""
    lines: dict[int, list[str]] = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type not in (
            tokenize.STRING,
            tokenize.COMMENT,
            tokenize.NL,
            tokenize.NEWLINE,
            tokenize.INDENT,
            tokenize.DEDENT,
        ):
            lines.setdefault(tok.start[0], []).append(tok.string)
    return [(n, "".join(parts)) for n, parts in sorted(lines.items())]


def test_the_inline_rule_check_finds_a_copy_but_not_a_docstring():
    copy = (
        '"""Stuck: torque > STUCK_TORQUE_N_M)."""\n'
        "stuck = (rate <= dev.stick_threshold_rad_per_s) & (torque > metrics.STUCK_TORQUE_N_M)\n"
        "late = t > (t0 + metrics.SETTLE_S)\n"
        "late = t >= fc['t_s'] + metrics.SETTLE_S\n"
    )
    lines = _code_lines(copy)
    assert [n for n, c in lines if re.search(r"(>|>=)\s*(\w+\.)?STUCK_TORQUE_N_M", c)] == [2]
    assert [n for n, c in lines if re.search(r"<=\s*\w+(\.\w+)*\.stick_threshold_rad_per_s\)", c)] == [2]
    assert [n for n, c in lines if re.search(r"\+\s*(\w+\.)?SETTLE_S\)", c)] == [3]
    assert [n for n, c in lines if re.search(r"(>|>=)[^,;]*\+\s*(\w+\.)?SETTLE_S\b", c)] == [3, 4]


def test_metrics_stick_fraction_is_the_mask_over_contact():
    import passive_haptic as ph

    s = ph.load_scenario("plain_wall_50hz").with_overrides({"duration_s": 1.5})
    r = ph.run_scenario(s, controller="direct")
    stuck = masks.stuck_of(r.recording, s.device.stick_threshold_rad_per_s)
    contact = masks.contact(r.recording["penetration_m"])
    assert contact.any() and stuck[contact].any()
    assert r.metrics["stick_fraction"] == pytest.approx(stuck[contact].mean(axis=0).tolist())


def test_settled_after_a_known_first_contact_on_both_sides_of_the_settle_time():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    first = 0.1
    out = masks.settled_after(t, first, settle_s=0.1)
    assert out.tolist() == [False, False, False, True]  # 0.2 is not past 0.1 + 0.1; 0.3 is
    assert not masks.settled_after(t, None).any()
