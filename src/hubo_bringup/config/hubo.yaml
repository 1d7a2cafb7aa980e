# Parameters of the hubo_ws suite, one section per node (ROS 2 --params-file format).
# hubo-bringup passes this file to every node (default: share/hubo_bringup/config/hubo.yaml;
# override with --params-file FILE). Only operating choices live here; the robot's constants
# (DH table, masses, gravity, plant coefficients) come from hubo_description/config/hubo_fx1.yaml
# and every parameter left out keeps the node's own default (see each node's docstring).
hubo_kinematics:
  ros__parameters:
    use_sim_time: false

hubo_trajectory:
  ros__parameters:
    use_sim_time: false
    rate: 200.0               # [Hz] /joint_states publish rate
    initial_motion: stand     # played at start-up ("" = hold the stand pose)

hubo_dynamics:
  ros__parameters:
    use_sim_time: false
    acceleration_source: auto # plan when the sample matches it, else filtered finite difference

hubo_vibration:
  ros__parameters:
    use_sim_time: false
    control_enabled: true     # PD loop on (/hubo/vibration/state); open loop is published too
    swing_leg: auto           # the leg whose hip moves most

hubo_balance:
  ros__parameters:
    use_sim_time: false
    acceleration_source: auto # as hubo_dynamics

hubo_recorder:
  ros__parameters:
    flush_period: 0.5         # [s] between flushes of the bag to disk
