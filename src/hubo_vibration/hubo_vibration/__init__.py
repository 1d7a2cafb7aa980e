"""Swing-leg hip vibration plant with a critically damped PD loop, simulated in real time."""
