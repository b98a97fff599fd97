"""Shared fixtures: repository paths, the CLI (for results the bindings must equal), the shared
recordings (tests skip when ../shared/data is absent), and an independent URDF forward
kinematics written here in NumPy (the truth the bindings' FK is checked against)."""
import json
import os
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

SOURCE = pathlib.Path(os.environ.get("MOBIMO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED = pathlib.Path(os.environ.get("MOBIMO_SHARED_DIR", SOURCE.parent / "shared"))
CLI = os.environ.get("MOBIMO_CLI", str(SOURCE / "build" / "bin" / "mobimo"))
OMNIROB = str(SOURCE / "models" / "omnirob.urdf")
NAO = str(SOURCE / "models" / "nao.urdf")


def shared_file(relative):
    """A file of ../shared/data, or skip the test when it is absent."""
    path = SHARED / "data" / relative
    if not path.is_file():
        pytest.skip(f"shared data absent: {relative}")
    return str(path)


def cli_json(*args):
    """Run `mobimo ARGS --json` and return its one JSON object (stdout must be exactly that)."""
    if not os.path.exists(CLI):
        pytest.fail(f"the CLI {CLI} is not built")
    done = subprocess.run([CLI, *args, "--json"], capture_output=True, text=True, cwd=SOURCE,
                          timeout=600)
    assert done.returncode in (0, 1), done.stderr
    return json.loads(done.stdout)


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class UrdfKinematics:
    """Forward kinematics straight from the URDF text: joint origins (xyz, rpy), axes, mimic
    joints; 4x4 world poses of links. Independent of mobimo's model (no folding, no z-aligned
    axes)."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}
        self.parent_joint = {}
        for j in root.findall("joint"):
            origin = j.find("origin")
            xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            axis = j.find("axis")
            mimic = j.find("mimic")
            self.joints[j.get("name")] = {
                "type": j.get("type"), "parent": j.find("parent").get("link"),
                "child": j.find("child").get("link"), "xyz": xyz, "R": _rpy(*rpy),
                "axis": np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()]),
                "mimic": None if mimic is None else (mimic.get("joint"), float(mimic.get("multiplier", 1)), float(mimic.get("offset", 0))),
            }
            self.parent_joint[j.find("child").get("link")] = j.get("name")

    def link_pose(self, link, values):
        """World pose of `link` with joint values {joint name: value}."""
        chain = []
        while link in self.parent_joint:
            name = self.parent_joint[link]
            chain.append(name)
            link = self.joints[name]["parent"]
        pose = np.eye(4)
        for name in reversed(chain):
            j = self.joints[name]
            step = np.eye(4)
            step[:3, :3], step[:3, 3] = j["R"], j["xyz"]
            motion = np.eye(4)
            if j["type"] in ("revolute", "continuous", "prismatic"):
                if j["mimic"]:
                    master, multiplier, offset = j["mimic"]
                    value = multiplier * values.get(master, 0.0) + offset
                else:
                    value = values.get(name, 0.0)
                if j["type"] == "prismatic":
                    motion[:3, 3] = j["axis"] / np.linalg.norm(j["axis"]) * value
                else:
                    motion[:3, :3] = _axis_angle(j["axis"], value)
            pose = pose @ step @ motion
        return pose


@pytest.fixture(scope="session")
def omnirob():
    import mobimo
    return mobimo.core.Model(OMNIROB)


@pytest.fixture(scope="session")
def nao():
    import mobimo
    return mobimo.core.Model(NAO)


def random_configuration(model, rng):
    """Uniform in the joint limits (continuous joints in [-pi, pi])."""
    lo = np.where(np.isfinite(model.lower_limits), model.lower_limits, -np.pi)
    hi = np.where(np.isfinite(model.upper_limits), model.upper_limits, np.pi)
    return lo + rng.random(model.nq) * (hi - lo)
