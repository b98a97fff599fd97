#!/usr/bin/env python3
"""Build a (coarse) reachability map of the omniRob arm, invert it and ask for the best base
stance for a grasp; the stance is checked with the core FK.

    PYTHONPATH=build/python python3 docs/examples/python/03_stance.py
"""
import json
import pathlib

import numpy as np

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]
URDF = str(ROOT / "models" / "omnirob.urdf")

# the seed's map (every valid configuration kept), 1 rad steps: a few seconds
rm = mobimo.reach.build(URDF, "lwr_link_0", "tcp", mode="arm", steps="default=1.0", voxel=0.05)
irm = mobimo.reach.invert(rm)
selector = mobimo.reach.StanceSelector(irm)

# a grasp the robot can reach: where its tool is with the base at (2, 1, 0.3) and the arm bent
# (a coarse map holds only a few orientations per place; finer steps hold more)
robot = mobimo.core.Model(URDF)
q = robot.neutral()
q[:3] = [2.0, 1.0, 0.3]
q[3:] = [0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0]
grasp = robot.frame_pose(q, "tcp")
stance = selector.select(grasp)
result = {"map_entries": rm.num_entries, "map_voxels": rm.num_voxels, "found": stance.found}
if stance.found:
    tip = selector.tip_in_world(stance.q, stance.x, stance.y, stance.yaw)
    result.update({
        "stance_xy_yaw": [stance.x, stance.y, stance.yaw],
        "manipulability": stance.manipulability,
        "tip_error_m": float(np.linalg.norm(tip[:3, 3] - grasp[:3, 3])),
        "query_ms": stance.query_ms,
    })
print(json.dumps(result))
