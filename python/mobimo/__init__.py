"""mobimo: motion imitation and motion generation for mobile robots.

Python bindings of the C++20 library (docs/python.md). Submodules, one per library module:

    core        Model (URDF + SRDF), Data, forward kinematics, Jacobians, CoM, chains, IK
    collision   CollisionWorld (FCL) and shapes
    scene       planning scene files
    world       household worlds and their occupancy grids
    plan        BI²RRT* and its family, the path validator, the planner benchmark
    imitation   MVNX/BVH readers, the MXTP receiver, the whole-body imitation pipeline
    motor       joint-weight learning of arm motions
    reach       reachability maps, inverse maps, stance selection
    assist      PDDL planning and validation, the goal menu
    control     mecanum kinematics (Eq. A.1), the simulated base, the waypoint tracker
    nav         grid-map base navigation: BI²RRT* in SE(2), tracking, benchmark, approach
    manip       PTRM task-space road-maps, their benchmark, the manipulation skills
    bci         EEG files, synthetic EEG of the five mental tasks, FBCSP, decoder training
                (its own extension, loaded on first use: it links libtorch)

    >>> import mobimo
    >>> m = mobimo.core.Model("models/omnirob.urdf")
    >>> m.frame_pose(m.neutral(), "tcp")   # 4x4 NumPy array

Configurations are NumPy vectors in URDF joint order (Model.variable_names), poses 4x4
homogeneous arrays, lengths in metres, angles in radians. Bad input raises ValueError or a
RuntimeError subclass (ModelError, SceneError, ...) with the library's one-line message.
"""
import sys as _sys

from . import _mobimo
from ._mobimo import (GeometryError, MapFileError, MocapError, ModelError, PddlError,
                      ProblemError, PtrmFileError, SceneError, WorldError)
from ._mobimo import (assist, collision, control, core, imitation, manip, motor, nav, plan,
                      reach, scene, world)

__all__ = ["core", "collision", "scene", "world", "plan", "imitation", "motor", "reach",
           "assist", "control", "nav", "manip", "bci", "ModelError", "GeometryError", "SceneError",
           "ProblemError", "MocapError", "MapFileError", "PddlError", "WorldError",
           "PtrmFileError", "SignalError"]
__version__ = "@MOBIMO_VERSION@"

# `import mobimo.core` and `from mobimo.plan import Planner` find the extension's submodules
for _name in ("core", "collision", "scene", "world", "plan", "imitation", "motor", "reach",
              "assist", "control", "nav", "manip"):
    _sys.modules[__name__ + "." + _name] = getattr(_mobimo, _name)
del _name


def __getattr__(name):
    """mobimo.bci and mobimo.SignalError load the BCI extension (libtorch) on first use."""
    if name in ("bci", "SignalError"):
        import importlib
        bci = importlib.import_module(".bci", __name__)
        return bci if name == "bci" else bci.SignalError
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
