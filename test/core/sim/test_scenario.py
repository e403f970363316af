"""Scenario files: malformed ones name the key, YAML cannot run code, a missing file is a clear
error."""

from __future__ import annotations

import pytest

from walker_ros.core.sim.scenario import ScenarioError, load_scenario, parse_scenario


@pytest.mark.parametrize(
    ("data", "key"),
    [
        ({}, "steps"),
        ({"steps": 0}, "steps"),
        ({"steps": 5, "lambda": 1.5}, "lambda"),
        ({"steps": 5, "slope": "steep"}, "slope"),
        ({"steps": 5, "slope": 0.01, "slope_profile": [{"from_step": 0, "slope": 0.01}]}, "slope"),
        ({"steps": 5, "slope_profile": [{"from_step": 3, "slope": 0.01}]}, "slope_profile"),
        ({"steps": 5, "disturbances": [{"step": 1}]}, "disturbances[0]"),
        ({"steps": 5, "disturbances": [{"step": 1, "impulse": float("nan")}]}, "impulse"),
        ({"steps": 5, "reference": "magic"}, "reference"),
        ({"steps": 5, "control": "pid"}, "control"),
        ({"steps": 5, "initial": {"theta_dot_mid": 0.2}}, "initial.theta_dot_mid"),
        ({"steps": 5, "gravity": 9.81}, "gravity"),
        ({"steps": 5, "push_off": "early"}, "push_off"),
    ],
)
def test_malformed_scenarios_name_the_key(data, key):
    with pytest.raises(ScenarioError, match=key.replace("[", r"\[").replace("]", r"\]")):
        parse_scenario(data)


def test_yaml_cannot_execute_code(tmp_path):
    evil = tmp_path / "evil.yaml"
    evil.write_text("steps: !!python/object/apply:os.system ['touch pwned']\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(evil)
    assert not (tmp_path / "pwned").exists()


def test_missing_scenario_file_is_a_clear_error(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read scenario file"):
        load_scenario(tmp_path / "nope.yaml")


@pytest.mark.parametrize(
    ("data", "reference", "at_contact"),
    [
        ({}, "robust", True),  # the default walker
        ({"reference": "robust"}, "robust", True),
        ({"reference": "eq21"}, "eq21", False),  # the paper's walker, unchanged
        ({"reference": "exact"}, "exact", False),
        ({"reference": "fixed"}, "fixed", False),
        ({"reference": "eq21", "push_off": "contact"}, "eq21", True),
        ({"push_off": "mid_stance"}, "robust", False),
    ],
)
def test_the_default_is_the_robust_walker_and_paper_references_keep_their_push_off(
    data, reference, at_contact
):
    scn = parse_scenario({"steps": 5, **data})
    assert scn.reference == reference and scn.push_off_at_contact is at_contact


def test_every_paper_scenario_file_names_its_reference():
    import yaml
    from conftest import ROOT

    for path in sorted((ROOT / "config" / "scenarios").glob("paper_*.yaml")):
        assert yaml.safe_load(path.read_text())["reference"] in ("eq21", "fixed"), path.name
        assert not load_scenario(path).push_off_at_contact


# -- hostile files (issue 17, part 4) -------------------------------------------------------------
BOMB = "\n".join(
    ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    + ["name: *a8", "steps: 5"]
)


def test_an_alias_bomb_is_refused_before_it_expands(tmp_path):
    """Nine levels of nested aliases in 'name' expanded to 2 GB in str(); now aliases are refused
    at the first one (the parsed data is never larger than the text)."""
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    with pytest.raises(ScenarioError, match="aliases are not allowed"):
        load_scenario(path)


def test_a_single_anchor_is_refused_too(tmp_path):
    path = tmp_path / "anchor.yaml"
    path.write_text("steps: &n 5\nname: walk\n")
    with pytest.raises(ScenarioError, match=r"anchor '&n' at line 1"):
        load_scenario(path)


def test_a_file_larger_than_the_cap_is_refused_without_reading_it(tmp_path):
    from walker_ros.core.sim.scenario import MAX_FILE_BYTES

    path = tmp_path / "huge.yaml"
    with path.open("wb") as f:
        f.write(b"steps: 5\n")
        f.truncate(100 * 1024 * 1024)  # 100 MB (sparse): the file was copied into a bag
    with pytest.raises(ScenarioError, match=f"104857600 bytes is more than .*{MAX_FILE_BYTES}"):
        load_scenario(path)


def test_a_scenario_that_is_not_utf8_is_a_clear_error(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: Gehweg \u00fcber\nsteps: 5\n".encode("latin-1"))
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte 0xfc at offset 13\)"):
        load_scenario(path)


def test_deep_nesting_is_refused(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("steps: 5\nname: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ScenarioError, match="nested deeper than"):
        load_scenario(path)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"steps": 100_000_000}, r"'steps': expected an integer in \[1, 20000\]"),
        ({"steps": 5, "slope": 0.3}, r"'slope': expected a slope in \[-0.25, 0.25\] rad"),
        ({"steps": 5, "slope": -0.2501}, "'slope'"),
        ({"steps": 5, "name": ["a"] * 3}, "'name': expected text"),
        ({"steps": 5, "name": "x" * 201}, "'name': expected text of at most 200"),
        ({"steps": 5, "disturbances": [{"step": 2**32 - 1, "impulse": 0.1}]}, "step index in"),
    ],
)
def test_values_outside_what_a_run_can_do_are_refused(data, match):
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(data)


def test_the_steps_cap_holds_for_overrides_too():
    from walker_ros.core.sim.scenario import MAX_STEPS

    scn = parse_scenario({"steps": MAX_STEPS})
    with pytest.raises(ScenarioError, match="--steps"):
        scn.with_overrides(steps=MAX_STEPS + 1)


def test_the_slope_limit_is_where_the_start_gait_stops_existing():
    """|slope| <= 0.25 rad: every run in the range starts (it may walk or fall, never crash);
    just beyond, the nominal gait - the start state on flat and uphill ground and downhill past
    the passive gaits - has no solution, which used to end in a brentq traceback."""
    from walker_ros.core.gait.nominal_gait import nominal_gait
    from walker_ros.core.sim.closed_loop import run_scenario

    for slope in (-0.25, 0.25):
        for control in ("dclf", "passive"):
            res = run_scenario(parse_scenario({"steps": 2, "slope": slope, "control": control}))
            assert res.rows and res.rows[0].step == 0
        nominal_gait(slope)
    for slope in (-0.2570, 0.2570):
        with pytest.raises(ValueError):
            nominal_gait(slope)


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("steps: 5\nsteps: 20\n", 2),  # the issue: walked 20 steps, silently
        ("steps: 5\ndisturbances:\n  - {step: 1, impulse: 0.01, step: 2}\n", 3),
        ("steps: 5\ninitial:\n  theta_dot_mid: -0.1\n  theta_dot_mid: -0.2\n", 4),
    ],
)
def test_a_key_given_twice_is_refused_naming_it_and_its_lines(text, line, tmp_path):
    from walker_ros.core.sim.scenario import scenario_data

    with pytest.raises(ScenarioError, match=rf"given twice.*line {line}|line {line}.*given twice"):
        scenario_data(text.encode(), "scn")
    f = tmp_path / "dup.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError, match="given twice"):
        load_scenario(f)


def test_the_same_keys_in_two_mappings_are_not_a_repeat():
    from walker_ros.core.sim.scenario import scenario_data

    data = scenario_data(
        b"steps: 5\ndisturbances:\n  - {step: 1, impulse: 0.01}\n  - {step: 2, impulse: 0.02}\n",
        "scn",
    )
    assert parse_scenario(data).disturbances[1].step == 2


def test_every_reader_of_yaml_refuses_a_repeated_key():
    """The scenario loader, the bounded reader of bag metadata and the parameter-value reader."""
    from walker_ros.core.sim.scenario import bounded_yaml, user_yaml

    for read in (bounded_yaml, lambda t: user_yaml(t, "VALUE")):
        with pytest.raises(ScenarioError, match="given twice"):
            read("a: 1\nb: {c: 1, c: 2}\n")
        assert read("a: 1\nb: {c: 1, d: 2}\n") == {"a": 1, "b": {"c": 1, "d": 2}}


def test_an_integer_of_5001_digits_is_a_scenario_error_not_a_value_error():
    """Python refuses to convert more than 4,300 digits (ValueError deep in the loader: walker_sim
    crashed with status 1, the launcher printed a traceback)."""
    from walker_ros.core.sim.scenario import bounded_yaml, scenario_data

    text = "steps: " + "1" * 5001 + "\n"
    with pytest.raises(ScenarioError, match="5001 digits"):
        scenario_data(text.encode(), "scn")
    with pytest.raises(ScenarioError, match="5001 digits"):
        bounded_yaml(text)


def test_nul_bytes_are_a_scenario_error():
    from walker_ros.core.sim.scenario import bounded_yaml, scenario_data

    for read in (bounded_yaml, lambda t: scenario_data(t.encode(), "scn")):
        with pytest.raises(ScenarioError, match="not valid YAML"):
            read("\x00steps: 5\n")


def test_only_a_regular_file_is_read_as_a_scenario(tmp_path):
    """A FIFO used to block walker_sim for ever; a directory, a device: refused before a read."""
    import os

    from walker_ros.core.sim.scenario import read_scenario_bytes

    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path, kind in ((fifo, "FIFO"), (tmp_path, "directory"), ("/dev/zero", "device")):
        with pytest.raises(ScenarioError, match=f"{kind}.*not a regular file"):
            read_scenario_bytes(path)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (2 * 1024 * 1024))
    with pytest.raises(ScenarioError, match="more than"):
        read_scenario_bytes(big)
