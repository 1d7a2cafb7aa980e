"""Hermite cubic joint trajectories, the six-pose gait and the motions stand/swing/kick/walk."""
