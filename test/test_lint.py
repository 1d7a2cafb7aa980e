"""Style check of the workspace's own test and benchmark code (ament_flake8, as the packages)."""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

ROOT = Path(__file__).resolve().parents[1]


def python_files():
    """The root tests and every benchmark script (``bench/*``: Python with or without .py)."""
    def is_python(path):
        return path.suffix == '.py' or path.read_text(errors='replace').startswith(
            '#!/usr/bin/env python')
    bench = [p for p in sorted((ROOT / 'bench').iterdir()) if p.is_file() and is_python(p)]
    return [str(p) for p in sorted((ROOT / 'test').glob('*.py'))] + [str(p) for p in bench]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8_of_tests_and_benchmarks(monkeypatch):
    monkeypatch.chdir(ROOT / 'test')       # ament_flake8 walks the working directory
    files = python_files()
    assert any(f.endswith('run_all') for f in files)
    rc, errors = main_with_errors(argv=files)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)


MAX_NODE_LINES = 150


def test_node_files_are_thin_shells():
    # Issue 12's rule: a node file declares parameters, wires topics and services, calls its
    # core; the math lives in the core. A file that grows past this has taken on a core's job.
    nodes = sorted(ROOT.glob('src/*/hubo_*/node.py'))
    assert len(nodes) >= 4
    long = {str(p.relative_to(ROOT)): n for p in nodes
            if (n := len(p.read_text().splitlines())) >= MAX_NODE_LINES}
    assert not long, f'node files of {MAX_NODE_LINES} lines or more: {long}'
