"""
Every import of a suite module resolves (in src/, test/ and bench/, at top level and in
functions), and a node start imports no batch-only module.

Imports inside functions (the benches' and the shells' lazy imports) run only on their code
path, so a module that moved shows up there only when that path runs. This reads every file's
``import hubo_*`` / ``from hubo_* import name`` statements and checks each against the code.
"""

import ast
import importlib
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def python_files():
    """Tracked Python files of src/, test/ and bench/ (bench scripts have no .py suffix)."""
    listed = subprocess.run(['git', 'ls-files', 'src', 'test', 'bench'], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout.split()
    for rel in listed:
        path = ROOT / rel
        if rel.endswith('.py') or (rel.startswith('bench/') and path.read_text(
                errors='replace').startswith('#!/usr/bin/env python')):
            yield rel


def suite_imports(source):
    """``(line, module, name or None)`` of every ``hubo_*`` import in ``source``."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.startswith('hubo_'):
            for alias in node.names:
                yield node.lineno, node.module, alias.name
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith('hubo_'):
                    yield node.lineno, alias.name, None


def unresolved(module, name):
    """Why ``from module import name`` (or ``import module``) fails, or None."""
    try:
        found = importlib.import_module(module)
    except ImportError as exc:
        return f'{module}: {exc}'
    if name is None or hasattr(found, name):
        return None
    try:
        importlib.import_module(f'{module}.{name}')
    except ImportError:
        return f'{module} has no {name}'
    return None


def test_the_check_can_fail():
    assert unresolved('hubo_description.registry', 'JOINT_STATES') is None
    assert unresolved('hubo_description.registry', 'NO_SUCH_NAME') is not None
    assert unresolved('hubo_no_such_package', None) is not None


@pytest.mark.parametrize('rel', sorted(python_files()))
def test_every_suite_import_resolves(rel):
    problems = [f'{rel}:{line}: {why}' for line, module, name in
                suite_imports((ROOT / rel).read_text())
                if (why := unresolved(module, name))]
    assert not problems, '\n'.join(problems)


# Modules a node never needs at run time whose import costs 0.5-2.5 s each on this machine
# (scipy.signal alone 2.5 s): every node start, warm standby and restart pays for what its
# module imports at top level. Where a core needs them, it imports them in the function.
SLOW_BATCH_MODULES = ('scipy.signal', 'scipy.interpolate', 'scipy.special', 'scipy.optimize',
                      'matplotlib', 'pinocchio', 'rosbags')
NODE_MODULES = ('hubo_kinematics.node', 'hubo_trajectory.node', 'hubo_dynamics.node',
                'hubo_vibration.node', 'hubo_dashboard.node', 'hubo_bringup.standby',
                'hubo_bringup.main')


def modules_loaded_by(module):
    """Names in sys.modules after a fresh interpreter imports ``module``."""
    code = f'import sys, {module}; print(" ".join(sys.modules))'
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    return set(out.split())


def test_the_module_check_can_fail():
    assert 'scipy.signal' in modules_loaded_by('scipy.signal')


@pytest.mark.parametrize('module', NODE_MODULES)
def test_a_node_start_imports_no_batch_only_module(module):
    loaded = modules_loaded_by(module)
    slow = sorted(m for m in loaded
                  if any(m == s or m.startswith(s + '.') for s in SLOW_BATCH_MODULES))
    assert slow == [], f'{module} imports {slow[:5]}'
