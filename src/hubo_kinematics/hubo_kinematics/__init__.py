"""Forward/inverse kinematics of the HUBO FX-1 legs (modified DH), served as ROS 2 services."""
