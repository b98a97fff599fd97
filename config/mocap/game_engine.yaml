# MakeHuman's 'Game engine' skeleton and the Unreal mannequin it follows: root, pelvis,
# spine_01..spine_03, neck_01, head, clavicle_l, upperarm_l, lowerarm_l, hand_l, thigh_l, calf_l,
# foot_l, ball_l.
name: game_engine
order: 20
require: spine_01 calf_l calf_r
pelvis: pelvis
head: head
left_shoulder: upperarm_l
right_shoulder: upperarm_r
left_hand: hand_l
right_hand: hand_r
left_hip: thigh_l
right_hip: thigh_r
left_foot: foot_l
right_foot: foot_r
