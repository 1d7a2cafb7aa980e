"""Run the worked numeric examples of the core's docstrings."""

import doctest
import importlib

import pytest

MODULES = ['cdr', 'dds', 'params', 'ros', 'shutdown', 'timing']


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f'hubo_common.{name}')
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
