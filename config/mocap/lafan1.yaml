# Ubisoft La Forge LAFAN1: Hips, LeftUpLeg, LeftLeg, LeftFoot, LeftToe, Spine, Spine1, Spine2,
# Neck, Head, LeftShoulder (the clavicle), LeftArm, LeftForeArm, LeftHand (no fingers).
name: lafan1
order: 20
require: Spine2 LeftToe RightToe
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
