# Defaults of the motions stand / swing / kick of hubo_trajectory (the walk's are in gait.yaml).
# The node declares one ROS parameter per key (e.g. `swing.duration`); a parameter set at launch
# or at run time overrides the value here. Read by hubo_trajectory.settings; no value is written
# again in code.
#
# Units: times s, lengths m, angles deg *in this file only* (keys ending in _deg; the ROS
# parameters of the same name without _deg are in rad). Joint vectors are in DH order
# (hip_yaw, hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll). Pitch sign (report
# frame 0): a positive hip/knee/ankle pitch swings the link below it BACKWARD.

# Cubic (report section D) or quintic (zero end accelerations too) between configurations.
interpolation: cubic
# Duration of the blend from the current state to the start of a newly requested motion.
blend_duration: 1.0
# Time step of the plan published on /hubo/trajectory (plus every segment boundary and knot).
plan_dt: 0.005

stand:
  # All joints zero (report Fig. 7), held for this long.
  duration: 2.0

swing:
  # Joint-space motion ("forward kinematics" style, report Fig. 8): from stand to the target
  # joint angles, hold, and back to stand. legs: left | right | both (the other leg stands).
  legs: right
  # Leg swung forward: hip pitch -45 deg (forward), knee 30 deg, ankle 15 deg (sole level).
  target_left_deg: [0.0, 0.0, -45.0, 30.0, 15.0, 0.0]
  target_right_deg: [0.0, 0.0, -45.0, 30.0, 15.0, 0.0]
  duration: 1.5
  hold: 0.5

kick:
  # Cartesian motion ("inverse kinematics" style, report Fig. 9): stand -> chamber pose (joint
  # cubic to the IK solution of `start`), the foot on a straight line from `start` to `target`
  # (IK at `samples` points timed by the Hermite blend), hold, back along the same line, stand.
  leg: right
  # Frame of start and target: base_link (x forward, y left, z up) or dh_base (report frame 0).
  frame: base_link
  start: [0.0, -0.125, -1.17]
  target: [0.45, -0.125, -0.95]
  chamber_duration: 1.0
  duration: 0.8
  hold: 0.3
  return_duration: 1.0
  samples: 161   # one IK sample per 5 ms (plan_dt) of the 0.8 s line
