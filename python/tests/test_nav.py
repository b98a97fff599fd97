"""mobimo.nav against independent truths: a planned SE(2) path checked collision free here by
sampling the footprint polygon on the grid in NumPy, the tracked run ending at the goal, the
validator agreeing with that sampling on a path through a wall, and `nav plan --json` of the CLI
on the same map and query equal to the binding's (deterministic fields)."""
import threading
import time

import numpy as np
import pytest

import mobimo
from mobimo import nav, world
from conftest import OMNIROB, SOURCE, UrdfKinematics, cli_json

APARTMENT = str(SOURCE / "worlds" / "apartment.yaml")
START, GOAL = np.array([5.5, 12.6, 0.0]), np.array([12.0, 6.0, 1.57])


@pytest.fixture(scope="module")
def map_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("nav") / "apartment.yaml"
    grid = world.occupancy_grid(world.load(APARTMENT), 0.05)
    world.save_occupancy_grid(grid, str(path))
    return str(path)


@pytest.fixture(scope="module")
def session(map_file):
    return nav.Session(map_file)


def inside(polygon, points):
    """Points inside a counter-clockwise convex polygon (boundary included)."""
    ok = np.ones(len(points), bool)
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        ok &= (b[0] - a[0]) * (points[:, 1] - a[1]) - (b[1] - a[1]) * (points[:, 0] - a[0]) >= -1e-12
    return ok


def footprint_samples(polygon, spacing=0.02):
    """Points filling the polygon (base frame): a lattice inside plus its boundary."""
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0] + spacing, spacing),
                         np.arange(lo[1], hi[1] + spacing, spacing))
    lattice = np.column_stack([xs.ravel(), ys.ravel()])
    lattice = lattice[inside(polygon, lattice)]
    edges = [a + t * (b - a) for a, b in zip(polygon, np.roll(polygon, -1, axis=0))
             for t in np.linspace(0, 1, 20)]
    return np.vstack([lattice, edges])


def blocked_cells(grid, polygon, path, step=0.01):
    """Cells under the footprint sampled along the path (straight segments, heading the short
    way) that are not free (0), or outside the map."""
    cells = grid.cells
    samples = footprint_samples(polygon)
    hits = []
    for a, b in zip(path[:-1], path[1:]):
        dth = (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi
        n = max(1, int(np.ceil(max(np.linalg.norm(b[:2] - a[:2]), abs(dth)) / step)))
        for t in np.linspace(0, 1, n + 1):
            x, y = a[:2] + t * (b[:2] - a[:2])
            th = a[2] + t * dth
            c, s = np.cos(th), np.sin(th)
            world_points = samples @ np.array([[c, s], [-s, c]]) + [x, y]
            ij = np.floor((world_points - grid.origin[:2]) / grid.resolution).astype(int)
            out = (ij[:, 0] < 0) | (ij[:, 1] < 0) | (ij[:, 0] >= grid.width) | (ij[:, 1] >= grid.height)
            if out.any():
                hits.append((x, y, th))
                continue
            if (cells[ij[:, 1], ij[:, 0]] != 0).any():
                hits.append((x, y, th))
    return hits


def test_planned_path_is_collision_free_on_the_grid(session):
    query = session.plan(START, GOAL, seed=1)
    assert query.solved and query.ok and query.reason == ""
    path = query.path
    np.testing.assert_allclose(path[0], START, atol=1e-9)
    np.testing.assert_allclose(path[-1], GOAL, atol=1e-9)
    assert query.path_length_m == pytest.approx(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1).sum())
    assert query.path_length_m >= np.linalg.norm(GOAL[:2] - START[:2])
    polygon = session.footprint
    assert polygon.shape[1] == 2 and len(polygon) >= 3
    assert blocked_cells(session.grid, polygon, path) == []
    assert query.path_check.valid and query.path_check.poses_checked > len(path)


def test_validator_agrees_with_sampling_through_a_wall(session):
    # straight from start to goal crosses the apartment's walls
    direct = np.array([START, GOAL])
    polygon = session.footprint
    hits = blocked_cells(session.grid, polygon, direct)
    check = nav.validate_path(session.grid, polygon, direct)
    assert hits and not check.valid and check.first_collision is not None
    assert nav.footprint_collision(session.grid, polygon, check.first_collision) is not None
    assert nav.footprint_collision(session.grid, polygon, START) is None


@pytest.mark.parametrize("faithful", [False, True])
def test_plan_equals_the_cli_json(session, map_file, faithful):
    if faithful:  # the seed's planner settings (step 0.4, no shortcutting)
        session = nav.Session(map_file, faithful=True)
    query = session.plan(START, GOAL, seed=4)
    ours = session.to_json(query)
    cli = cli_json("nav", "plan", "--map", map_file, "--from", "5.5,12.6,0", "--to", "12,6,1.57",
                   "--seed", "4", *(["--faithful"] if faithful else []))
    assert ours["planner"] == ("faithful" if faithful else "improved")
    timing = {"plan_ms", "plan_cpu_ms"}
    assert set(ours) == set(cli)
    for key in set(cli) - timing - {"path", "path_length_m"}:
        assert ours[key] == cli[key], key
    assert ours["path_length_m"] == pytest.approx(cli["path_length_m"], abs=1e-9)
    np.testing.assert_allclose(np.array(ours["path"]), np.array(cli["path"]), atol=1e-9)
    np.testing.assert_allclose(query.path, np.array(cli["path"]), atol=1e-9)


def test_run_tracks_to_the_goal(map_file):
    session = nav.Session(map_file, world=APARTMENT)
    query = session.run(START, GOAL, seed=1)
    assert query.executed and query.ok and query.track.arrived
    track = query.track
    assert np.linalg.norm(track.final_pose[:2] - GOAL[:2]) == pytest.approx(track.final_error_m)
    assert track.final_error_m < 0.02 and query.trajectory_check.valid
    assert session.to_json(query)["arrived"] is True


def test_bench_pairs_start_free(session):
    result = session.bench(pairs=2, seed=3)
    assert result.pairs == 2 and result.starts.shape == (2, 3)
    polygon = session.footprint
    for pose in np.vstack([result.starts, result.goals]):
        assert blocked_cells(session.grid, polygon, np.array([pose, pose])) == []
    assert session.bench_to_json(result)["pairs"] == 2


def test_bench_releases_the_gil(session):
    results = []
    thread = threading.Thread(target=lambda: results.append(session.bench(pairs=3, seed=5)))
    ticks = 0
    t0 = time.monotonic()
    thread.start()
    while thread.is_alive():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    # with the GIL held through the call this loop could not run while the thread works
    assert results and results[0].pairs == 3
    assert time.monotonic() - t0 > 0.02 and ticks >= 10


def test_bad_input(session, map_file, tmp_path):
    with pytest.raises(ValueError, match="outside the map"):
        session.plan([-100.0, 0.0, 0.0], GOAL)
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises((ValueError, RuntimeError), match="bad.yaml|nowhere.pgm"):
        nav.Session(str(bad))
    with pytest.raises(ValueError, match="path"):
        nav.validate_path(session.grid, session.footprint, np.zeros((2, 2)))


def test_approach_equals_the_cli_json_and_reaches_the_grasp(tmp_path, omnirob):
    # a coarse omniRob arm map (0.6 rad steps, 5 cm voxels), enough for a stance
    arm_map = mobimo.reach.build(OMNIROB, "lwr_link_0", "tcp", steps="0.6", voxel=0.05)
    irm = str(tmp_path / "irm.h5")
    mobimo.reach.save_inverse(mobimo.reach.invert(arm_map), irm)
    run = nav.approach(APARTMENT, irm, "couch-table", object="g4")
    assert run.ok and run.status == "succeeded" and run.purpose == "grasp"
    ours = run.to_json()
    cli = cli_json("nav", "approach", "--world", "worlds/apartment.yaml", "--irm", irm,
                   "--target", "couch-table", "--object", "g4")
    assert set(ours) == set(cli)
    for key in set(cli) - {"plan_ms"}:
        assert ours[key] == cli[key], key
    # the stance's arm configuration with the base at the stance puts the tcp on the grasp
    q = run.arm.copy()
    q[:3] = run.stance
    tcp = UrdfKinematics(OMNIROB).link_pose("tcp", dict(zip(omnirob.variable_names, q)))
    assert np.linalg.norm(tcp[:3, 3] - run.tcp_goal[:3, 3]) < 0.01
    np.testing.assert_allclose(run.tcp_goal[:3, 3], ours["tcp_goal"], atol=1e-12)
