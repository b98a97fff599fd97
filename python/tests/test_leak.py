"""No leak through the bindings: resident memory stays flat over repeated calls (FK with array
results, exceptions, objects created and dropped). The 10^6-call run is in
python/bench_fk.py (docs/python.md)."""
import gc

import numpy as np
import pytest

import mobimo


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 // 1024


def growth(call, n):
    for _ in range(n // 10):  # warm up: pools, caches, first allocations
        call()
    gc.collect()
    before = rss_kib()
    for _ in range(n):
        call()
    gc.collect()
    return rss_kib() - before


def test_frame_pose_does_not_leak(omnirob):
    q = omnirob.neutral()
    # 100 000 results of 4x4 doubles = 12.8 MB if each one leaked
    assert growth(lambda: omnirob.frame_pose(q, "tcp"), 100_000) < 1024


def test_jacobians_and_exceptions_do_not_leak(omnirob):
    q = omnirob.neutral()
    bad = np.zeros(3)

    def failing():
        try:
            omnirob.frame_pose(bad, "tcp")
        except ValueError:
            pass

    assert growth(lambda: omnirob.frame_jacobian(q, "tcp"), 30_000) < 1024
    assert growth(failing, 30_000) < 1024


def test_objects_are_freed(omnirob):
    def cycle():
        world = mobimo.collision.CollisionWorld(omnirob)
        world.update(omnirob.neutral())
        chain = mobimo.core.Chain(omnirob, "lwr_link_0", "tcp")
        chain.solve_exact(mobimo.core.IkTask.position([0.3, 0.2, 0.5]), np.zeros(chain.dof))

    assert growth(cycle, 500) < 2048
