"""Bad input (issue 6, item 1): every mistake in a scenario file is found before anything runs,
and `passive-haptic run` says which file, which key and what was expected, exits 2 and prints
no traceback. One test per validation rule, each through the command line (`cli.main`, and the
installed console script for the end-to-end cases)."""

import copy
import math
import subprocess

import pytest

import passive_haptic as ph
from passive_haptic import cli

# A small valid scenario: a 50 ms slide toward the paper's wall.
from passive_haptic.config import schema

# A small valid scenario: a 50 ms slide toward the paper's wall.
BASE = {
    "name": "bad_input",
    "duration_s": 0.05,
    "device": {},
    "wall": {
        "point_m": [0.0, 0.225],
        "normal": [0.0, -1.0],
        "stiffness_N_per_m": 1.0e7,
        "update_rate_hz": 50,
    },
    "operator": {"kind": "slide", "start_m": [0.055, 0.215]},
    "controller": {"kind": "none"},
}


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    return str(value)


def toml_text(doc: dict) -> str:
    """A TOML rendering of a scenario document (top-level scalars, then one table per section)."""
    lines = [f"{k} = {toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for section, table in doc.items():
        if isinstance(table, dict):
            lines.append(f"\n[{section}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def document(**changes) -> dict:
    """BASE with dotted keys replaced (`"wall.normal": [0, 0]`); a value of None deletes the key."""
    doc = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        *path, last = dotted.split(".")
        node = doc
        for part in path:
            node = node.setdefault(part, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    return doc


def run_cli(tmp_path, capsys, text: str, *extra: str):
    """Writes `text` as a scenario file and runs `passive-haptic run` on it in-process."""
    path = tmp_path / "scenario.toml"
    path.write_text(text, encoding="utf-8")
    code = cli.main(["run", str(path), *extra])
    out, err = capsys.readouterr()
    return code, out, err, str(path)


def assert_bad_input(tmp_path, capsys, doc_or_text, *expected: str, extra=(), names=None):
    """Exit 2, nothing run, one message naming the file and every `expected` fragment.

    `names` is the file the message must name (default: the scenario file).
    """
    text = doc_or_text if isinstance(doc_or_text, str) else toml_text(doc_or_text)
    code, out, err, path = run_cli(tmp_path, capsys, text, *extra)
    assert code == 2, err
    assert out == "", "nothing may run (no summary) when the input is bad"
    assert "Traceback" not in err
    assert err.startswith("passive-haptic: error: ") and err.count("\n") == 1, err
    assert (names or path) in err, f"the message must name the file: {err!r}"
    for fragment in expected:
        assert fragment in err, f"{fragment!r} missing from {err!r}"
    return err


def test_the_base_document_is_valid(tmp_path, capsys):
    # Every test below changes one thing in this document; it must itself run.
    code, out, err, _ = run_cli(tmp_path, capsys, toml_text(BASE))
    assert code == 0, err
    assert "bad_input: controller none" in out


def test_malformed_toml_names_the_line(tmp_path, capsys):
    text = toml_text(BASE).replace("[operator]", "[operator", 1)
    line = text.splitlines().index("[operator") + 1
    assert_bad_input(tmp_path, capsys, text, "malformed TOML", f"line {line}")


@pytest.mark.slow
def test_malformed_toml_through_the_console_script(tmp_path):
    # End to end: the installed `passive-haptic` prints one line, no traceback, exit 2.
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\nduration_s = 0.05\n[wall]\nnormal = [0.0, -1.0\n')
    proc = subprocess.run(["passive-haptic", "run", str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert str(path) in proc.stderr and "malformed TOML" in proc.stderr and "line 4" in proc.stderr


@pytest.mark.parametrize(
    "dotted, wrong, suggestion, where",
    [
        ("wall.stifness_N_per_m", 1.0e7, "stiffness_N_per_m", "in [wall]"),
        ("operator.max_force", 3.0, "max_force_N", "in [operator]"),
        ("device.timestep", 0.0005, "timestep_s", "in [device]"),
        ("controller.alpha_rate_limt", 0.01, "alpha_rate_limit", "in [controller]"),
        ("duraton_s", 1.0, "duration_s", ""),
    ],
)
def test_unknown_key_suggests_the_nearest_known_key(tmp_path, capsys, dotted, wrong, suggestion, where):
    key = dotted.split(".")[-1]
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{dotted: wrong}),
        f"unknown key '{key}'",
        where,
        f"did you mean '{suggestion}'?",
    )


def test_unknown_table_suggests_the_nearest_table(tmp_path, capsys):
    doc = document()
    doc["controler"] = doc.pop("controller")
    assert_bad_input(tmp_path, capsys, doc, "unknown key 'controler'", "did you mean 'controller'?")


@pytest.mark.parametrize(
    "dotted, value, expected",
    [
        ("wall.stiffness_N_per_m", "stiff", "'wall.stiffness_N_per_m' must be a number, got a string"),
        ("duration_s", True, "'duration_s' must be a number, got a boolean"),
        ("seed", 1.5, "'seed' must be an integer"),
        ("operator.start_m", [0.055], "'operator.start_m' must be an array of two numbers"),
        ("operator.start_m", [0.055, "a"], "'operator.start_m[1]' must be a number"),
        ("operator.kind", 3, "'operator.kind' must be a string, got an integer"),
        ("device.brake_response_reading", 0.02, "'device.brake_response_reading' must be a string"),
        ("wall", 5, "'wall' must be a table"),
    ],
)
def test_wrong_type_names_the_key_and_the_expected_type(tmp_path, capsys, dotted, value, expected):
    assert_bad_input(tmp_path, capsys, document(**{dotted: value}), expected)


@pytest.mark.parametrize(
    "dotted, expected",
    [
        ("name", "missing required key 'name'"),
        ("duration_s", "missing required key 'duration_s'"),
        ("operator.kind", "missing required key 'kind' in [operator]"),
        ("wall", "missing required table [wall]"),
        ("operator", "missing required table [operator]"),
    ],
)
def test_missing_required_key(tmp_path, capsys, dotted, expected):
    assert_bad_input(tmp_path, capsys, document(**{dotted: None}), expected)


@pytest.mark.parametrize(
    "dotted, value, label",
    [
        ("wall.stiffness_N_per_m", math.nan, "'wall.stiffness_N_per_m'"),
        ("wall.stiffness_N_per_m", math.inf, "'wall.stiffness_N_per_m'"),
        ("duration_s", math.inf, "'duration_s'"),
        ("operator.start_m", [math.nan, 0.215], "'operator.start_m[0]'"),
        ("wall.point_m", [0.0, -math.inf], "'wall.point_m[1]'"),
        ("device.timestep_s", math.nan, "'device.timestep_s'"),
    ],
)
def test_non_finite_number(tmp_path, capsys, dotted, value, label):
    assert_bad_input(tmp_path, capsys, document(**{dotted: value}), label, "must be finite")


def test_negative_stiffness(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"wall.stiffness_N_per_m": -1.0e7}),
        "'wall.stiffness_N_per_m' must be > 0, got -1e+07",
    )


@pytest.mark.parametrize(
    "dotted, value, expected",
    [
        ("duration_s", 0.0, "'duration_s' must be > 0"),
        ("duration_s", 1000.0, "'duration_s' must be ≤ 600"),
        ("device.brake_max_torque_N_m", -1.0, "'device.brake_max_torque_N_m' must be > 0"),
        ("device.link1_length_m", 0.0, "'device.link1_length_m' must be ≥ 0.01"),
        ("operator.max_force_N", 0.0, "'operator.max_force_N' must be > 0"),
        ("seed", -1, "'seed' must be ≥ 0"),
        ("device.noslip_iterations", 5000, "'device.noslip_iterations' must be ≤ 1000"),
    ],
)
def test_out_of_range_number(tmp_path, capsys, dotted, value, expected):
    assert_bad_input(tmp_path, capsys, document(**{dotted: value}), expected)


def _bounded_keys():
    for section, keys in schema.SECTIONS.items():
        for key in keys:
            if key.kind in ("float", "int") and (key.low is not None or key.high is not None):
                yield section, key


@pytest.mark.parametrize(
    "section, key", list(_bounded_keys()), ids=lambda v: v if isinstance(v, str) else v.name
)
def test_every_documented_bound_is_enforced(section, key):
    # The reference page prints schema bounds; the validator must reject just beyond each one.
    label = f"{section}.{key.name}" if section else key.name
    step = (lambda bound: 1) if key.kind == "int" else (lambda bound: max(1.0, abs(bound)) * 1e-3)
    outside = []
    if key.low is not None:
        if key.low_open:
            outside.append(key.low)
        outside.append(key.low - step(key.low))
    if key.high is not None:
        outside.append(key.high + step(key.high))
    for value in outside:
        doc = document(**{label: value})
        if section == "operator" and key.applies_to and "slide" not in key.applies_to:
            doc["operator"]["kind"] = key.applies_to[0]
        with pytest.raises(ph.ScenarioError, match=f"'{label}' must be [>≥≤]"):
            ph.scenario_from_dict(doc, "fuzz.toml")


def test_zero_length_normal(tmp_path, capsys):
    assert_bad_input(
        tmp_path, capsys, document(**{"wall.normal": [0.0, 0.0]}), "'wall.normal' must not be the zero vector"
    )


def test_virtual_environment_rate_must_divide_the_control_rate(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"wall.update_rate_hz": 30}),
        "'wall.update_rate_hz' = 30 Hz does not divide the control rate 1000 Hz",
    )


def test_virtual_environment_rate_above_the_control_rate(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"wall.update_rate_hz": 2000}),
        "'wall.update_rate_hz' = 2000 Hz does not divide",
    )


def test_timestep_must_divide_the_control_period(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"device.timestep_s": 0.0003}),
        "'device.timestep_s' = 0.0003 s does not divide the control period 0.001 s",
    )


def test_brake_time_constant_zero(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"device.brake_response_time_s": 0.0}),
        "'device.brake_response_time_s' must be > 0, got 0",
    )


def test_run_shorter_than_one_control_period(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(duration_s=1e-4),
        "'duration_s' = 0.0001 s is shorter than one control period",
    )


def test_run_too_long_to_record(tmp_path, capsys):
    doc = document(duration_s=600.0, **{"device.control_rate_hz": 10000.0, "device.timestep_s": 0.0001})
    assert_bad_input(
        tmp_path, capsys, doc, "'duration_s'", "'device.control_rate_hz'", f"at most {schema.MAX_TICKS}"
    )


@pytest.mark.parametrize("start", [[1.0, 1.0], [-0.112, 0.01]], ids=["too_far", "too_near"])
def test_start_outside_the_workspace(tmp_path, capsys, start):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"operator.start_m": start}),
        "'operator.start_m'",
        "is outside the workspace",
        "reachable",
    )


def test_start_inside_the_wall(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"operator.start_m": [0.055, 0.23]}),
        "'operator.start_m' is inside the wall",
        "0.005 m deep",
    )


def test_start_on_the_surface_counts_as_inside(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"operator.start_m": [0.055, 0.225]}),
        "'operator.start_m' is inside the wall",
    )


def test_missing_model_file(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"device.model": "no_such_arm/scene.xml"}),
        "'device.model'",
        "model file not found",
        "no_such_arm/scene.xml",
    )


def test_model_that_is_not_mjcf(tmp_path, capsys):
    bogus = tmp_path / "bogus.xml"
    bogus.write_text("<mujoco><worldbody><body name='x'></worldbody></mujoco>")
    assert_bad_input(tmp_path, capsys, document(**{"device.model": str(bogus)}), "'device.model'", str(bogus))


def test_unknown_controller(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"controller.kind": "indirekt"}),
        "'controller.kind': unknown controller 'indirekt'",
        "known: none, tdpc, direct, indirect",
        "did you mean 'indirect'?",
    )


def test_unknown_controller_on_the_command_line(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        toml_text(BASE),
        "unknown controller 'direkt'",
        "did you mean 'direct'?",
        extra=("--controller", "direkt"),
    )


def test_unknown_operator(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"operator.kind": "slid"}),
        "'operator.kind' must be one of slide, pullout, profile",
        "got 'slid'",
        "did you mean 'slide'?",
    )


def test_operator_key_of_another_operator_kind(tmp_path, capsys):
    doc = document(**{"operator.kind": "pullout", "operator.speed_m_per_s": 0.03})
    assert_bad_input(
        tmp_path,
        capsys,
        doc,
        "'operator.speed_m_per_s' applies to operator kind slide or contour, not 'pullout'",
    )


def test_profile_breakpoints_must_increase(tmp_path, capsys):
    doc = document(
        **{
            "operator.kind": "profile",
            "operator.times_s": [0.0, 0.2, 0.1],
            "operator.force_N": [[0.0, 1.0], [0.0, 2.0], [0.0, 3.0]],
        }
    )
    assert_bad_input(tmp_path, capsys, doc, "'operator.times_s' must be strictly increasing")


def test_slide_direction_normal_to_the_wall(tmp_path, capsys):
    assert_bad_input(
        tmp_path,
        capsys,
        document(**{"operator.direction": [0.0, 1.0]}),
        "'operator.direction' is normal to the wall",
    )


def test_unknown_expect_metric(tmp_path, capsys):
    doc = document(expect={"max_penetraton_m": {"max": 0.01}})
    assert_bad_input(
        tmp_path,
        capsys,
        doc,
        "unknown key 'max_penetraton_m' in [expect]",
        "did you mean 'max_penetration_m'?",
    )


def test_missing_scenario_file(tmp_path, capsys):
    path = tmp_path / "nope.toml"
    assert cli.main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: no such scenario file" in err and "Traceback" not in err


def test_output_folder_missing_fails_before_the_run(tmp_path, capsys):
    target = tmp_path / "no_such_folder" / "m.json"
    assert_bad_input(
        tmp_path,
        capsys,
        toml_text(BASE),
        "output folder",
        "does not exist",
        extra=("--json", str(target)),
        names=str(target),
    )


def test_output_name_that_is_a_folder_fails_before_the_run(tmp_path, capsys):
    assert_bad_input(
        tmp_path, capsys, toml_text(BASE), "is a folder", extra=("--json", str(tmp_path)), names=str(tmp_path)
    )


def test_overrides_are_validated_like_files():
    # Sweeps go through with_overrides: the same rules, the same messages.
    scenario = ph.scenario_from_dict(BASE, "base.toml")
    with pytest.raises(ph.ScenarioError, match="base.toml: 'wall.update_rate_hz' = 30 Hz"):
        scenario.with_overrides({"wall.update_rate_hz": 30})
    with pytest.raises(ph.ScenarioError, match="base.toml: unknown key 'stifness_N_per_m'"):
        scenario.with_overrides({"wall.stifness_N_per_m": 1.0})
    with pytest.raises(ph.ScenarioError, match="'seed' must be a 64-bit integer"):
        scenario.with_overrides({"seed": 2**70})


def test_a_replay_without_a_file_is_named_as_such():
    doc = {
        "name": "t",
        "duration_s": 0.2,
        "wall": {},
        "operator": {"kind": "replay", "start_m": [0.055, 0.215]},
    }
    with pytest.raises(ph.ScenarioError, match=r"'operator.file' is missing: a replay operator plays a CSV"):
        ph.scenario_from_dict(doc)
