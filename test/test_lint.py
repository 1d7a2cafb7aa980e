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
