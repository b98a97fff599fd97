# Real-time imitation config for models/nao.urdf (NAO H25 V4), read by `mobimo imitate`.
# Chains start at the trunk (torso); shoulders/hips are the origins of the first links of the
# arms/legs. LHand/RHand are gripper joints on the way to the gripper frames: locked. The hip
# yaw-pitch joint is one motor shared by both legs (RHipYawPitch mimics LHipYawPitch): locked
# at zero on both legs so that the two leg chains have independent variables.
robot: nao
soles: [l_sole, r_sole]

left_arm:
  root: torso
  tip: l_gripper
  locked: [LHand]
  base: LShoulder
  end: l_wrist
right_arm:
  root: torso
  tip: r_gripper
  locked: [RHand]
  base: RShoulder
  end: r_wrist
left_leg:
  root: torso
  tip: l_sole
  locked: [LHipYawPitch]
  base: LPelvis
  end: l_ankle
right_leg:
  root: torso
  tip: r_sole
  locked: [RHipYawPitch]
  base: RPelvis
  end: r_ankle

# Robot T-pose (seed Fig. 2.3): arms sideways (just inside the shoulder-roll limits), elbows
# straight, knees slightly bent so that the legs can both extend and flex. [rad]
reference:
  LShoulderRoll: 1.25
  RShoulderRoll: -1.25
  LElbowRoll: -0.05
  RElbowRoll: 0.05
  LHipPitch: -0.35
  LKneePitch: 0.7
  LAnklePitch: -0.35
  RHipPitch: -0.35
  RKneePitch: 0.7
  RAnklePitch: -0.35

# Safe double-support stance (start pose, and where a stalled live stream blends to). [rad]
stance:
  LShoulderPitch: 1.4
  RShoulderPitch: 1.4
  LShoulderRoll: 0.2
  RShoulderRoll: -0.2
  LElbowRoll: -0.4
  RElbowRoll: 0.4
  LHipPitch: -0.35
  LKneePitch: 0.7
  LAnklePitch: -0.35
  RHipPitch: -0.35
  RKneePitch: 0.7
  RAnklePitch: -0.35
