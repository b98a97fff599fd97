#!/usr/bin/env python3
"""The FK call overhead of the bindings and the leak check over 10^6 calls; prints one JSON
object.

Times are thread CPU time (the machine is shared: wall time depends on the load).
python_call_ns: one `Model.frame_pose(q, "tcp")` from Python (FK + frame pose + a new 4x4
array), best of `repeats` loops of `calls`; cpp_loop_ns: the same FK + frame pose + 16 numbers
copied out in a C++ loop in this process (mobimo.core.benchmark_frame_pose), same model, q and
frame; overhead_ns = python - C++ (goal: <= 1000). Also the free-function form
(forward_kinematics + frame_pose with an explicit Data) and a pybind11 call doing nothing
(Model.nq), the floor of any call. rss_*: resident memory before and after 10^6 calls
(goal: flat).

    PYTHONPATH=build/python python3 python/bench/bench_fk.py [--calls N] [--leak-calls N] [--robot URDF]
"""
import argparse
import json
import pathlib
import time

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[2]


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 // 1024


def best_ns(loop, calls, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.thread_time_ns()
        loop(calls)
        best = min(best, (time.thread_time_ns() - t0) / calls)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robot", default=str(ROOT / "models" / "omnirob.urdf"))
    parser.add_argument("--frame", default="tcp")
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--leak-calls", type=int, default=1_000_000)
    a = parser.parse_args()
    m = mobimo.core.Model(a.robot)
    q = m.neutral() + 0.1
    frame = a.frame
    data = mobimo.core.Data(m)
    fk, pose = mobimo.core.forward_kinematics, mobimo.core.frame_pose

    def method(n):
        f = m.frame_pose
        for _ in range(n):
            f(q, frame)

    def free(n):
        for _ in range(n):
            fk(m, data, q)
            pose(m, data, frame)

    def empty(n):
        for _ in range(n):
            m.nq

    method(1000)
    python_ns = best_ns(method, a.calls, a.repeats)
    cpp_ns = min(mobimo.core.benchmark_frame_pose(m, q, frame, a.calls) for _ in range(a.repeats))
    free_ns = best_ns(free, a.calls, a.repeats)
    empty_ns = best_ns(empty, a.calls, a.repeats)

    method(a.leak_calls // 10)
    before = rss_kib()
    method(a.leak_calls)
    after = rss_kib()
    print(json.dumps({
        "robot": m.name, "frame": frame, "nq": m.nq, "calls": a.calls, "repeats": a.repeats,
        "python_call_ns": round(python_ns, 1), "cpp_loop_ns": round(cpp_ns, 1),
        "overhead_ns": round(python_ns - cpp_ns, 1),
        "free_functions_ns": round(free_ns, 1), "empty_call_ns": round(empty_ns, 1),
        "leak_calls": a.leak_calls, "rss_kib_before": before, "rss_kib_after": after,
        "rss_growth_kib": after - before,
    }))


if __name__ == "__main__":
    main()
