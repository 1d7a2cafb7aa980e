"""The worked examples in the docstrings of the core modules hold."""

import doctest
import importlib

import pytest

MODULES = ['hubo_trajectory.gait',
           'hubo_trajectory.settings',
           'hubo_trajectory.player',
           'hubo_trajectory.motions']


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
