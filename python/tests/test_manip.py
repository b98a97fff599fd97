"""mobimo.manip against independent truths: every node of a small PTRM and every IK step of a
query keep the map's tip orientation, checked by the URDF forward kinematics written in NumPy
(conftest.UrdfKinematics) and by core FK; edges are shorter than the radius; the HDF5 file
round-trips; and `ptrm bench --json` of the CLI on the same map equals the binding's
(deterministic fields, PTRM only)."""
import numpy as np
import pytest

import mobimo
from mobimo import manip
from conftest import OMNIROB, SOURCE, UrdfKinematics, cli_json

LAB = str(SOURCE / "worlds" / "lab.yaml")


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    ptrm = manip.build(nodes=300, radius=0.12, seed=1, threads=2)
    path = tmp_path_factory.mktemp("ptrm") / "upright.h5"
    manip.save(ptrm, str(path))
    return ptrm, str(path)


@pytest.fixture(scope="module")
def truth():
    return UrdfKinematics(OMNIROB)


def tip_in_root(truth, model, q_full):
    values = dict(zip(model.variable_names, q_full))
    return np.linalg.inv(truth.link_pose("lwr_link_0", values)) @ truth.link_pose("tcp", values)


def rotation_angle(r):
    return np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))


def test_nodes_keep_the_map_orientation(small_map, omnirob, truth):
    ptrm, _ = small_map
    assert ptrm.nodes == 300 and (ptrm.root, ptrm.tip) == ("lwr_link_0", "tcp")
    assert ptrm.positions.shape == (300, 3) and ptrm.configurations.shape == (300, ptrm.dof)
    planner = manip.PtrmPlanner(omnirob, ptrm)
    for i in range(0, 300, 7):
        full = planner.full_configuration(ptrm.configurations[i])
        reached = tip_in_root(truth, omnirob, full)
        assert rotation_angle(reached[:3, :3].T @ ptrm.orientation) < 1e-4, i
        np.testing.assert_allclose(reached[:3, 3], ptrm.positions[i], atol=1e-4)
        # core FK of the same configuration: root pose times the node pose
        np.testing.assert_allclose(omnirob.frame_pose(full, "tcp"),
                                   planner.root_in_world() @ ptrm.pose(i), atol=1e-4)
        assert planner.is_valid(ptrm.configurations[i])


def test_edges_are_symmetric_and_within_the_radius(small_map):
    ptrm, _ = small_map
    count = 0
    for i in range(ptrm.nodes):
        for j in ptrm.neighbours(i):
            assert i in ptrm.neighbours(j)
            assert np.linalg.norm(ptrm.positions[i] - ptrm.positions[j]) < ptrm.edge_radius + 1e-12
            count += 1
    assert count == 2 * ptrm.edges and ptrm.edges > 0


def test_query_keeps_the_tip_orientation(small_map, omnirob, truth):
    ptrm, _ = small_map
    planner = manip.PtrmPlanner(omnirob, ptrm)
    start = max(range(ptrm.nodes), key=lambda i: len(ptrm.neighbours(i)))  # in a big component
    far = np.argsort(-np.linalg.norm(ptrm.positions - ptrm.positions[start], axis=1))
    goal = next(int(j) for j in far if len(planner.shortest_path(start, int(j))) >= 3)
    q_start = ptrm.configurations[start]
    path = planner.plan(q_start, [ptrm.pose(goal)])
    assert path.solved and path.status == "solved" and path.goal == 0, path.reason
    configs = path.configurations
    np.testing.assert_allclose(configs[0], q_start, atol=1e-12)
    for q in configs[:: max(1, len(configs) // 150)]:
        reached = tip_in_root(truth, omnirob, planner.full_configuration(q))
        assert rotation_angle(reached[:3, :3].T @ ptrm.orientation) < 1e-3
    end = tip_in_root(truth, omnirob, planner.full_configuration(configs[-1]))
    np.testing.assert_allclose(end[:3, 3], ptrm.positions[goal], atol=1e-4)
    corners = np.array([w[:3, 3] for w in path.waypoints])
    assert path.length_m == pytest.approx(np.linalg.norm(np.diff(corners, axis=0), axis=1).sum())
    assert path.length_m >= np.linalg.norm(ptrm.positions[goal] - ptrm.positions[start]) - 1e-4
    assert path.straight_line or len(path.nodes) >= 1
    with pytest.raises(ValueError, match="q_start"):
        planner.plan(q_start[:-1], [ptrm.pose(goal)])


def test_file_round_trip_and_corrupt_file(small_map, tmp_path):
    ptrm, path = small_map
    loaded = manip.load(path)
    np.testing.assert_array_equal(loaded.positions, ptrm.positions)
    np.testing.assert_array_equal(loaded.configurations, ptrm.configurations)
    np.testing.assert_array_equal(loaded.orientation, ptrm.orientation)
    assert loaded.edges == ptrm.edges and loaded.neighbours(5) == ptrm.neighbours(5)
    corrupt = tmp_path / "corrupt.h5"
    corrupt.write_bytes(open(path, "rb").read()[:2000])
    with pytest.raises(mobimo.PtrmFileError, match="corrupt.h5"):
        manip.load(str(corrupt))


def test_bench_equals_the_cli_json(small_map):
    _, path = small_map
    run = manip.bench(path, LAB, at="table", queries=4, seed=2, ompl=False)
    ours = run.to_json()
    cli = cli_json("ptrm", "bench", path, "--world", "worlds/lab.yaml", "--at", "table",
                   "--queries", "4", "--seed", "2", "--no-ompl")
    assert set(ours) == set(cli)
    timing = {k for k in cli if "_ms" in k}
    for key in set(cli) - timing:
        assert ours[key] == cli[key], key
    assert ours["nodes"] == 300 and ours["furniture"] == "table" and ours["ompl_success_rate"] is None
    assert run.reachable == cli["reachable"] and run.success_rate == cli["success_rate"]


def test_unknown_action_raises():
    with pytest.raises(ValueError, match="fly"):
        manip.run(str(SOURCE / "worlds" / "apartment.yaml"), "fly omnirob g4 couch-table")


def test_run_equals_the_cli_json(tmp_path):
    apartment = str(SOURCE / "worlds" / "apartment.yaml")
    action = "grasp omnirob g4 couch-table"
    (tmp_path / "ours").mkdir()
    (tmp_path / "cli").mkdir()
    run = manip.run(apartment, action, map_dir=str(tmp_path / "ours"))
    assert run.ok and run.status == "succeeded" and run.changes == {"g4.on": "omnirob"}
    ours = run.to_json()
    cli = cli_json("manip", "run", "--world", "worlds/apartment.yaml", "--action", action,
                   "--maps", str(tmp_path / "cli"))
    assert set(ours) == set(cli)
    for key in set(cli) - {"plan_ms"}:
        assert ours[key] == cli[key], key
    path = run.path
    assert path.solved
    corners = np.array([w[:3, 3] for w in path.waypoints])
    assert path.length_m == pytest.approx(np.linalg.norm(np.diff(corners, axis=0), axis=1).sum())
