"""The runnable examples of docs/examples/python run and print what they promise (so they
cannot rot): each prints one JSON line, checked here against its own claims."""
import json
import os
import subprocess
import sys

import pytest

from conftest import SHARED, SOURCE

EXAMPLES = SOURCE / "docs" / "examples" / "python"


def run(name):
    done = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True,
                          cwd=SOURCE, timeout=300, env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1]) if done.stdout.strip() else None


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == [
        "01_forward_kinematics.py", "02_plan_scene.py", "03_stance.py", "04_imitate.py", "05_pddl.py",
        "06_navigate.py"]


def test_forward_kinematics_example():
    out = run("01_forward_kinematics.py")
    assert out["nq"] == 10 and out["jacobian_shape"] == [6, 10]
    assert out["ik_converged"] and out["ik_position_error_m"] < 1e-6
    assert out["tcp_moved_down_m"] == pytest.approx(0.10, abs=1e-6)


def test_plan_example():
    out = run("02_plan_scene.py")
    assert out["status"] == "Solved" and out["iterations"] == 400 and out["waypoints"] >= 2
    assert out["cost"] <= out["tree_cost"] + 1e-12


def test_stance_example():
    out = run("03_stance.py")
    assert out["found"] and out["tip_error_m"] < 1e-4


def test_imitation_example():
    if not (SHARED / "data" / "mocap" / "test_mocap.bvh").is_file():
        pytest.skip("shared data absent")
    out = run("04_imitate.py")
    assert out["stable_by_hand"] == out["frames_by_hand"] == 100
    assert out["unstable_frames"] == 0 and out["trajectory_shape"][0] == out["frames"]


def test_pddl_example():
    out = run("05_pddl.py")
    assert out["valid"] and out["plan_steps"] > 0 and out["goal"]


def test_navigate_example():
    out = run("06_navigate.py")
    assert out["solved"] and out["arrived"] and out["path_valid"]
    assert out["path_length_m"] >= out["straight_line_m"] and out["final_error_m"] < 0.02
    # Eq. A.1 for a pure forward twist: every wheel turns at v / r
    assert out["wheel_speeds_at_half_a_metre_per_second"] == pytest.approx([0.5 / 0.0925] * 4)
