# Rokoko Studio: Hips, Spine1..Spine4, Neck, Head, LeftShoulder (the clavicle), LeftArm,
# LeftForeArm, LeftHand, LeftThigh, LeftShin, LeftFoot, LeftToe.
name: rokoko
order: 20
require: LeftShin RightShin
pelvis: Hips
head: Head
left_shoulder: LeftArm
right_shoulder: RightArm
left_hand: LeftHand
right_hand: RightHand
left_hip: LeftThigh
right_hip: RightThigh
left_foot: LeftFoot
right_foot: RightFoot
