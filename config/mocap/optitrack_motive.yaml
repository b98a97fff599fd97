# OptiTrack Motive skeletons: Hip, Ab, Chest, Neck, Head, LShoulder (the clavicle), LUArm,
# LFArm, LHand, LThigh, LShin, LFoot, LToe (often behind the asset's name: 'Skeleton_Hip',
# 'Skeleton:Hip'; a prefix shared by every joint is stripped before matching).
# Not confirmed from an example file (none in the search corpora): from memory of the Motive
# skeleton markerset documentation; a Motive file whose names differ falls back to the structure.
name: optitrack_motive
order: 20
require: Ab Chest
pelvis: Hip
head: Head
left_shoulder: LUArm
right_shoulder: RUArm
left_hand: LHand
right_hand: RHand
left_hip: LThigh
right_hip: RThigh
left_foot: LFoot
right_foot: RFoot
