"""Test configuration of hubo_description (pure Python: no DDS domain needed)."""


def pytest_configure(config):
    """Register the ament linter marks used by test_flake8/test_pep257."""
    for mark in ('linter', 'flake8', 'pep257'):
        config.addinivalue_line('markers', f'{mark}: ament linter test')
