#!/usr/bin/env python3
"""Plan a scene with BI²RRT* and check the path with the independent validator.

An iteration budget makes the run reproducible on any machine: it is the run of
`mobimo bench plan --scene scenes/plan/collision_free.yaml --planners bi2rrtstar --runs 1
--seed 1 --iterations 400 --json`. A time budget (planner.solve(time=2.0)) is the CLI's
`mobimo plan`; planning releases the GIL, so other Python threads keep running meanwhile.

    PYTHONPATH=build/python python3 docs/examples/python/02_plan_scene.py
"""
import json
import pathlib

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]

scene = mobimo.scene.load(str(ROOT / "scenes" / "plan" / "collision_free.yaml"))
context = mobimo.plan.PlanningContext(scene, seed=1)
planner = mobimo.plan.Planner("bi2rrtstar", seed=1)
planner.setup(context)
status = planner.solve(iterations=400)
path = planner.path(context)                  # waypoints x nq, wrapping joints unwrapped
check = mobimo.plan.validate_path(context, path)  # 5x finer than the planner's edges

stats = planner.statistics
print(json.dumps({
    "scene": scene.name, "status": status.name, "cost": stats.best_cost,
    "tree_cost": stats.tree_cost, "iterations": stats.iterations, "nodes": stats.nodes,
    "waypoints": len(path), "valid": check.valid, "states_checked": check.states_checked,
}))
