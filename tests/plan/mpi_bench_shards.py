#!/usr/bin/env python3
"""`mpirun -n 2 mobimo bench plan` must give the single-process result set.

Our planners stop after a fixed number of iterations (--iterations), so every run is
deterministic given its seed: the sharded runs must equal the single-process runs record by
record (costs, node counts, validity), run i must have been planned on rank i mod 2, and rank 0's
merged summary must equal the single-process summary (times aside). Exit 77 (skip) without mpirun.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

mobimo, mpirun, source = sys.argv[1], sys.argv[2], sys.argv[3]
if not mpirun or not shutil.which(mpirun):
    print("mpirun not found: skipped")
    sys.exit(77)

RUNS = 5
# the scene names its robot relative to the repository root: run from there
args = ["bench", "plan", "--scene", "scenes/plan/collision_free.yaml",
        "--planners", "bi2rrtstar,bi2rrtstar_faithful,rrt_connect", "--runs", str(RUNS),
        "--iterations", "120", "--seed", "3", "--json"]
TIMES = {"first_solution_s", "first_solution_cpu_s", "time_s", "first_solution_s_median",
         "first_solution_cpu_s_median", "simplify_time_s"}


def strip(obj):
    """Drop wall times (they differ between any two runs) and the process bookkeeping."""
    if isinstance(obj, dict):
        return {k: strip(v) for k, v in obj.items()
                if k not in TIMES and k not in ("shard", "shards", "log", "history")}
    if isinstance(obj, list):
        return [strip(v) for v in obj]
    return obj


def records(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


with tempfile.TemporaryDirectory() as tmp:
    single = subprocess.run([mobimo] + args + ["--records", os.path.join(tmp, "one.jsonl")],
                            capture_output=True, text=True, check=True, cwd=source)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    sharded = subprocess.run([mpirun, "--oversubscribe", "-n", "2", mobimo] + args +
                             ["--records", os.path.join(tmp, "two.jsonl")],
                             capture_output=True, text=True, env=env, cwd=source)
    if sharded.returncode != 0:
        print(sharded.stdout, sharded.stderr)
        sys.exit(1)
    one = json.loads(single.stdout)
    two = json.loads(sharded.stdout)  # exactly one JSON object: only rank 0 prints
    assert one["shards"] == 1 and two["shards"] == 2, (one["shards"], two["shards"])
    assert strip(one) == strip(two), (strip(one), strip(two))
    for p in two["planners"]:
        # the planners' contract: valid at their own resolution (the 5x finer invalid_paths is
        # a figure, docs/plan.md; it must merely be the same in both result sets)
        assert p["runs_done"] == RUNS and p["invalid_at_planner_resolution"] == 0, p

    ones = {(r["planner"], r["run"]): r for r in records(os.path.join(tmp, "one.jsonl"))}
    twos = {}
    for rank in (0, 1):
        for r in records(os.path.join(tmp, "two.jsonl.rank%d" % rank)):
            assert r["shard"] == rank and r["run"] % 2 == rank, r
            twos[(r["planner"], r["run"])] = r
    assert ones.keys() == twos.keys(), (sorted(ones), sorted(twos))
    for key in ones:
        assert ones[key]["seed"] == 3 + key[1], ones[key]
        assert strip(ones[key]) == strip(twos[key]), key
print("sharded result set equals the single-process one (%d runs)" % len(ones))
