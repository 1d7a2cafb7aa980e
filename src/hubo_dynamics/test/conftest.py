"""Test configuration: a private, local DDS domain for this package's tests."""

from hubo_common.testing import isolate_ros_domain

isolate_ros_domain(13)
