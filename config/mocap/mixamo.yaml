# Adobe Mixamo rigs: every joint carries the namespace 'mixamorig:' (or 'mixamorig1:', ...):
# mixamorig:Hips, mixamorig:Spine..Spine2, mixamorig:Neck, mixamorig:Head, mixamorig:LeftShoulder
# (the clavicle), mixamorig:LeftArm, mixamorig:LeftForeArm, mixamorig:LeftHand, mixamorig:LeftUpLeg,
# mixamorig:LeftLeg, mixamorig:LeftFoot, mixamorig:LeftToeBase. Names below are behind the prefix.
name: mixamo
order: 5
namespace: mixamorig
require: Spine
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
