"""Scenario files, the slope estimator, and the ROS-free guarantee of the core."""

import subprocess
import sys

import numpy as np
import pytest

from walker_ros.core.scenario import ScenarioError, load_scenario, parse_scenario
from walker_ros.core.slope_estimator import SlopeEstimator, SlopeEstimatorParams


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


def test_estimator_follows_slope_changes_with_noise():
    rng = np.random.default_rng(3)
    sigma = 0.002
    est = SlopeEstimator(
        SlopeEstimatorParams(initial_slope_rad=0.001, measurement_variance=2 * sigma**2)
    )
    truth = [0.001] * 5 + [0.02] * 10 + [0.005] * 10
    errors = []
    for k, slope in enumerate(truth):
        theta = -0.2
        phi = 2 * theta + rng.normal(0, sigma)
        beta = theta - slope + rng.normal(0, sigma)
        e = est.update(k, phi, beta)
        errors.append((k, abs(e.slope_rad - slope), e.variance, e.change_detected))
    assert errors[5][3] and errors[15][3]  # both changes detected at their first strike
    for k0 in (5, 15):
        settled = [err for k, err, _, _ in errors if k0 + 3 <= k < k0 + 10]
        assert max(settled) < 3 * sigma
    assert errors[-1][2] < 2 * sigma**2  # the variance shrinks as strikes accumulate


def test_estimator_is_accurate_without_noise():
    est = SlopeEstimator(SlopeEstimatorParams())
    e = est.update(0, -0.4, -0.2 - 0.013)
    assert abs(e.slope_rad - 0.013) < 1e-9  # Kalman gain 1 - 1e-8 with the default variances


def test_core_imports_no_ros():
    code = (
        "import sys, importlib, pkgutil, walker_ros.core as c\n"
        "for m in pkgutil.iter_modules(c.__path__):\n"
        "    importlib.import_module('walker_ros.core.' + m.name)\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py', "
        "'walker_msgs', 'std_msgs', 'sensor_msgs')]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
