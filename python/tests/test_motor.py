"""mobimo.motor: joint weights learned from Python equal `mobimo motor learn --json` on a shared
recording, and the result is internally consistent (the seed learner is the refined one's start)."""
import numpy as np
import pytest

import mobimo
from conftest import cli_json, shared_file


@pytest.mark.parametrize("learner", ["seed", "refined"])
def test_learning_a_shared_recording_equals_the_cli(learner):
    path = shared_file("mocap/Meri-020.mvnx")
    trial = mobimo.motor.learn(path, side="left", learner=learner)
    cli = cli_json("motor", "learn", path, "--side", "left", "--learner", learner)
    names = mobimo.motor.upper_body_joint_names()
    assert len(names) == 19 and set(cli["weights"]) == set(names)  # JSON keys are sorted
    r = trial.learned
    assert r.learner == cli["learner"]
    np.testing.assert_array_equal(r.weights, [cli["weights"][n] for n in names])
    np.testing.assert_array_equal(r.joint_rmse, [cli["joint_rmse_per_joint_rad"][n] for n in names])
    assert r.tracking_error_m * 100.0 == cli["ee_tracking_error_cm"]
    assert r.joint_rmse_rad == cli["joint_rmse_rad"]
    assert r.iterations == cli["iterations"] and r.controller_runs == cli["controller_runs"]
    if learner == "refined":
        assert r.seed is not None
        np.testing.assert_array_equal(r.seed.weights, [cli["seed"]["weights"][n] for n in names])
        # the refinement never makes the residual it minimizes worse
        assert r.joint_rmse_rad <= r.seed.joint_rmse_rad + 1e-12
    assert np.all(r.weights > 0)


def test_bad_input():
    with pytest.raises(ValueError, match="side"):
        mobimo.motor.learn("x.mvnx", side="middle")
    with pytest.raises(ValueError, match="learner"):
        mobimo.motor.learn("x.mvnx", learner="best")
    with pytest.raises(RuntimeError, match="/nonexistent.mvnx"):
        mobimo.motor.learn("/nonexistent.mvnx")
    assert mobimo.motor.subject_of_file("P03_T02.mvnx") == "P03"
