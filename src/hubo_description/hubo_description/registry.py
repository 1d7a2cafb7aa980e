"""
The names the suite shares: topics, services, nodes, legs, frames and motions, each once.

These strings are the public contract that users and other nodes rely on (the README's
``ros2 topic echo`` / ``ros2 service call`` lines use them). Every package, test and bench reads
them from here; the joint names come from the model file (``load_model().leg(name).joint_names``,
``l_*``/``r_*``). Pure Python, no ROS import.

>>> JOINT_STATES, COMPUTE_FK, LEGS
('/joint_states', '/hubo/compute_fk', ('left', 'right'))
>>> MOTIONS
('stand', 'swing', 'kick', 'walk', 'walk_balanced')
"""

# Topics.
JOINT_STATES = '/joint_states'                  # sensor_msgs/JointState, the trajectory stream
JOINT_TORQUES = '/hubo/joint_torques'           # sensor_msgs/JointState, effort = torques [N m]
TRAJECTORY = '/hubo/trajectory'                 # trajectory_msgs/JointTrajectory, the plan
TRAJECTORY_TORQUES = '/hubo/trajectory_torques'  # JointTrajectory, the plan's torques (effort)
VIBRATION_STATE = '/hubo/vibration/state'       # sensor_msgs/JointState, closed-loop hip state
VIBRATION_OPEN_LOOP = '/hubo/vibration/open_loop'  # JointState, the plant without control
BRINGUP_MOTION = '/hubo/bringup/motion'         # std_msgs/String, the motion being played
RECORDER_STATUS = '/hubo/recorder/status'       # std_msgs/String, the bag recorder's progress
CLOCK = '/clock'                                # rosgraph_msgs/Clock (use_sim_time)
ROBOT_DESCRIPTION = '/robot_description'        # std_msgs/String, the URDF (transient local)
BALANCE = '/hubo/balance'                       # hubo_interfaces/Balance, per joint-state sample
BALANCE_PLAN = '/hubo/balance_plan'             # hubo_interfaces/BalancePlan, per plan
LOADED_TORQUES = '/hubo/loaded_torques'         # JointState, effort = support-loaded torques

# Services.
COMPUTE_FK = '/hubo/compute_fk'                 # hubo_interfaces/srv/ComputeFK
SOLVE_IK = '/hubo/solve_ik'                     # hubo_interfaces/srv/SolveIK
PLAY_MOTION = '/hubo/play_motion'               # hubo_interfaces/srv/PlayMotion
INJECT_DISTURBANCE = '/hubo/vibration/inject_disturbance'  # hubo_interfaces/srv/InjectDisturbance

# Node names (a node's parameters are at /<node>/...).
NODE_KINEMATICS = 'hubo_kinematics'
NODE_TRAJECTORY = 'hubo_trajectory'
NODE_DYNAMICS = 'hubo_dynamics'
NODE_VIBRATION = 'hubo_vibration'
NODE_RECORDER = 'hubo_recorder'
NODE_DASHBOARD = 'hubo_dashboard'
NODE_BALANCE = 'hubo_balance'

# Legs, in the order of every per-leg array and of JointState.name (left leg first).
LEG_LEFT = 'left'
LEG_RIGHT = 'right'
LEGS = (LEG_LEFT, LEG_RIGHT)


def other_leg(leg):
    """
    Return the other leg's name.

    >>> other_leg('left'), other_leg('right')
    ('right', 'left')
    """
    return {LEG_LEFT: LEG_RIGHT, LEG_RIGHT: LEG_LEFT}[leg]


# Frames: base_link is REP 103 (x forward, y left, z up); dh_base is the report's frame 0
# (x left, y backward, z up), same origin midway between the hips.
FRAME_BASE_LINK = 'base_link'
FRAME_DH_BASE = 'dh_base'
SOLE_FRAME_SUFFIX = 'sole'    # the foot-tip frame of a leg: its joint prefix + this (REP 120)

# The motions of the trajectory library, in the order the main job plays them.
MOTION_STAND = 'stand'
MOTION_SWING = 'swing'
MOTION_KICK = 'kick'
MOTION_WALK = 'walk'
MOTION_WALK_BALANCED = 'walk_balanced'   # issue 15: the pelvis over the support foot, ZMP inside
MOTIONS = (MOTION_STAND, MOTION_SWING, MOTION_KICK, MOTION_WALK, MOTION_WALK_BALANCED)
