"""The worked numeric examples in the core's docstrings hold."""

import doctest

from hubo_vibration import config, controller, plant, reference, simulation
import pytest


@pytest.mark.parametrize('module', [config, controller, plant, reference, simulation])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
