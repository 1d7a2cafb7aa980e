"""Run the worked examples of the core's docstrings."""

import doctest
import importlib

import pytest


@pytest.mark.parametrize('name', ['inputs', 'live', 'settings'])
def test_docstring_examples(name):
    module = importlib.import_module(f'hubo_dashboard.{name}')
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
