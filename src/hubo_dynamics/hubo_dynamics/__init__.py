"""Recursive Newton-Euler joint torques of the HUBO FX-1 legs along the published trajectory."""
