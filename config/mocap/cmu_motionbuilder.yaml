# BVH joint names of the CMU database in its MotionBuilder-friendly conversions (cgspeed:
# Hips, LHipJoint, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase, LowerBack, Spine, Spine1, Neck,
# Neck1, Head, LeftShoulder (the clavicle), LeftArm, LeftForeArm, LeftHand, ...).
# Keys are mobimo body parts; shoulder/hip are the joints, hand/foot the wrist/ankle.
name: cmu_motionbuilder
order: 10
require: LHipJoint RHipJoint LowerBack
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
