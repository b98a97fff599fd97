# MakeHuman's default skeleton: root, spine05..spine01, neck01..neck03, head, clavicle.L,
# shoulder01.L, upperarm01.L, upperarm02.L, lowerarm01.L, lowerarm02.L, wrist.L, pelvis.L,
# upperleg01.L, upperleg02.L, lowerleg01.L, lowerleg02.L, foot.L, toe1-1.L, ...
name: makehuman
order: 20
require: spine05 lowerleg01.L lowerleg01.R
pelvis: root
head: head
left_shoulder: upperarm01.L
right_shoulder: upperarm01.R
left_hand: wrist.L
right_hand: wrist.R
left_hip: upperleg01.L
right_hip: upperleg01.R
left_foot: foot.L
right_foot: foot.R
