#!/usr/bin/env python3
"""Writes one small BVH file per skeleton naming convention (tests/imitation/test_conventions.cpp).

Every file is the same synthetic performer and motion, only the joint names (and joints of zero
length that a convention has, e.g. CMU's LHipJoint) differ, so the imitation of every file must
be the same: 1.75 m tall, centimetres, Y up, facing +Z, 30 Hz, 90 frames. Rest pose = T-pose.
Motion: the arms lower from the T-pose (frames 0-29), the elbows bend and the knees bend by 15
degrees with the hips dropping accordingly (30-59), the arms rise again while the pelvis shifts
3 cm to the left and back (60-89). `structure.bvh` has meaningless names (the structural fallback)
and `structure_facing_back.bvh` the same performer turned to face -Z.

Run: python3 make_conventions.py  (writes next to this script)
"""
import math
import os

# role, parent role, offset [cm] (BVH axes: +X the performer's left, +Y up, +Z forward)
TEMPLATE = [
    ("hips", None, (0, 95, 0)),
    ("l_hipjoint", "hips", (0, 0, 0)),
    ("l_hip", "l_hipjoint", (9, -5, 0)),
    ("l_knee", "l_hip", (0, -42, 0)),
    ("l_ankle", "l_knee", (0, -41, 0)),
    ("l_toe", "l_ankle", (0, -5, 12)),
    ("r_hipjoint", "hips", (0, 0, 0)),
    ("r_hip", "r_hipjoint", (-9, -5, 0)),
    ("r_knee", "r_hip", (0, -42, 0)),
    ("r_ankle", "r_knee", (0, -41, 0)),
    ("r_toe", "r_ankle", (0, -5, 12)),
    ("spine1", "hips", (0, 10, 0)),
    ("spine2", "spine1", (0, 15, 0)),
    ("chest", "spine2", (0, 15, 0)),
    ("neck", "chest", (0, 12, 0)),
    ("head", "neck", (0, 10, 0)),
    ("l_clavicle", "chest", (3, 8, 0)),
    ("l_shoulder", "l_clavicle", (14, 0, 0)),
    ("l_elbow", "l_shoulder", (28, 0, 0)),
    ("l_wrist", "l_elbow", (25, 0, 0)),
    ("l_index", "l_wrist", (8, 0, 1.5)),
    ("l_thumb", "l_wrist", (3, 0, 4)),
    ("r_clavicle", "chest", (-3, 8, 0)),
    ("r_shoulder", "r_clavicle", (-14, 0, 0)),
    ("r_elbow", "r_shoulder", (-28, 0, 0)),
    ("r_wrist", "r_elbow", (-25, 0, 0)),
    ("r_index", "r_wrist", (-8, 0, 1.5)),
    ("r_thumb", "r_wrist", (-3, 0, 4)),
]
END_SITES = {"head": (0, 18, 0), "l_toe": (0, 0, 4), "r_toe": (0, 0, 4), "l_index": (4, 0, 0),
             "r_index": (-4, 0, 0), "l_thumb": (3, 0, 0), "r_thumb": (-3, 0, 0),
             "l_wrist": (8, 0, 0), "r_wrist": (-8, 0, 0)}
# A convention may leave out the zero-length hip joints and the fingers (they change no body point).


def sided(left, right, **common):
    names = dict(common)
    for role, name in left.items():
        names["l_" + role] = name
    for role, name in right.items():
        names["r_" + role] = name
    return names


def lr(pattern_left, pattern_right, roles):
    """roles: role -> base name; the patterns put the side into it ('Left{}', '{}_l', ...)."""
    return ({r: pattern_left.format(n) for r, n in roles.items()},
            {r: pattern_right.format(n) for r, n in roles.items()})


def convention(common, left_pattern, right_pattern, roles):
    left, right = lr(left_pattern, right_pattern, roles)
    return sided(left, right, **common)


GAME = dict(hip="UpLeg", knee="Leg", ankle="Foot", clavicle="Shoulder", shoulder="Arm",
            elbow="ForeArm", wrist="Hand")
CONVENTIONS = {
    "cmu": convention(dict(hips="Hips", l_hipjoint="LHipJoint", r_hipjoint="RHipJoint",
                           spine1="lowerback", spine2="Chest", chest="Chest2",
                           neck="Neck", head="Head"), "Left{}", "Right{}",
                      dict(hip="Hip", knee="Knee", ankle="Ankle", toe="Toe", clavicle="Collar",
                           shoulder="Shoulder", elbow="Elbow", wrist="Wrist")),
    "cmu_motionbuilder": convention(dict(hips="Hips", l_hipjoint="LHipJoint",
                                         r_hipjoint="RHipJoint", spine1="LowerBack", spine2="Spine",
                                         chest="Spine1", neck="Neck", head="Head"), "Left{}",
                                    "Right{}", dict(GAME, toe="ToeBase", index="HandIndex1",
                                                    thumb="HandThumb1")),
    "mixamo": {role: "mixamorig:" + name for role, name in convention(
        dict(hips="Hips", spine1="Spine", spine2="Spine1", chest="Spine2", neck="Neck",
             head="Head"), "Left{}", "Right{}",
        dict(GAME, toe="ToeBase", index="HandIndex1", thumb="HandThumb1")).items()},
    "mvn_bvh": convention(dict(hips="Hips", spine1="Chest", spine2="Chest2", chest="Chest3",
                               neck="Neck", head="Head"), "Left{}", "Right{}",
                          dict(hip="Hip", knee="Knee", ankle="Ankle", toe="Toe",
                               clavicle="Collar", shoulder="Shoulder", elbow="Elbow",
                               wrist="Wrist")),
    "xsens_mvn": convention(dict(hips="Pelvis", spine1="L5", spine2="L3", chest="T8",
                                 neck="Neck", head="Head"), "Left{}", "Right{}",
                            dict(hip="UpperLeg", knee="LowerLeg", ankle="Foot", toe="Toe",
                                 clavicle="Shoulder", shoulder="UpperArm", elbow="ForeArm",
                                 wrist="Hand")),
    "optitrack_motive": {role: "Skeleton_" + name for role, name in convention(
        dict(hips="Hip", spine1="Ab", spine2="Spine", chest="Chest", neck="Neck",
             head="Head"), "L{}", "R{}",
        dict(hip="Thigh", knee="Shin", ankle="Foot", toe="Toe", clavicle="Shoulder",
             shoulder="UArm", elbow="FArm", wrist="Hand")).items()},
    "rokoko": convention(dict(hips="Hips", spine1="Spine1", spine2="Spine2", chest="Spine3",
                              neck="Neck", head="Head"), "Left{}", "Right{}",
                         dict(hip="Thigh", knee="Shin", ankle="Foot", toe="Toe",
                              clavicle="Shoulder", shoulder="Arm", elbow="ForeArm",
                              wrist="Hand")),
    "lafan1": convention(dict(hips="Hips", spine1="Spine", spine2="Spine1", chest="Spine2",
                              neck="Neck", head="Head"), "Left{}", "Right{}",
                         dict(GAME, toe="Toe")),
    "game_engine": convention(dict(hips="pelvis", spine1="spine_01", spine2="spine_02",
                                   chest="spine_03", neck="neck_01", head="head"), "{}_l",
                              "{}_r", dict(hip="thigh", knee="calf", ankle="foot", toe="ball",
                                           clavicle="clavicle", shoulder="upperarm",
                                           elbow="lowerarm", wrist="hand", index="index_01",
                                           thumb="thumb_01")),
    "makehuman": convention(dict(hips="root", spine1="spine05", spine2="spine04",
                                 chest="spine03", neck="neck01", head="head"), "{}.L", "{}.R",
                            dict(hip="upperleg01", knee="lowerleg01", ankle="foot",
                                 toe="toe1-1", clavicle="clavicle", shoulder="upperarm01",
                                 elbow="lowerarm01", wrist="wrist")),
    "blender_rigify": {role: "DEF-" + name for role, name in convention(
        dict(hips="spine", spine1="spine.001", spine2="spine.002", chest="spine.003",
             neck="spine.004", head="spine.006"), "{}.L", "{}.R",
        dict(hip="thigh", knee="shin", ankle="foot", toe="toe", clavicle="shoulder",
             shoulder="upper_arm", elbow="forearm", wrist="hand")).items()},
    "biped": convention(dict(hips="Hips", spine1="Spine", spine2="Spine1", chest="Chest",
                             neck="Neck", head="Head"), "Left{}", "Right{}",
                       dict(GAME, toe="ToeBase")),
}
CONVENTIONS["structure"] = {role: "seg%02d" % i for i, (role, _, _) in enumerate(TEMPLATE)}


def smooth(x):
    x = min(1.0, max(0.0, x))
    return 0.5 - 0.5 * math.cos(math.pi * x)


def pose(k):
    """Channel values per role for frame k: (root position, {role: (z, x, y) degrees})."""
    lower = smooth(k / 29.0) * 60.0 - smooth((k - 60) / 29.0) * 30.0
    bend = math.sin(math.pi * min(1.0, max(0.0, (k - 30) / 29.0)))
    elbow, knee = 50.0 * bend, 15.0 * bend
    shift = 3.0 * math.sin(math.pi * min(1.0, max(0.0, (k - 60) / 29.0)))
    drop = 83.0 * (1.0 - math.cos(math.radians(knee)))
    rot = {"l_shoulder": (-lower, 0, 0), "r_shoulder": (lower, 0, 0),
           "l_elbow": (0, 0, -elbow), "r_elbow": (0, 0, elbow),
           "l_hip": (0, -knee, 0), "r_hip": (0, -knee, 0),
           "l_knee": (0, 2 * knee, 0), "r_knee": (0, 2 * knee, 0),
           "l_ankle": (0, -knee, 0), "r_ankle": (0, -knee, 0)}
    return (shift, 95.0 - drop, 0.0), rot


def write(path, names, facing_back=False, motion=None, frames=90):
    """motion(k) -> (root position, {role: (z, x, y) degrees}); default: pose() above."""
    motion = motion or pose
    roles = [r for r, _, _ in TEMPLATE if r in names]
    parent = {r: p for r, p, _ in TEMPLATE}
    offset = {r: o for r, _, o in TEMPLATE}

    def kept_parent(role):
        p = parent[role]
        while p is not None and p not in names:
            p = parent[p]
        return p

    children = {r: [c for c in roles if kept_parent(c) == r] for r in roles}
    flip = (lambda v: (-v[0], v[1], -v[2])) if facing_back else (lambda v: v)
    lines = ["HIERARCHY"]

    def emit(role, depth):
        pad = "  " * depth
        lines.append(pad + ("ROOT " if depth == 0 else "JOINT ") + names[role])
        lines.append(pad + "{")
        lines.append(pad + "  OFFSET %g %g %g" % flip(offset[role]))
        lines.append(pad + "  CHANNELS " + ("6 Xposition Yposition Zposition " if depth == 0
                                             else "3 ") + "Zrotation Xrotation Yrotation")
        for c in children[role]:
            emit(c, depth + 1)
        if not children[role]:
            lines.append(pad + "  End Site")
            lines.append(pad + "  {")
            lines.append(pad + "    OFFSET %g %g %g" % flip(END_SITES.get(role, (0, 0, 0))))
            lines.append(pad + "  }")
        lines.append(pad + "}")

    emit("hips", 0)
    lines += ["MOTION", "Frames: %d" % frames, "Frame Time: 0.0333333"]
    for k in range(frames):
        position, rot = motion(k)
        values = list(flip(position))
        for role in roles:
            z, x, y = rot.get(role, (0, 0, 0))
            if facing_back:  # the same motion mirrored about the vertical axis by 180 deg
                z, x = -z, -x
            values += [z, x, y]
        lines.append(" ".join("%g" % round(v, 3) for v in values))
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    for name, names in CONVENTIONS.items():
        write(os.path.join(here, name + ".bvh"), names)
    write(os.path.join(here, "structure_facing_back.bvh"), CONVENTIONS["structure"], True)


if __name__ == "__main__":
    main()
