"""The ROS 2 plumbing shared by every hubo_ws node (the nodes' cores never import it)."""
