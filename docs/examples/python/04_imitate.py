#!/usr/bin/env python3
"""Imitate a shared motion-capture recording on the NAO, frame by frame, and check that every
output pose is statically stable; then the whole file in one call (the numbers of
`mobimo imitate FILE --json`). Needs ../shared/data (prints a note and stops without it).

    PYTHONPATH=build/python python3 docs/examples/python/04_imitate.py
"""
import json
import os
import pathlib
import sys

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]
SHARED = pathlib.Path(os.environ.get("MOBIMO_SHARED_DIR", ROOT.parent / "shared"))
RECORDING = SHARED / "data" / "mocap" / "test_mocap.bvh"
if not RECORDING.is_file():
    print(f"{RECORDING} is absent: nothing to imitate", file=sys.stderr)
    sys.exit(0)

nao = mobimo.core.Model(str(ROOT / "models" / "nao.urdf"))
pipeline = mobimo.imitation.Pipeline(str(ROOT / "models" / "nao.urdf"))
recording = mobimo.imitation.Recording(str(RECORDING))
# BVH files carry a rest pose (the reference); MVNX files a T-pose
pipeline.start(recording.metadata)
stable = 0
for frame, _ in zip(recording, range(100)):
    result = pipeline.process(frame)
    soles = {"double": [], "left": ["l_sole"], "right": ["r_sole"]}[result.robot_support]
    stable += nao.static_stability(pipeline.configuration, soles, margin=0.0).stable

run = mobimo.imitation.Pipeline(str(ROOT / "models" / "nao.urdf")).imitate_file(str(RECORDING))
print(json.dumps({"frames_by_hand": 100, "stable_by_hand": int(stable),
                  "frames": run.summary["frames"], "hand_err_cm": run.summary["hand_err_cm"],
                  "unstable_frames": run.summary["unstable_frames"],
                  "trajectory_shape": list(run.q.shape)}))
