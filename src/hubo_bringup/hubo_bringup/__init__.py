"""Starts and supervises the hubo_ws nodes, records bags with rosbags, plots what was recorded."""
