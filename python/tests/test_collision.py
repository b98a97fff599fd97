"""mobimo.collision against geometry: shape poses from the URDF's collision origins, contacts and
distances of spheres placed at known points (sphere-sphere and sphere-cylinder distances are
exact in FCL's GJK)."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import mobimo
from conftest import OMNIROB, _rpy


def collision_origins(path):
    """link -> 4x4 origin of its single <collision> (links with one shape only)."""
    out = {}
    for link in ET.parse(path).getroot().findall("link"):
        shapes = link.findall("collision")
        if len(shapes) != 1:
            continue
        origin = shapes[0].find("origin")
        pose = np.eye(4)
        if origin is not None:
            pose[:3, :3] = _rpy(*[float(v) for v in origin.get("rpy", "0 0 0").split()])
            pose[:3, 3] = [float(v) for v in origin.get("xyz", "0 0 0").split()]
        out[link.get("name")] = pose
    return out


@pytest.fixture()
def world(omnirob):
    return mobimo.collision.CollisionWorld(omnirob)


def test_shape_poses_are_link_poses_times_collision_origins(omnirob, world):
    q = omnirob.neutral()
    world.update(q)
    origins = collision_origins(OMNIROB)
    assert set(origins) <= set(world.link_names)
    for link, origin in origins.items():
        (pose,) = world.shape_poses(link)
        np.testing.assert_allclose(pose, omnirob.frame_pose(q, link) @ origin, atol=1e-12)


def test_a_ball_at_the_flange_collides_and_its_distance_is_exact(omnirob, world):
    q = omnirob.neutral()
    world.update(q)
    assert not world.in_collision("self")
    # lwr_link_7 carries a cylinder; put a ball on its axis beyond the flange
    link_pose = world.shape_poses("lwr_link_7")[0]
    axis = link_pose[:3, 2]
    radius = 0.05
    ball_at = link_pose[:3, 3] + axis * 0.5
    world.add_object("ball", mobimo.collision.Sphere(radius), mobimo.core.pose_from_xyz_rpy(ball_at, [0, 0, 0]))
    assert world.has_object("ball") and world.object_names == ["ball"]
    free = world.minimum_distance("environment")
    assert free.distance > 0 and free.second == "ball" and free.environment
    # moving the ball away from the robot's nearest point by 0.1 m adds 0.1 m
    normal = (free.point_second - free.point_first) / np.linalg.norm(free.point_second - free.point_first)
    world.set_object_pose("ball", mobimo.core.pose_from_xyz_rpy(ball_at + 0.1 * normal, [0, 0, 0]))
    assert world.minimum_distance("environment").distance == pytest.approx(free.distance + 0.1, abs=1e-6)
    # onto the nearest point: contact, reported by name
    world.set_object_pose("ball", mobimo.core.pose_from_xyz_rpy(free.point_first, [0, 0, 0]))
    assert world.in_collision("environment") and world.in_collision()
    pairs = world.colliding_pairs("environment")
    assert any(p.second == "ball" and p.environment for p in pairs)
    assert world.minimum_distance("environment").distance == 0.0
    assert world.remove_object("ball") and not world.in_collision()


def test_allowed_pairs_and_attached_objects(omnirob, world):
    world.update(omnirob.neutral())
    checked = world.checked_pairs("self")
    assert checked and all(not world.is_collision_allowed(a, b) for a, b in checked)
    world.attach_object("tool", "tcp", mobimo.collision.Sphere(0.02), np.eye(4))
    assert world.attached_object_names == ["tool"]
    tool = world.shape_poses("tool")[0]
    np.testing.assert_allclose(tool, omnirob.frame_pose(omnirob.neutral(), "tcp"), atol=1e-12)
    assert world.detach_object("tool")
    with pytest.raises(ValueError, match="no_link"):
        world.attach_object("x", "no_link", mobimo.collision.Sphere(0.1), np.eye(4))
    with pytest.raises(ValueError, match="scope"):
        world.in_collision("everything")


def test_broad_phase_gives_the_same_verdicts(omnirob, world):
    world.add_object("table", mobimo.collision.Box([0.8, 0.6, 0.75]), mobimo.core.pose_from_xyz_rpy([0.9, 0, 0.375], [0, 0, 0]))
    rng = np.random.default_rng(0)
    from conftest import random_configuration
    verdicts = []
    for _ in range(50):
        q = random_configuration(omnirob, rng)
        q[:3] = rng.uniform(-0.5, 0.5, 3)
        world.update(q)
        world.broad_phase = True
        fast = world.in_collision()
        world.broad_phase = False
        verdicts.append((fast, world.in_collision()))
    assert all(a == b for a, b in verdicts)
    assert any(a for a, _ in verdicts) and not all(a for a, _ in verdicts)
