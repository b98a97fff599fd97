# BVH joint names of the CMU motion-capture database skeleton (cgspeed/bvh11 conversions:
# Hips, LHipJoint, LeftHip, ..., lowerback, Chest, ..., LeftCollar, LeftShoulder, ...).
# Keys are mobimo body parts; shoulder/hip are the joints, hand/foot the wrist/ankle.
# Used automatically when every joint named here exists in a BVH file.
name: cmu
order: 0
require: LHipJoint RHipJoint lowerback
pelvis: Hips
head: Head
left_shoulder: LeftShoulder
right_shoulder: RightShoulder
left_hand: LeftWrist
right_hand: RightWrist
left_hip: LeftHip
right_hip: RightHip
left_foot: LeftAnkle
right_foot: RightAnkle
