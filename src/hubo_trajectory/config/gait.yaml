# The six-pose gait of the "walk" motion (report section D, Fig. 6 and section E, Figs. 10-15).
# Read by hubo_trajectory.gait; the node's walk.* parameters override the four numbers below.
#
# The report shows the six poses only as a figure (not in the text), so they are designed here:
# a slow, human-like sagittal gait seen from the fixed hip (report section E, assumption 1: the
# base frame does not move), i.e. treadmill walking. In every pose one leg supports (its sole on
# the ground) and the other swings (its sole above the ground); the legs alternate.
#
# Each pose gives the foot tips (frame 7, the sole) in base_link (x forward of the hip centre):
#   support foot:  x = support_x * step_length,  z = ground
#   swing foot:    x = swing_x * step_length,    z = ground + swing_z * step_height
# with ground = (z of the sole with straight legs, q = 0) + crouch, so the support knee stays
# bent. Each foot keeps its hip's lateral offset (no yaw, no roll) and its foot link vertical;
# the joint angles follow from the sagittal leg IK in hubo_trajectory.gait (checked against the
# forward kinematics of hubo_kinematics). The motion is a cubic (or quintic) between successive
# poses, 1 -> 2 -> ... -> 6 -> 1, each transition taking pose_duration * duration_scale (of the
# pose it arrives at); the velocity is zero at every pose (report section E, assumption 3).
# Between two poses the joints follow the cubic, not the feet: with the defaults the support
# sole dips up to about 3.4 mm below the ground line and the swing sole stays at least
# step_height/2 above it during the swing transitions (tested in test/test_gait.py).
# Over a pass each foot goes +L/2 -> 0 -> -L/2 on the ground, then -L/2 -> 0 -> +L/2 in the air:
# step_length is the distance between the feet when the support changes (poses 3/4 and 6/1).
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
  - name: right support, left before heel strike
    support: right
    support_x: -0.5
    swing_x: 0.5
    swing_z: 0.5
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
  - name: left support, right before heel strike
    support: left
    support_x: -0.5
    swing_x: 0.5
    swing_z: 0.5
    duration_scale: 1.0
