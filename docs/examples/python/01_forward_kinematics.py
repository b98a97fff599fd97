#!/usr/bin/env python3
"""Forward kinematics, a Jacobian and 6-D IK on the omniRob from Python.

    PYTHONPATH=build/python python3 docs/examples/python/01_forward_kinematics.py
"""
import json
import pathlib

import numpy as np

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]

m = mobimo.core.Model(str(ROOT / "models" / "omnirob.urdf"))
q = m.neutral()                      # a NumPy vector in URDF joint order (m.variable_names)
q[3:] += 0.4                         # the arm bent (straight up it is singular)
tcp = m.frame_pose(q, "tcp")         # 4x4 homogeneous pose in the world
jacobian = m.frame_jacobian(q, "tcp")  # 6 x nq, linear rows first, world axes

# 6-D IK on the arm chain: reach the pose 10 cm lower, keep the orientation
chain = mobimo.core.Chain(m, "lwr_link_0", "tcp")
target = np.linalg.inv(m.frame_pose(q, "lwr_link_0")) @ tcp
target[2, 3] -= 0.10
q_arm, result = chain.solve_exact(mobimo.core.IkTask.pose(target), chain.gather(q))
reached = m.frame_pose(chain.scatter(q_arm, q), "tcp")

print(json.dumps({
    "robot": m.name, "nq": m.nq,
    "tcp_xyz": tcp[:3, 3].round(6).tolist(),
    "jacobian_shape": list(jacobian.shape),
    "manipulability": mobimo.core.manipulability(chain.jacobian(chain.gather(q))),
    "ik_converged": result.converged,
    "ik_position_error_m": result.position_error_m,
    "tcp_moved_down_m": round(float(tcp[2, 3] - reached[2, 3]), 9),
}))
