# BVH joint names of Xsens MVN's BVH export (Hips, Chest..Chest4, Neck, Head, RightCollar,
# RightShoulder, RightElbow, RightWrist, RightHip, RightKnee, RightAnkle, RightToe, ...).
# Keys are mobimo body parts; shoulder/hip are the joints, hand/foot the wrist/ankle.
# Used automatically when every joint named here exists in a BVH file.
name: mvn_bvh
order: 1
require: Chest Chest2 Chest3 RightCollar LeftCollar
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
