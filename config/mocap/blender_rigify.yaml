# Blender's human metarig / Rigify deform bones: DEF-spine (the hips) .. DEF-spine.006 (the head),
# DEF-shoulder.L (the clavicle), DEF-upper_arm.L, DEF-forearm.L, DEF-hand.L, DEF-thigh.L, DEF-shin.L,
# DEF-foot.L, DEF-toe.L (a rig exported with only its deform bones shares the 'DEF-' prefix).
name: blender_rigify
order: 20
require: spine.001 shin.L shin.R
pelvis: spine
head: spine.006
left_shoulder: upper_arm.L
right_shoulder: upper_arm.R
left_hand: hand.L
right_hand: hand.R
left_hip: thigh.L
right_hip: thigh.R
left_foot: foot.L
right_foot: foot.R
