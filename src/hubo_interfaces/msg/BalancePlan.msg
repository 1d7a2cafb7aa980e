# Whole-body balance of a whole plan (issue 15): one Balance per point of the plan published on
# /hubo/trajectory (same points, same times), plus where the pelvis goes in the world.

# The plan's header: stamp = its start (as /hubo/trajectory), frame_id = base_link.
std_msgs/Header header

# Time of each sample from the plan's start.
builtin_interfaces/Duration[] time_from_start

# Balance at each plan point (base_link).
Balance[] samples

# base_link origin in the world [m] at each point: floor z = 0, x and y start under the pelvis
# of the first sample; each anchor foot stays put while it carries the robot.
geometry_msgs/Point[] base_position

# Smallest ZMP margin over the plan [m] and the plan time where it occurs [s].
float64 min_zmp_margin
float64 min_zmp_margin_time
