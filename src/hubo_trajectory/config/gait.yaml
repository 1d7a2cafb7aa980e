# The six-pose gait of the "walk" motion (report section D, Fig. 6 and section E, Figs. 10-15).
# Read by hubo_trajectory.gait; the node's walk.* parameters override the five numbers below
# (entry_from and exit_to are read from here only).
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
# The walk's ground is crouch above the stand pose's (q = 0). Going from stand into the walk
# and back is a squat and a rise: both soles move together (same height, same placement; in the
# world both feet stay put and the pelvis goes down/up by crouch), so a foot is on the ground at
# every instant from stand to stand (hubo_trajectory.motions walk_entry / walk_exit; checked at
# every 1 ms sample by hubo_trajectory.gait.ground_contact in test/test_ground.py):
#   entry (played once): stand -> crouch (crouch_duration; both legs on one joint path, sole
#     level) -> pose entry_from (the swing foot lifts, the support foot stays) -> ... -> 6 -> 1
#   loop: pose 1 -> 2 -> ... -> 6 -> 1 (the body: what loop repeats)
#   exit (only a walk that does not loop): pose 1 -> ... -> pose exit_to -> crouch (the swing
#     foot lands under its hip) -> stand (crouch_duration)
# crouch: both soles under the hips (x = 0) on the walk's ground, from the sagittal IK.
# The entry is used when the walk starts from a rest on stand's ground: no current state, or a
# leg resting at q = 0 (stand, the end of any motion, mid-swing or mid-kick of the other leg);
# the blend to stand then holds that leg still. Not kept otherwise: a walk requested mid-walk
# (or mid-swing of both legs), or any motion requested mid-walk, blends in joint space from the
# current state straight to its start (the walk's pose 1, or q = 0), and in that blend both
# soles leave the ground they were on (a stand requested mid-walk straightens both legs, the
# soles end crouch below the walk's ground). The trajectory node therefore does not stop a
# looping walk mid-pass: a request made while it loops starts where the pass ends, at rest in
# pose 1, after the exit (hubo_trajectory.player.plan_request, motions.plan_after_pass).
# Picture: docs/gait_poses.png (console script gait_plot).

step_length: 0.30      # m
step_height: 0.06      # m, swing sole above the ground at mid-swing (poses 2 and 5)
crouch: 0.06           # m, ground above the straight-leg sole height
pose_duration: 0.5     # s, per transition (scaled by duration_scale)
crouch_duration: 1.0   # s, stand -> crouch (the squat) and crouch -> stand (the rise)
entry_from: 5          # the entry lifts from the crouch into this pose (1-6), then on to pose 1
exit_to: 2             # the exit goes from pose 1 on to this pose (1-6), then to the crouch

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
