"""mobimo.scene and mobimo.plan: scene files as the YAML says, planning contexts against the core
FK and the collision world, deterministic planning (an iteration budget) equal to the CLI's
`bench plan --iterations`, the independent validator, and the GIL released while planning."""
import threading
import time

import numpy as np
import pytest

import mobimo
from conftest import NAO, SOURCE, cli_json

COLLISION_FREE = str(SOURCE / "scenes" / "plan" / "collision_free.yaml")
LIQUID = str(SOURCE / "scenes" / "plan" / "liquid_transport.yaml")


def test_scene_fields_are_the_yaml_ones():
    s = mobimo.scene.load(COLLISION_FREE)
    assert s.name == "collision_free" and s.ee_link == "tcp"
    assert s.robot_path.endswith("models/omnirob.urdf")
    np.testing.assert_allclose(s.bounds_min, [-1.5, -2.5, 0])
    np.testing.assert_allclose(s.bounds_max, [7.0, 2.5, 2.5])
    names = [o.name for o in s.obstacles]
    assert names == ["wall_left", "wall_right", "pillar_a", "pillar_b", "crate", "ball", "table"]
    ball = s.obstacles[names.index("ball")]
    assert isinstance(ball.shape, mobimo.collision.Sphere) and ball.shape.radius == 0.3
    np.testing.assert_allclose(ball.pose[:3, 3], [1.0, 1.6, 0.3])
    np.testing.assert_allclose(s.start_config, [0, 0, 0, 0, 0.5, 0, -1.2, 0, 0.6, 0])
    assert s.start_pose is None and not s.constrained
    assert mobimo.scene.load(LIQUID).constrained


def test_bad_scenes_raise_scene_error_with_file_and_line(omnirob):
    with pytest.raises(mobimo.SceneError, match="/nonexistent.yaml"):
        mobimo.scene.load("/nonexistent.yaml")
    with pytest.raises(mobimo.SceneError, match=r"^bad.yaml:\d+: ") as error:
        mobimo.scene.parse("name: x\nrobot: models/omnirob.urdf\nwhat: 1\n", "bad.yaml", str(SOURCE))
    assert "\n" not in str(error.value)
    with pytest.raises(mobimo.SceneError):
        mobimo.scene.validate(mobimo.scene.load(COLLISION_FREE), mobimo.core.Model(NAO))
    mobimo.scene.validate(mobimo.scene.load(COLLISION_FREE), omnirob)


def test_context_agrees_with_core_and_collision(omnirob):
    s = mobimo.scene.load(COLLISION_FREE)
    context = mobimo.plan.PlanningContext(s)
    assert context.variable_names == omnirob.variable_names
    np.testing.assert_allclose(context.start, s.start_config)
    np.testing.assert_allclose(context.ee_pose(context.goal), omnirob.frame_pose(context.goal, "tcp"), atol=1e-12)
    assert context.is_valid(context.start) and context.invalidity_reason(context.start) == ""
    # the same verdicts as a collision world of the scene built by hand
    world = mobimo.collision.CollisionWorld(omnirob)
    world.add_scene(s)
    rng = np.random.default_rng(1)
    lo, hi = context.lower_limits, context.upper_limits
    for _ in range(30):
        q = lo + rng.random(omnirob.nq) * (hi - lo)
        world.update(q)
        assert context.is_valid(q) == (not world.in_collision())
        if not context.is_valid(q):
            assert context.invalidity_reason(q)


def test_an_iteration_budget_plans_the_cli_benchmark_run():
    seed, iterations = 3, 400
    s = mobimo.scene.load(COLLISION_FREE)
    context = mobimo.plan.PlanningContext(s, seed=seed)
    planner = mobimo.plan.Planner("bi2rrtstar", seed=seed)
    planner.setup(context)
    assert planner.solve(iterations=iterations) == mobimo.plan.PlannerStatus.Solved
    stats = planner.statistics
    path = planner.path(context)
    assert stats.iterations == iterations and path.shape[1] == 10
    np.testing.assert_allclose(path[0], context.start)
    np.testing.assert_allclose(path[-1], context.goal, atol=1e-9)
    # the CLI benchmark, one run with this seed and budget, gets the same planner run
    out = cli_json("bench", "plan", "--scene", COLLISION_FREE, "--planners", "bi2rrtstar", "--runs",
                   "1", "--seed", str(seed), "--iterations", str(iterations))
    (ours,) = out["planners"]
    assert ours["cost_at_budget_median"] == pytest.approx(stats.best_cost, rel=1e-12)
    assert ours["tree_cost_at_budget_median"] == pytest.approx(stats.tree_cost, rel=1e-12)
    # and so does the binding of the benchmark itself
    mine = mobimo.plan.benchmark(s, ["bi2rrtstar"], runs=1, seed=seed, iterations=iterations)
    timing = ("first_solution_s_median", "first_solution_cpu_s_median")
    for key, value in out["planners"][0].items():
        if key not in timing:
            assert mine["planners"][0][key] == value, key
    # the validator: valid at 5x the planner's resolution and at its own
    v = mobimo.plan.validate_path(context, path)
    assert v.valid == (ours["invalid_paths"] == 0)
    assert mobimo.plan.validate_path(context, path, resolution=context.edge_resolution).valid


def test_the_validator_finds_a_path_through_the_wall():
    context = mobimo.plan.PlanningContext(mobimo.scene.load(COLLISION_FREE))
    through = np.array([context.start, context.goal])  # straight through wall and table
    v = mobimo.plan.validate_path(context, through)
    assert not v.valid and v.reason == "collision" and v.colliding_pair
    with pytest.raises(ValueError, match="columns"):
        mobimo.plan.validate_path(context, np.zeros((2, 3)))


def test_constrained_plan_keeps_the_task_bounds():
    context = mobimo.plan.PlanningContext(mobimo.scene.load(LIQUID), seed=1)
    planner = mobimo.plan.Planner("bi2rrtstar", seed=1)
    planner.setup(context)
    planner.solve(time=5.0, iterations=300)
    assert planner.has_solution
    path = planner.path(context)
    v = mobimo.plan.validate_path(context, path)
    assert v.max_constraint_violation <= 1e-3
    assert all(context.violation(q) <= 1e-3 for q in path)


def test_planning_releases_the_gil():
    context = mobimo.plan.PlanningContext(mobimo.scene.load(COLLISION_FREE))
    planner = mobimo.plan.Planner("bi2rrtstar")
    planner.setup(context)
    thread = threading.Thread(target=planner.solve, kwargs={"time": 0.5})
    ticks = 0
    thread.start()
    t0 = time.monotonic()
    while thread.is_alive():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    # with the GIL held for 0.5 s this loop could not have run; released it ticks ~every ms
    assert time.monotonic() - t0 >= 0.4
    assert ticks >= 50
    assert planner.has_solution


def test_planner_misuse():
    with pytest.raises(ValueError, match="unknown planner 'astar'"):
        mobimo.plan.Planner("astar")
    planner = mobimo.plan.Planner()
    with pytest.raises(RuntimeError, match="setup"):
        planner.solve(iterations=10)
    assert "ompl:RRTConnect" in mobimo.plan.planner_names()


def test_every_variant_runs_as_in_the_cli_benchmark():
    seed, iterations = 2, 200
    names = ["rrt", "rrtstar", "informed_rrtstar", "birrtstar", "rrt_connect", "bi2rrtstar_faithful"]
    out = cli_json("bench", "plan", "--scene", COLLISION_FREE, "--planners", ",".join(names),
                   "--runs", "1", "--seed", str(seed), "--iterations", str(iterations))
    by_name = {p["name"]: p for p in out["planners"]}
    s = mobimo.scene.load(COLLISION_FREE)
    for name in names:
        faithful = name.endswith("_faithful")
        context = mobimo.plan.PlanningContext(s, improved=not faithful, seed=seed)
        planner = mobimo.plan.Planner(name.removesuffix("_faithful"), improved=not faithful, seed=seed)
        planner.setup(context)
        planner.solve(iterations=iterations)
        expected = by_name[name]["cost_at_budget_median"]  # over valid solutions only
        valid = planner.has_solution and mobimo.plan.validate_path(context, planner.path(context)).valid
        assert by_name[name]["successes"] == int(valid), name
        if valid:
            assert expected == pytest.approx(planner.statistics.best_cost, rel=1e-12), name
        else:
            assert expected is None, name
