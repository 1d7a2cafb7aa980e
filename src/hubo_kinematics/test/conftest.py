"""Test configuration: a private, localhost-only DDS domain for this package's tests."""

from hubo_common.testing import isolate_ros_domain

isolate_ros_domain(11)


def pytest_configure(config):
    """Register the ament linter marks used by test_flake8/test_pep257."""
    for mark in ('linter', 'flake8', 'pep257'):
        config.addinivalue_line('markers', f'{mark}: ament linter test')
