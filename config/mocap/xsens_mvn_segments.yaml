# Xsens MVN BVH with the MVN segment names (as in MVNX): Pelvis, L5, L3, T12, T8, Neck, Head,
# LeftShoulder (the clavicle), LeftUpperArm, LeftForeArm, LeftHand, LeftUpperLeg, LeftLowerLeg,
# LeftFoot, LeftToe. (MVN's classic BVH export, Chest..Chest4 / LeftCollar, is mvn_bvh.yaml.)
name: xsens_mvn
order: 20
require: L5 T8
pelvis: Pelvis
head: Head
left_shoulder: LeftUpperArm
right_shoulder: RightUpperArm
left_hand: LeftHand
right_hand: RightHand
left_hip: LeftUpperLeg
right_hip: RightUpperLeg
left_foot: LeftFoot
right_foot: RightFoot
