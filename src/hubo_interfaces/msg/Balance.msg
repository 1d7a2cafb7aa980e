# Whole-body balance of one sample of the suite's motion (issue 15; beyond the report's
# fixed-base model). The pelvis (base_link) does not rotate; the world is anchored on a foot in
# contact (at rest in the world), so the pelvis moves in the world opposite to that foot's motion
# in base_link. Positions are in base_link [m] (header.frame_id), REP 103 (x forward, y left, z up).
# Computed by hubo_dynamics.balance (pure numpy Newton-Euler, checked against pinocchio).

# The joint-state sample's stamp (per-sample topic) or the plan's start stamp (inside a plan).
std_msgs/Header header

# Whole-body centre of mass (legs, pelvis/torso and rider of the model file) [m].
geometry_msgs/Point com

# Ground reaction on the robot (the sum over the feet in contact): force [N] and moment [N m]
# about the base_link origin, base_link axes.
geometry_msgs/Wrench contact_wrench

# Zero moment point on the ground plane [m] (z = ground_height).
geometry_msgs/Point zmp

# Height of the ground (the lowest sole) in base_link [m].
float64 ground_height

# Signed distance of the ZMP to the support polygon's edge [m]: > 0 inside, < 0 outside.
float64 zmp_margin

# Feet in contact (sole within the model file's contact tolerance of the ground).
bool left_contact
bool right_contact

# Sole points (foot tips, frame l_sole / r_sole) [m].
geometry_msgs/Point left_sole
geometry_msgs/Point right_sole

# Support polygon on the ground, counter-clockwise vertices [m] (z = ground_height): the
# 230 x 350 mm sole (Table 1) under each foot in contact, their convex hull in double support.
geometry_msgs/Point[] support_polygon

# Linear velocity [m/s] and acceleration [m/s^2] of base_link in the world.
geometry_msgs/Vector3 base_velocity
geometry_msgs/Vector3 base_acceleration
