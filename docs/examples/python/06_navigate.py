#!/usr/bin/env python3
"""Plan a base path across the apartment with BI²RRT* in SE(2) and track it on the simulated
mecanum base (seed Section 6.4.1), as

    mobimo world map worlds/apartment.yaml --resolution 0.05 --out map.yaml
    mobimo nav run --map map.yaml --world worlds/apartment.yaml --from 5.5,12.6,0 --to 12,6,1.57

The footprint (base and arm in travel pose) is checked against the grid by the independent
validator; the wheel speeds of the run follow Eq. A.1 (mobimo.control.wheel_speeds).

    PYTHONPATH=build/python python3 docs/examples/python/06_navigate.py
"""
import json
import pathlib
import tempfile

import numpy as np

import mobimo

ROOT = pathlib.Path(__file__).resolve().parents[3]
WORLD = str(ROOT / "worlds" / "apartment.yaml")

with tempfile.TemporaryDirectory() as folder:
    grid = mobimo.world.occupancy_grid(mobimo.world.load(WORLD), 0.05)
    map_file = str(pathlib.Path(folder) / "apartment.yaml")
    mobimo.world.save_occupancy_grid(grid, map_file)
    session = mobimo.nav.Session(map_file, world=WORLD)

start, goal = np.array([5.5, 12.6, 0.0]), np.array([12.0, 6.0, 1.57])
query = session.run(start, goal, seed=1)          # plan, validate, track (releases the GIL)
check = mobimo.nav.validate_path(session.grid, session.footprint, query.path)
wheels = mobimo.control.wheel_speeds(mobimo.control.MecanumParams(), [0.5, 0.0, 0.0])

print(json.dumps({
    "solved": query.solved, "arrived": query.track.arrived, "waypoints": len(query.path),
    "path_length_m": query.path_length_m, "straight_line_m": float(np.linalg.norm(goal[:2] - start[:2])),
    "path_valid": check.valid, "final_error_m": query.track.final_error_m,
    "duration_s": query.track.duration_s, "wheel_speeds_at_half_a_metre_per_second": wheels.tolist(),
}))
