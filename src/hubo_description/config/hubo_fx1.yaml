# HUBO FX-1 leg model: the one source of the robot's numbers. Every package of hubo_ws reads it
# through hubo_description.model.load_model(); no number here is written again in code.
#
# Source: T.-Y. Cheng and Y. Yan, "Analysis of Kinematics and Dynamics for a Human-Riding Biped
# Robot, HUBO FX-1" (../shared/seed/hubo_fx1_report.txt): Table 1 (dimensions), Fig. 2 (DH table),
# Table 2 (joint limits), section E (cylinder links), section F (swing-leg vibration plant).
#
# Units: lengths m, masses kg, angles in degrees *in this file only* (keys ending in _deg);
# the loader converts them to rad.
robot: hubo_fx1

# Report frame 0 ("dh_base"): origin midway between the hip joints, x to the robot's LEFT,
# y BACKWARD, z UP (found from Fig. 2: knee flexion, which is positive, swings the shank to +y).
# Public frame "base_link" (REP 103): same origin, x forward, y left, z up.
# p_base_link = R * p_dh_base with R = RotZ(+90 deg).
frames:
  public: base_link
  dh: dh_base
  base_link_from_dh_base:
    xyz: [0.0, 0.0, 0.0]
    rpy_deg: [0.0, 0.0, 90.0]

# Craig's modified DH (Fig. 2): T_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i),
# theta_i = theta_offset_i + q_i. Rows 1..6 are the leg's joints in DH order, row 7 is the foot tip
# (frame 7), a fixed frame (theta_7 = 0). At q = 0 the joint axes in frame 0 are
# z1 = +z, z2 = -y, z3 = +x, z4 = +x, z5 = +x, z6 = -y, and the last 0.35 m link points down.
# Row 1's a (0.125 m = half the 250 mm hip spacing of Table 1) is lateral: +0.125 for the left
# leg (frame-0 +x is left), -0.125 for the right leg.
dh:
  - {joint: hip_yaw,     alpha_deg: 0.0,   a: 0.125,  d: 0.0, theta_offset_deg: 0.0, lateral: true}
  - {joint: hip_roll,    alpha_deg: 90.0,  a: 0.0,    d: 0.0, theta_offset_deg: 90.0}
  - {joint: hip_pitch,   alpha_deg: 90.0,  a: 0.0,    d: 0.0, theta_offset_deg: 0.0}
  - {joint: knee_pitch,  alpha_deg: 0.0,   a: -0.46,  d: 0.0, theta_offset_deg: 0.0}   # thigh, Table 1: 460 mm
  - {joint: ankle_pitch, alpha_deg: 0.0,   a: -0.467, d: 0.0, theta_offset_deg: 0.0}   # shank, Table 1: 467 mm
  - {joint: ankle_roll,  alpha_deg: -90.0, a: 0.0,    d: 0.0, theta_offset_deg: 0.0}
  - {joint: foot_tip,    alpha_deg: 0.0,   a: -0.35,  d: 0.0, theta_offset_deg: 0.0, fixed: true}  # 350 mm, Table 1 sole length

# Joint limits, Table 2 [deg]. Table 2 gives one leg's ranges; they are taken as the RIGHT leg's,
# the leg of the report's IK demonstration (start x = -0.125 m in frame 0). With the shared DH
# axes above, a positive yaw/roll of the right leg turns it inward (toes/foot toward the left):
# inward 60 deg yaw, 38 deg hip roll. The left leg is the mirror image: for the joints marked
# mirror, its range is [-upper, -lower] of the right leg's.
joint_limits_deg:
  right:
    hip_yaw:     [-77.0, 60.0]
    hip_roll:    [-90.0, 38.0]
    hip_pitch:   [-90.0, 90.0]
    knee_pitch:  [0.0, 150.0]
    ankle_pitch: [-90.0, 90.0]
    ankle_roll:  [-40.0, 20.0]
  mirror_for_left: [hip_yaw, hip_roll, ankle_roll]

legs:
  left:  {prefix: l_, lateral_sign: 1.0}
  right: {prefix: r_, lateral_sign: -1.0}

# Link inertias (section E, assumption 2: solid cylinders, I_axis = m r^2 / 2,
# I_perp = m (3 r^2 + h^2) / 12). Link i is rigid with frame i (i = 1..6); the foot tip frame 7
# carries no mass. `axis` is the link frame's axis along the cylinder, `com` its centre [m] in
# link frame. The report gives no masses or radii: these are ESTIMATES sized for a 150 kg
# human-riding biped (HUBO FX-1 carries a 100 kg rider); about 34 kg per leg. Both legs use the
# same values (cylinders on the link axis are symmetric under the mirror).
links:
  - {joint: hip_yaw,     mass: 3.0,  radius: 0.06, length: 0.10,  axis: z, com: [0.0, 0.0, 0.0]}
  - {joint: hip_roll,    mass: 4.0,  radius: 0.06, length: 0.12,  axis: z, com: [0.0, 0.0, 0.0]}
  - {joint: hip_pitch,   mass: 12.0, radius: 0.07, length: 0.46,  axis: x, com: [-0.23, 0.0, 0.0]}
  - {joint: knee_pitch,  mass: 8.0,  radius: 0.06, length: 0.467, axis: x, com: [-0.2335, 0.0, 0.0]}
  - {joint: ankle_pitch, mass: 2.0,  radius: 0.05, length: 0.08,  axis: z, com: [0.0, 0.0, 0.0]}
  - {joint: ankle_roll,  mass: 5.0,  radius: 0.05, length: 0.35,  axis: x, com: [-0.175, 0.0, 0.0]}

# Upper body (issue 15: whole-body balance beyond the report's fixed-base model), rigid with
# base_link (the pelvis does not rotate in the suite's motions). The report gives no masses; these
# are ESTIMATES, sized like the legs above from the two figures published for HUBO FX-1 (KAIST
# Hubo Lab, 2005; ref. [1] of the report): a robot of about 150 kg that carries one rider of up
# to 100 kg.
#   pelvis_torso: 150 kg - 2 x 34 kg of legs = 82 kg: hip housing, seat frame, batteries and
#     electronics, a solid box 0.35 (x) x 0.45 (y) x 0.40 (z) m centred 0.15 m above the hips.
#   rider: the rated 100 kg (the heaviest case for the support legs), seated, a solid box
#     0.45 x 0.45 x 0.80 m centred 0.55 m above the hips (seat about 0.35 m above the hip axis).
# Box inertia about the COM: I_xx = m (y^2 + z^2) / 12 and so on (hubo_description.model).
# `com` is in base_link [m] (x forward, y left, z up).
bodies:
  - {name: pelvis_torso, mass: 82.0,  size: [0.35, 0.45, 0.40], com: [0.0, 0.0, 0.15]}
  - {name: rider,        mass: 100.0, size: [0.45, 0.45, 0.80], com: [0.0, 0.0, 0.55]}

# Foot sole (Table 1): 230 mm wide, 350 mm long; the support area under each foot in contact is
# this rectangle centred under the foot tip (frame 7, l_sole / r_sole), long side along base_link x
# (the feet do not yaw in the suite's motions). A foot is in contact when its sole is within
# contact_tolerance [m] of the ground (the lowest sole).
sole:
  width: 0.23
  length: 0.35
  contact_tolerance: 0.0005

# Standard gravity [m/s^2] (9.80665, the CGPM value), entered as a base acceleration of +g along
# frame-0 z (section E: "linear acceleration was set to g").
gravity: 9.80665

# Swing-leg hip vibration plant (section F): theta(s)/u(s) = num / (s^2 + den) per hip axis.
vibration_plant:
  roll:  {num: 469.4, den: 496.4}
  pitch: {num: 322.3, den: 322.3}

# Named poses [rad], DH order (unlike the _deg keys above, these are radians).
# ik_seed: the default IK seed, a slight crouch (hip pitch -20 deg = thigh forward, knee +40 deg,
# ankle pitch -20 deg so the last link points straight down again), inside the limits of both
# legs and away from the straight-knee singularity of "stand".
named_poses:
  stand: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  ik_seed: [0.0, 0.0, -0.3490658503988659, 0.6981317007977318, -0.3490658503988659, 0.0]
