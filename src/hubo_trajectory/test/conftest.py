"""Test set-up of hubo_trajectory: a private, local DDS domain (id 12) for every test."""

from hubo_common.testing import isolate_ros_domain

isolate_ros_domain(12)
