"""mobimo.core against an independent truth: FK from the URDF text in NumPy (conftest), finite
differences for Jacobians, inertials for the CoM, the FK for IK solutions, Aldebaran's numbers."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import mobimo
from conftest import NAO, OMNIROB, UrdfKinematics, random_configuration


def urdf_variables(path):
    root = ET.parse(path).getroot()
    return [j.get("name") for j in root.findall("joint")
            if j.get("type") != "fixed" and j.find("mimic") is None]


@pytest.mark.parametrize("path", [OMNIROB, NAO])
def test_variables_are_the_urdf_joints_in_order(path):
    m = mobimo.core.Model(path)
    assert m.variable_names == urdf_variables(path)
    assert m.nq == len(m.variable_names)


@pytest.mark.parametrize("path", [OMNIROB, NAO])
def test_frame_poses_equal_the_urdf_chain_product(path):
    m = mobimo.core.Model(path)
    truth = UrdfKinematics(path)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = random_configuration(m, rng)
        values = dict(zip(m.variable_names, q))
        poses = m.frame_poses(q)
        assert poses.shape == (len(m.frame_names), 4, 4)
        for name, pose in zip(m.frame_names, poses):
            np.testing.assert_allclose(pose, truth.link_pose(name, values), atol=1e-9)
            np.testing.assert_allclose(m.frame_pose(q, name), pose, atol=1e-12)


def test_omnirob_tcp_pose_is_a_4x4_array(omnirob):
    q = omnirob.neutral()
    pose = omnirob.frame_pose(q, "tcp")
    assert isinstance(pose, np.ndarray) and pose.shape == (4, 4) and pose.dtype == np.float64
    np.testing.assert_allclose(pose[3], [0, 0, 0, 1])
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    # a list or an integer-free tuple is converted; the frame index works as the name
    np.testing.assert_allclose(omnirob.frame_pose(list(q), "tcp"), pose)
    np.testing.assert_allclose(omnirob.frame_pose(q, omnirob.frame_index("tcp")), pose)


def test_nao_gripper_at_zero_matches_aldebaran(nao):
    # r_gripper at q = 0 from Aldebaran's NAO H25 V4.0 link lengths (docs/robots.md)
    p = nao.frame_pose(np.zeros(nao.nq), "r_gripper")[:3, 3]
    torso = nao.frame_pose(np.zeros(nao.nq), "torso")
    local = np.linalg.inv(torso) @ np.append(p, 1.0)
    np.testing.assert_allclose(local[:3], [0.2187, -0.113, 0.08787], atol=1e-4)


def test_bad_input_raises_python_exceptions_with_one_line_messages(omnirob):
    with pytest.raises(ValueError, match=r"q has 3 entries, expected %d" % omnirob.nq):
        omnirob.frame_pose(np.zeros(3), "tcp")
    with pytest.raises(ValueError, match="no_such_link"):
        omnirob.frame_pose(omnirob.neutral(), "no_such_link")
    with pytest.raises(mobimo.ModelError, match="/nonexistent.urdf") as error:
        mobimo.core.Model("/nonexistent.urdf")
    assert isinstance(error.value, RuntimeError) and "\n" not in str(error.value)
    with pytest.raises(ValueError, match="axes"):
        omnirob.frame_jacobian(omnirob.neutral(), "tcp", "sideways")
    bad = np.eye(4)
    bad[:3, :3] *= 2
    with pytest.raises(ValueError, match="rotation"):
        mobimo.core.IkTask.pose(bad)


def rotation_vector(r):
    angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    if angle < 1e-12:
        return np.zeros(3)
    return angle / (2 * np.sin(angle)) * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


@pytest.mark.parametrize("path,frame", [(OMNIROB, "tcp"), (NAO, "r_gripper"), (NAO, "l_sole")])
def test_frame_jacobian_equals_finite_differences(path, frame):
    m = mobimo.core.Model(path)
    rng = np.random.default_rng(3)
    q = random_configuration(m, rng)
    jacobian = m.frame_jacobian(q, frame)
    assert jacobian.shape == (6, m.nq)
    h = 1e-6
    pose = m.frame_pose(q, frame)
    for k in range(m.nq):
        dq = np.zeros(m.nq)
        dq[k] = h
        moved = m.frame_pose(q + dq, frame)
        np.testing.assert_allclose(jacobian[:3, k], (moved[:3, 3] - pose[:3, 3]) / h, atol=1e-5)
        np.testing.assert_allclose(jacobian[3:, k], rotation_vector(moved[:3, :3] @ pose[:3, :3].T) / h, atol=1e-5)
    local = m.frame_jacobian(q, frame, "local")
    r = pose[:3, :3]
    np.testing.assert_allclose(local[:3], r.T @ jacobian[:3], atol=1e-12)
    np.testing.assert_allclose(local[3:], r.T @ jacobian[3:], atol=1e-12)


@pytest.mark.parametrize("path", [OMNIROB, NAO])
def test_center_of_mass_equals_the_urdf_inertials(path):
    m = mobimo.core.Model(path)
    truth = UrdfKinematics(path)
    q = random_configuration(m, np.random.default_rng(11))
    values = dict(zip(m.variable_names, q))
    total, weighted = 0.0, np.zeros(3)
    for link in ET.parse(path).getroot().findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = float(inertial.find("mass").get("value"))
        origin = inertial.find("origin")
        xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()]) if origin is not None else np.zeros(3)
        weighted += mass * (truth.link_pose(link.get("name"), values) @ np.append(xyz, 1))[:3]
        total += mass
    assert m.total_mass == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(m.center_of_mass(q), weighted / total, atol=1e-9)
    # the CoM Jacobian against finite differences of the CoM
    jc = m.com_jacobian(q)
    for k in range(m.nq):
        dq = np.zeros(m.nq)
        dq[k] = 1e-6
        np.testing.assert_allclose(jc[:, k], (m.center_of_mass(q + dq) - m.center_of_mass(q)) / 1e-6, atol=1e-5)


def test_free_functions_with_an_explicit_data(nao):
    data = mobimo.core.Data(nao)
    q = random_configuration(nao, np.random.default_rng(5))
    mobimo.core.forward_kinematics(nao, data, q)
    np.testing.assert_array_equal(data.q, q)
    np.testing.assert_allclose(mobimo.core.frame_pose(nao, data, "r_gripper"), nao.frame_pose(q, "r_gripper"))
    np.testing.assert_allclose(mobimo.core.frame_jacobian(nao, data, "r_gripper"), nao.frame_jacobian(q, "r_gripper"))
    np.testing.assert_allclose(mobimo.core.center_of_mass(nao, data), nao.center_of_mass(q))
    mass, com = mobimo.core.subtree_center_of_mass(nao, data, "base_link" if "base_link" in nao.frame_names else nao.frame_names[0])
    assert mass == pytest.approx(nao.total_mass)
    np.testing.assert_allclose(com, nao.center_of_mass(q), atol=1e-12)


def test_limits_are_read_only_views(omnirob):
    lower = omnirob.lower_limits
    assert not lower.flags.writeable
    assert np.shares_memory(lower, omnirob.lower_limits)  # no copy per access
    assert np.all(lower <= omnirob.upper_limits)


def test_chain_pose_is_the_relative_frame_pose(nao):
    chain = mobimo.core.Chain(nao, "r_sole", "r_gripper", locked=["RHand"])
    assert chain.dof == len(chain.joint_names)
    q = random_configuration(nao, np.random.default_rng(2))
    q[nao.variable_index("RHand")] = 0.0
    expected = np.linalg.inv(nao.frame_pose(q, "r_sole")) @ nao.frame_pose(q, "r_gripper")
    np.testing.assert_allclose(chain.forward(chain.gather(q)), expected, atol=1e-10)
    back = chain.scatter(chain.gather(q), np.zeros(nao.nq))
    np.testing.assert_allclose(chain.gather(back), chain.gather(q))


def test_exact_ik_reaches_a_reachable_pose_by_the_independent_fk(omnirob):
    truth = UrdfKinematics(OMNIROB)
    chain = mobimo.core.Chain(omnirob, "lwr_link_0", "tcp")
    rng = np.random.default_rng(1)
    solved = 0
    for _ in range(10):
        q_goal = random_configuration(omnirob, rng)
        target = chain.forward(chain.gather(q_goal))
        q, result = chain.solve_exact(mobimo.core.IkTask.pose(target), chain.gather(omnirob.neutral()))
        assert result.status in (mobimo.core.IkStatus.Converged, mobimo.core.IkStatus.MaxRestarts)
        if not result.converged:
            continue
        solved += 1
        full = chain.scatter(q, omnirob.neutral())
        values = dict(zip(omnirob.variable_names, full))
        reached = np.linalg.inv(truth.link_pose("lwr_link_0", values)) @ truth.link_pose("tcp", values)
        np.testing.assert_allclose(reached, target, atol=1e-5)
        assert np.all(q >= chain.lower_limits - 1e-12) and np.all(q <= chain.upper_limits + 1e-12)
    assert solved >= 9


def test_dls_and_weighted_dls_move_towards_a_position(omnirob):
    chain = mobimo.core.Chain(omnirob, "lwr_link_0", "tcp")
    q0 = chain.gather(omnirob.neutral())
    goal = chain.gather(omnirob.neutral()) + 0.2
    target = chain.forward(goal)[:3, 3]
    task = mobimo.core.IkTask.position(target)
    q, r = chain.solve_dls(task, q0, mobimo.core.DlsParams.to_tolerance())
    assert r.converged
    assert np.linalg.norm(chain.forward(q)[:3, 3] - target) <= 1e-3
    q, r = chain.solve_weighted_dls(task, q0)
    assert np.linalg.norm(chain.forward(q)[:3, 3] - target) <= r.position_error_m + 1e-12


def test_manipulability_is_sqrt_det_jjt(omnirob):
    chain = mobimo.core.Chain(omnirob, "lwr_link_0", "tcp")
    jacobian = chain.jacobian(chain.gather(random_configuration(omnirob, np.random.default_rng(4))))
    assert mobimo.core.manipulability(jacobian) == pytest.approx(np.sqrt(np.linalg.det(jacobian @ jacobian.T)), rel=1e-9)


def test_static_stability_of_the_nao(nao):
    q = np.zeros(nao.nq)
    result = nao.static_stability(q)
    np.testing.assert_allclose(result.com, nao.center_of_mass(q))
    polygon = nao.support_polygon(q)
    assert polygon.shape[1] == 2 and len(polygon) >= 4
    # standing straight: the CoM projection is inside both soles' hull
    assert result.stable and result.margin_m > 0.01


def test_pose_helpers_follow_urdf_rpy():
    pose = mobimo.core.pose_from_xyz_rpy([1, 2, 3], [0.1, -0.2, 0.3])
    from conftest import _rpy
    np.testing.assert_allclose(pose[:3, :3], _rpy(0.1, -0.2, 0.3), atol=1e-12)
    xyz, rpy = mobimo.core.xyz_rpy(pose)
    np.testing.assert_allclose(xyz, [1, 2, 3])
    np.testing.assert_allclose(rpy, [0.1, -0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(mobimo.core.pose_error(pose, pose), np.zeros(6), atol=1e-12)


def test_joint_positions_include_mimic_joints(nao):
    q = random_configuration(nao, np.random.default_rng(9))
    values = nao.joint_positions(q)
    for name, value in zip(nao.variable_names, q):
        assert values[name] == pytest.approx(value)
    assert set(nao.mimic_joints) <= set(values)
