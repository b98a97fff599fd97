"""mobimo.assist: PDDL plans from Python equal `mobimo pddl plan --json` (the deterministic lazy
GBFS), every plan validates (and an edited one does not), PddlError names file and line, and the
goal menu driven by the same commands gives the CLI's goal and plan."""
import json
import subprocess

import pytest

import mobimo
from conftest import CLI, SOURCE, cli_json

DOMAIN = str(SOURCE / "scenes" / "assist" / "domestic.pddl")
PROBLEM = str(SOURCE / "scenes" / "assist" / "domestic-s5.pddl")


@pytest.fixture(scope="module")
def task():
    domain = mobimo.assist.load_domain(DOMAIN)
    return domain, mobimo.assist.load_problem(PROBLEM, domain)


def test_lazy_gbfs_plan_equals_the_cli(task):
    domain, problem = task
    r = mobimo.assist.plan(domain, problem, search="lazy-gbfs")
    cli = cli_json("pddl", "plan", DOMAIN, PROBLEM, "--search", "lazy-gbfs")
    assert r.solved and cli["solved"]
    assert r.plan == cli["plan"] and r.cost == cli["cost"]
    assert (r.expanded, r.atoms, r.actions, r.phase) == (cli["expanded"], cli["atoms"], cli["actions"], cli["phase"])


def test_plans_validate_and_edited_plans_do_not(task, tmp_path):
    domain, problem = task
    r = mobimo.assist.plan(domain, problem, search="anytime", time_limit=2.0)
    v = mobimo.assist.validate(domain, problem, r.plan)
    assert v.valid and v.cost == pytest.approx(r.cost) and v.steps_applied == len(r.plan)
    plan_file = tmp_path / "plan.txt"
    plan_file.write_text("\n".join(r.plan) + "\n")
    cli = cli_json("pddl", "validate", DOMAIN, PROBLEM, str(plan_file))
    assert cli["valid"] and cli["cost"] == v.cost
    broken = mobimo.assist.validate(domain, problem, r.plan[1:])
    assert not broken.valid and broken.reason
    if broken.failed_step is not None:
        assert broken.failed_step == 0


def test_pddl_errors_name_file_and_line(task):
    domain, _ = task
    with pytest.raises(mobimo.PddlError, match=r"^bad\.pddl:2:") as error:
        mobimo.assist.parse_domain("(define (domain d)\n  (:predicates (p ?x)\n", "bad.pddl")
    assert "\n" not in str(error.value)
    with pytest.raises(ValueError, match="search"):
        mobimo.assist.plan(domain, task[1], search="dfs")


def test_goal_menu_equals_the_cli(task):
    domain, problem = task
    commands = ["down", "select", "select", "select", "select", "select", "select"]
    assistant = mobimo.assist.GoalAssistant(domain, problem)
    menu = mobimo.assist.GoalMenu(assistant)
    assert menu.entries and menu.cursor == 0 and not menu.finished
    for c in commands:
        if menu.finished:
            break
        menu.command(c)
    done = subprocess.run([CLI, "assist", "menu", "--domain", DOMAIN, "--problem", PROBLEM, "--json"],
                          input="\n".join(commands) + "\n", capture_output=True, text=True, cwd=SOURCE,
                          timeout=120)
    cli = json.loads(done.stdout)
    assert menu.finished == cli["finished"]
    assert cli["finished"]  # the command sequence fixes a goal
    if cli["finished"]:
        assert menu.goal_text == cli["goal"] and menu.path == cli["path"]
        assert assistant.goal_names(menu) == cli["goals"]
        r = assistant.plan(menu)
        assert r.plan == cli["plan"] and r.cost == cli["cost"]
    with pytest.raises(ValueError, match="menu command"):
        menu.command("jump")
    assert isinstance(menu.view(), dict)
