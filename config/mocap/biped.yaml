# The common biped naming without a distinguishing joint (Mixamo exported without its namespace,
# MotionBuilder HumanIK characters): Hips, Head, LeftArm, LeftForeArm, LeftHand, LeftUpLeg,
# LeftLeg, LeftFoot. Tried after every other convention.
name: biped
order: 90
pelvis: Hips
head: Head
left_shoulder: LeftArm
right_shoulder: RightArm
left_hand: LeftHand
right_hand: RightHand
left_hip: LeftUpLeg
right_hip: RightUpLeg
left_foot: LeftFoot
right_foot: RightFoot
