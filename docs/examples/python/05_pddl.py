#!/usr/bin/env python3
"""Plan a domestic service task in PDDL, validate the plan, and choose a goal with the goal menu.

    PYTHONPATH=build/python python3 docs/examples/python/05_pddl.py
"""
import json
import pathlib

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]
domain = mobimo.assist.load_domain(str(ROOT / "scenes" / "assist" / "domestic.pddl"))
problem = mobimo.assist.load_problem(str(ROOT / "scenes" / "assist" / "domestic-s5.pddl"), domain)

result = mobimo.assist.plan(domain, problem, search="anytime", time_limit=3.0)
check = mobimo.assist.validate(domain, problem, result.plan)

assistant = mobimo.assist.GoalAssistant(domain, problem)
menu = mobimo.assist.GoalMenu(assistant)
root_entries = menu.entries
for _ in range(20):  # always the first entry: the menu refines until a goal is fixed
    if menu.finished:
        break
    menu.command("select")
goal_plan = assistant.plan(menu)

print(json.dumps({"plan_steps": len(result.plan), "cost": result.cost, "valid": check.valid,
                  "menu_root": root_entries, "goal": menu.goal_text,
                  "goal_plan_steps": len(goal_plan.plan)}))
