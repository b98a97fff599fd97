"""mobimo.reach: a map built from Python is the map `mobimo reach build` writes (same content
checksum), and a stance query from Python on the CLI's inverse map equals `mobimo reach stance
--json`; the returned stance puts the tip on the grasp by the core FK."""
import numpy as np
import pytest

import mobimo
from conftest import CLI, OMNIROB, SOURCE, cli_json

BUILD = {"root": "lwr_link_0", "tip": "tcp", "mode": "arm", "steps": "default=1.0", "voxel": 0.05}


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    work = tmp_path_factory.mktemp("reach")
    rm = mobimo.reach.build(OMNIROB, BUILD["root"], BUILD["tip"], mode=BUILD["mode"],
                            steps=BUILD["steps"], voxel=BUILD["voxel"])
    mobimo.reach.save(rm, str(work / "python.h5"))
    built = cli_json("reach", "build", "--robot", OMNIROB, "--root", BUILD["root"], "--tip",
                     BUILD["tip"], "--mode", BUILD["mode"], "--step", BUILD["steps"], "--voxel",
                     str(BUILD["voxel"]), "--faithful", "--out", str(work / "cli.h5"))
    cli_json("reach", "invert", str(work / "cli.h5"), "--out", str(work / "cli_irm.h5"))
    return rm, built, work


def test_the_python_map_is_the_cli_map(maps):
    rm, built, work = maps
    assert mobimo.reach.file_checksum(str(work / "python.h5")) == built["checksum"]
    assert rm.configs_sampled == built["configs_sampled"]
    assert rm.configs_valid == built["configs_valid"]
    assert rm.num_entries == built["entries"] and rm.num_voxels == built["voxels"]
    assert rm.joint_names == built["joints"]
    loaded = mobimo.reach.load(str(work / "cli.h5"))
    np.testing.assert_array_equal(loaded.manipulability, rm.manipulability)
    assert mobimo.reach.file_kind(str(work / "cli_irm.h5")) == "irm"
    with pytest.raises(mobimo.MapFileError, match="cli_irm.h5"):
        mobimo.reach.load(str(work / "cli_irm.h5"))


def test_map_entries_hold_valid_manipulability(maps, omnirob):
    rm, _, _ = maps
    chain = mobimo.core.Chain(omnirob, "lwr_link_0", "tcp")
    for entry in range(0, rm.num_entries, max(1, rm.num_entries // 25)):
        q = rm.chain_configuration(entry)
        w = mobimo.core.manipulability(chain.jacobian(q))
        assert rm.manipulability[entry] == pytest.approx(w, rel=1e-5, abs=1e-6)


def test_stance_query_equals_the_cli(maps, omnirob):
    _, _, work = maps
    q = omnirob.neutral()
    arm = [omnirob.variable_index(f"lwr_joint_{k}") for k in range(1, 8)]
    q[arm] = [0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0]
    q[:3] = [0.4, -0.3, 0.5]
    xyz, rpy = mobimo.core.xyz_rpy(omnirob.frame_pose(q, "tcp"))
    grasp = mobimo.core.pose_from_xyz_rpy(xyz, rpy)
    irm = mobimo.reach.load_inverse(str(work / "cli_irm.h5"))
    selector = mobimo.reach.StanceSelector(irm)
    s = selector.select(grasp)
    cli = cli_json("reach", "stance", str(work / "cli_irm.h5"), "--grasp",
                   ",".join(repr(float(v)) for v in [*xyz, *rpy]))
    assert s.found and cli["found"]
    assert [s.x, s.y, s.yaw] == cli["stance"]
    assert selector.joint_positions(s.q) == cli["configuration"]
    for key in ("manipulability", "refined", "position_error_m", "orientation_error_rad", "candidates"):
        assert getattr(s, key) == cli[key], key
    # the stance puts the tip on the grasp (core FK, the robot at the stance)
    tip = selector.tip_in_world(s.q, s.x, s.y, s.yaw)
    assert np.linalg.norm(tip[:3, 3] - grasp[:3, 3]) == pytest.approx(s.position_error_m, abs=1e-9)
    assert s.position_error_m < 1e-4
