"""Test setup: a private, local DDS domain for this package's tests (id 17)."""

from hubo_common.testing import isolate_ros_domain

isolate_ros_domain(17)
