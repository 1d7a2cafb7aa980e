# Defaults of the hubo_vibration node's parameters, read by hubo_vibration.config (the one place
# they are written) and usable as it is: ros-args --params-file <this file>.
# The plant coefficients (roll_num, roll_den, pitch_num, pitch_den) default to the robot model
# (hubo_description/config/hubo_fx1.yaml, vibration_plant) and are deliberately not repeated here.
# To try the other readings of the report's roll plant (see hubo_vibration/plant.py), add e.g.
#   roll_num: 496.4   # numerator typo: DC gain 1, same 3.546 Hz
hubo_vibration:
  ros__parameters:
    rate: 1000.0                   # loop rate [Hz]
    publish_rate: 100.0            # state/open_loop publish rate [Hz], decimated from rate
    control_enabled: true
    closed_loop_frequency: 30.0    # wc [rad/s]: double closed-loop pole at -wc (>= w_n roll 22.3)
    derivative_filter_tau: 0.002   # dirty-derivative time constant [s], well below 1/wc = 33 ms
    feedforward: dynamic           # dynamic (plant inverse on r, r', r'') | inverse | unity
    swing_leg: auto                # auto | left | right
