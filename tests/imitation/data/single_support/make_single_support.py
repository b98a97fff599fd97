#!/usr/bin/env python3
"""Writes the single-support test recordings (tests/imitation/test_single_support.cpp).

The performer, naming (CMU) and BVH layout are those of ../bvh_conventions/make_conventions.py
(1.75 m, centimetres, Y up, facing +Z, 30 Hz, rest pose = T-pose); only the motion differs. The
motions follow the seed's single-support experiments (Section 2.6: standing on one leg with the
arms out, raising a leg to the side or back):

- one_leg_balance.bvh (240 frames, 8 s): the arms lower to 30 degrees below the horizontal, the
  pelvis shifts 9 cm over the left foot (hip and ankle roll, soles flat), the right foot is lifted
  behind (hip flexed 20, knee 70 degrees: 17 cm up), held for 3 s while the arms swing between
  the horizontal and 60 degrees down, put down, the pelvis back to the centre.
- side_kick.bvh (300 frames, 10 s): the same weight shift; the straight right leg is raised to
  the side twice (hip roll 25 degrees in 0.4 s, held 0.3 s, back in 0.4 s), then to the back
  (hip extension 25 degrees, knee 10), put down, back to the centre.

Two recordings that are not reported with the single-support figures, each in its own folder
(so that `mobimo bench imitation --data single_support` does not pick them up):

- ../swing_speed_tuning/front_kick.bvh (300 frames, 10 s): the tuning recording of the swing
  foot's speed (StabilizationParams::swing_foot_speed, docs/imitation.md): the same weight
  shift; the right foot lifted (knee 40 degrees) and kept up for 5.5 s while the leg kicks to
  the front (hip flexion 40, knee 10 degrees), to the side (hip roll 25) and to the back (hip
  extension 25, knee 20), each in 0.3 s, held 0.33 s, back in 0.3 s; put down.
- ../gaze/head_turns.bvh (300 frames, 10 s): standing on both feet, arms lowered 60 degrees;
  the head turns 60 degrees left, 60 degrees right, looks 40 degrees down (beyond the NAO's
  29.5) and 30 degrees up; the chest turns 25 degrees left with the head fixed on it; the head
  snaps 80 degrees left in two frames (faster than the NAO's HeadYaw can) and back.

The feet stay flat (the ankle undoes the hip's roll and pitch) and the stance foot stays where
it is: the pelvis moves, the stance leg rolls under it.

Run: python3 make_single_support.py  (writes next to this script)
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                "bvh_conventions"))
sys.dont_write_bytecode = True  # no __pycache__ beside the test data
import make_conventions as mc  # noqa: E402

LEG = 83.0  # hip to ankle [cm] in the template (42 + 41)
SHIFT = 9.0  # pelvis over the left ankle [cm]


def ramp(k, start, length):
    """0 before start, 1 after start + length, smooth in between."""
    return mc.smooth((k - start) / float(length))


def stance(shift, arm_lower):
    """Root position and rotations for a pelvis shifted `shift` cm to the left, soles flat."""
    roll = -math.degrees(math.asin(shift / LEG))
    drop = LEG * (1.0 - math.cos(math.radians(roll)))
    rot = {"l_shoulder": (-arm_lower, 0, 0), "r_shoulder": (arm_lower, 0, 0),
           "l_elbow": (0, 0, -10), "r_elbow": (0, 0, 10),
           "l_hip": (roll, 0, 0), "r_hip": (roll, 0, 0),
           "l_ankle": (-roll, 0, 0), "r_ankle": (-roll, 0, 0)}
    return [shift, 95.0 - drop, 0.0], rot


def level_ankle(roll, pitch):
    """ZXY angles (degrees) of R = (Rz(roll) Rx(pitch))^-1 = Rx(-pitch) Rz(-roll)."""
    r, p = math.radians(roll), math.radians(pitch)
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    # Rx(-p) Rz(-r) = [[cr, sr, 0], [-cp sr, cp cr, sp], [sp sr, -sp cr, cp]]; for Rz Rx Ry:
    # m21 = sin x, m20 = -cos x sin y, m22 = cos x cos y, m01 = -sin z cos x, m11 = cos z cos x
    m01, m11, m20, m21, m22 = sr, cp * cr, sp * sr, -sp * cr, cp
    x = math.asin(max(-1.0, min(1.0, m21)))
    return (math.degrees(math.atan2(-m01, m11)), math.degrees(x),
            math.degrees(math.atan2(-m20, m22)))


def lift_right(rot, hip_roll, hip_pitch, knee):
    """The right leg swung (degrees added to the stance's roll); the sole kept level."""
    z, _, _ = rot["r_hip"]
    rot["r_hip"] = (z + hip_roll, hip_pitch, 0)
    rot["r_knee"] = (0, knee, 0)
    rot["r_ankle"] = level_ankle(z + hip_roll, hip_pitch + knee)


def one_leg_balance(k):
    shift = SHIFT * (ramp(k, 30, 29) - ramp(k, 180, 29))
    hold = min(1.0, max(0.0, (k - 75) / 89.0))
    swing = 30.0 * math.sin(2.0 * math.pi * 2.0 * hold) if 75 <= k < 165 else 0.0
    position, rot = stance(shift, 30.0 * ramp(k, 0, 29) + swing)
    up = ramp(k, 60, 14) - ramp(k, 165, 14)
    lift_right(rot, 0.0, -20.0 * up, 70.0 * up)
    return position, rot


def side_kick(k):
    shift = SHIFT * (ramp(k, 30, 29) - ramp(k, 240, 29))
    position, rot = stance(shift, 45.0 * ramp(k, 0, 29))
    side = sum(ramp(k, s, 12) - ramp(k, s + 21, 12) for s in (70, 115))
    back = ramp(k, 160, 15) - ramp(k, 205, 15)
    lift_right(rot, -25.0 * side, 25.0 * back, 10.0 * back)
    return position, rot


def front_kick(k):
    shift = SHIFT * (ramp(k, 30, 29) - ramp(k, 250, 29))
    position, rot = stance(shift, 45.0 * ramp(k, 0, 29))
    lifted = ramp(k, 60, 14) - ramp(k, 230, 14)
    front = ramp(k, 90, 9) - ramp(k, 110, 9)
    side = ramp(k, 140, 9) - ramp(k, 160, 9)
    back = ramp(k, 190, 9) - ramp(k, 210, 9)
    lift_right(rot, -25.0 * side, -15.0 * lifted - 25.0 * front + 40.0 * back,
               40.0 * lifted - 30.0 * front - 20.0 * back)
    return position, rot


def head_turns(k):
    position, rot = stance(0.0, 60.0 * ramp(k, 0, 29))
    yaw = 60.0 * (ramp(k, 30, 29) - 2.0 * ramp(k, 75, 44) + ramp(k, 120, 29))
    yaw += 80.0 * (ramp(k, 265, 2) - ramp(k, 280, 14))
    pitch = 40.0 * ramp(k, 150, 24) - 70.0 * ramp(k, 185, 29) + 30.0 * ramp(k, 215, 14)
    rot["head"] = (0.0, pitch, yaw)
    rot["spine2"] = (0.0, 0.0, 25.0 * (ramp(k, 230, 19) - ramp(k, 250, 9)))
    return position, rot


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    names = mc.CONVENTIONS["cmu"]
    for folder, name, motion in (("swing_speed_tuning", "front_kick", front_kick),
                                 ("gaze", "head_turns", head_turns)):
        os.makedirs(os.path.join(here, "..", folder), exist_ok=True)
        mc.write(os.path.join(here, "..", folder, name + ".bvh"), names, motion=motion,
                 frames=300)
    mc.write(os.path.join(here, "one_leg_balance.bvh"), names, motion=one_leg_balance,
             frames=240)
    mc.write(os.path.join(here, "side_kick.bvh"), names, motion=side_kick, frames=300)


if __name__ == "__main__":
    main()
