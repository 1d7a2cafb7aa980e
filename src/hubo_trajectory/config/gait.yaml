# The six-pose gait of the "walk" motion (report section D, Fig. 6 and section E, Figs. 10-15).
# Read by hubo_trajectory.gait; the node's walk.* parameters override the four numbers below.
#
# The report shows the six poses only as a figure (not in the text), so they are designed here:
# a slow, human-like sagittal gait seen from the fixed hip (report section E, assumption 1: the
# base frame does not move), i.e. treadmill walking. A foot is on the ground at every instant:
# poses 1, 2, 4, 5 have one support foot (its sole on the ground) and one swing foot (above
# it); poses 3 and 6 are double support (the swing foot has landed, swing_z 0), and the next
# transition lifts the other foot. So support passes from foot to foot in a double-support
# phase (about 65 ms with both soles within 0.5 mm of the ground, around poses 3 and 6).
#
# Each pose gives the foot tips (frame 7, the sole) in base_link (x forward of the hip centre):
#   support foot:  x = support_x * step_length,  z = ground
#   swing foot:    x = swing_x * step_length,    z = ground + swing_z * step_height
# with ground = (z of the sole with straight legs, q = 0) + crouch, so the support knee stays
# bent. Each foot keeps its hip's lateral offset (no yaw, no roll) and its foot link vertical;
# the joint angles follow from the sagittal leg IK in hubo_trajectory.gait (checked against the
# forward kinematics of hubo_kinematics). Between successive poses, 1 -> 2 -> ... -> 6 -> 1,
# each foot moves on the straight line between its two targets, timed by the cubic (or quintic)
# blend s(t) of pose_duration * duration_scale (of the pose it arrives at); the joints are the
# sagittal IK of samples 10 ms apart and a C2 spline through them, at rest at every pose
# (report section E, assumption 3). So the support sole stays on the ground between the poses
# too (to under 1e-6 mm at every 1 ms sample; tested in test/test_gait.py).
# Over a pass each foot goes +L/2 -> 0 -> -L/2 on the ground, then -L/2 -> 0 -> +L/2 in the air:
# step_length is the distance between the feet when the support changes (poses 3/4 and 6/1).
# The walk's ground is crouch above the stand pose's (q = 0): the blend into the walk lifts
# both feet by crouch with the hip fixed (issue 15: not yet one ground for all motions).
# Picture: docs/gait_poses.png (console script gait_plot).

step_length: 0.30      # m
step_height: 0.06      # m, swing sole above the ground at mid-swing (poses 2 and 5)
crouch: 0.06           # m, ground above the straight-leg sole height
pose_duration: 0.5     # s, per transition (scaled by duration_scale)

poses:
  - name: right support, left toe-off
    support: right
    support_x: 0.5
    swing_x: -0.5
    swing_z: 0.5
    duration_scale: 1.0
  - name: right support, left mid-swing
    support: right
    support_x: 0.0
    swing_x: 0.0
    swing_z: 1.0
    duration_scale: 1.0
  - name: double support, left heel strike
    support: right
    support_x: -0.5
    swing_x: 0.5
    swing_z: 0.0
    duration_scale: 1.0
  - name: left support, right toe-off
    support: left
    support_x: 0.5
    swing_x: -0.5
    swing_z: 0.5
    duration_scale: 1.0
  - name: left support, right mid-swing
    support: left
    support_x: 0.0
    swing_x: 0.0
    swing_z: 1.0
    duration_scale: 1.0
  - name: double support, right heel strike
    support: left
    support_x: -0.5
    swing_x: 0.5
    swing_z: 0.0
    duration_scale: 1.0
