# The balanced walk "walk_balanced" (issue 15 item 4), read by hubo_trajectory.balanced_walk.
# Each key can be overridden by the setting "walk_balanced.<key>" (e.g. walk_balanced.steps).
#
# The walk of gait.yaml keeps the pelvis centred between the hips (a treadmill gait in
# base_link), so in single support the whole-body ZMP is about 125 mm beside the support sole's
# centre: outside the 230 mm wide sole. This walk moves the pelvis over the support foot:
# footsteps in a world frame (floor z = 0), a ZMP reference in the support sole's centre during
# single support and moving from sole to sole during double support, the centre of mass (x, y)
# from ZMP preview control (Kajita et al., ICRA 2003) on the cart-table model, the pelvis placed
# so that the whole-body COM follows it, and Kajita's second stage: the real multibody ZMP of the
# resulting joint motion (pinocchio, free-flyer model of the URDF, 250 kg) is compared with the
# reference and the preview control is run again on the error, until it holds.
#
# From the walk settings (gait.yaml / walk.*), not repeated here: the step length (the distance
# between the feet when the support changes), the step height of the swing foot and the crouch
# (the pelvis height: the soles crouch above the straight-leg sole height). The feet keep their
# hip's lateral offset (the model's hip spacing), the soles stay level and unyawed.
#
# The motion starts and ends at rest in the same double-support pose, the "crouch" (both feet
# side by side under the hips at the walk's crouch height, pelvis centred above them), so it can
# loop: each pass walks `steps` steps forward (the first of one step length, the last one closes
# the feet side by side again) and the next pass starts where it ended.
# Units: s, m. Times are at nominal speed (speed divides them, but the balance is planned for
# speed 1 only: a faster or slower playback changes the dynamics).

steps: 5                  # swings per pass (>= 2): the first and the last move the foot one step
                          #    length, the others two (from behind the support foot to ahead)
single_support: 1.0       # s, one swing (the walk's two transitions pose 1 -> 2 -> 3)
double_support: 0.4       # s, both feet on the ground while the ZMP passes between the soles
start_hold: 1.6           # s, at rest before the ZMP leaves the midpoint (>= preview_horizon:
                          #    the COM starts moving when the first change enters the preview)
end_hold: 2.0             # s, after the ZMP is back at the midpoint, the COM settles to rest

sample_dt: 0.01           # s, planning step: cart-table step, IK samples of the joint spline
preview_horizon: 1.6      # s, how far the preview controller looks ahead (Kajita: ~1.6 s)
preview_q: 1.0            # weight of the ZMP tracking error (Kajita's Qe)
preview_r: 1.0e-7         # weight of the COM jerk input (Kajita's R: 1e-6 at 5 ms); 1e-7 tracks
                          #    closer: the second stage converges in 2 corrections instead of ~10

min_margin: 0.02          # m, required distance of the multibody ZMP inside the support polygon
zmp_tolerance: 0.002      # m, the corrections stop when the multibody ZMP is this close to the
                          #    reference (after the start hold, where the corrections act; the
                          #    COM's settling in the end hold keeps about 0.8 mm)
max_corrections: 10       # second-stage iterations at most (then the margin decides)
com_tolerance: 1.0e-9     # m, the pelvis placement iterates until the COM is this close to plan
