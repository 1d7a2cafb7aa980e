"""
Shared helpers of the bench/ scripts: machine-readable results, machine and library facts, paths.

A bench script records each figure with :meth:`Results.add` (its value beside the reference
measured in the same run, and the goal if there is one) and writes them with ``--json PATH`` as a
list of ``{bench, name, value, unit, reference_name, reference_value, goal, note}``;
``bench/run_all`` reads those files and prints the suite's one table. Usage in a script::

    from _common import add_json_option, Results
    parser = argparse.ArgumentParser(); add_json_option(parser); args = parser.parse_args()
    results = Results('dynamics')
    results.add('rnea batch N=100,000', 0.9, 'us/sample', 'pinocchio.rnea (1 call)', 3.1,
                goal='<= pinocchio')
    results.write(args.json)          # no-op when --json was not given
"""

import importlib.metadata
import json
import math
import os
from pathlib import Path
import platform
import sys

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / 'bench'
SRC_DIRS = [str(p) for p in sorted((ROOT / 'src').iterdir()) if (p / p.name).is_dir()]

# (label, distribution name) of the libraries the figures depend on.
LIBRARIES = (('python', None), ('numpy', 'numpy'), ('scipy', 'scipy'),
             ('pinocchio', 'pin'), ('rclpy', 'ros-jazzy-rclpy'),
             ('rmw_fastrtps_cpp', 'ros-jazzy-rmw-fastrtps-cpp'), ('rosbags', 'rosbags'),
             ('psutil', 'psutil'))


def use_source_tree():
    """Put every package's source directory first on sys.path and PYTHONPATH (for children)."""
    for path in reversed(SRC_DIRS):
        if path not in sys.path:
            sys.path.insert(0, path)
    os.environ['PYTHONPATH'] = os.pathsep.join(dict.fromkeys(
        SRC_DIRS + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))


def cpu_model():
    """CPU model name from /proc/cpuinfo (platform.processor() as a fallback)."""
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def library_versions():
    """Return {label: version} of python and the libraries in :data:`LIBRARIES`."""
    out = {}
    for label, dist in LIBRARIES:
        if dist is None:
            out[label] = platform.python_version()
            continue
        try:
            out[label] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[label] = 'not installed'
    return out


def machine_info():
    """Return CPU model, core count, load average, kernel and library versions, as a dict."""
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float('nan')
    return {'cpu_model': cpu_model(), 'cores': os.cpu_count(), 'load_1min': round(load, 2),
            'kernel': platform.release(), 'libraries': library_versions()}


def add_json_option(parser):
    """Add ``--json PATH`` (write the figures as JSON for bench/run_all) to an argparse parser."""
    parser.add_argument('--json', metavar='PATH', default=None,
                        help='also write the figures as a JSON list (read by bench/run_all)')
    return parser


def _clean(value):
    """JSON-safe value: numpy scalars to Python, NaN/inf to None."""
    if hasattr(value, 'item'):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class Results:
    """Figures of one bench script, each beside its reference measured in the same run."""

    def __init__(self, bench):
        self.bench = bench
        self.rows = []

    def add(self, name, value, unit, reference_name=None, reference_value=None, goal=None,
            note=None):
        """Record one figure; ``reference_*`` is the same quantity by the reference library."""
        self.rows.append({'bench': self.bench, 'name': name, 'value': _clean(value),
                          'unit': unit, 'reference_name': reference_name,
                          'reference_value': _clean(reference_value), 'goal': goal,
                          'note': note})

    def write(self, path):
        """Write the rows to ``path`` as JSON (nothing when ``path`` is None)."""
        if path:
            Path(path).write_text(json.dumps(self.rows, indent=1) + '\n')


def percentiles(values, qs=(50, 99)):
    """Percentiles of ``values`` (NaN for an empty sequence), as a tuple of floats."""
    import numpy as np
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return tuple(float('nan') for _ in qs)
    return tuple(float(np.percentile(values, q)) for q in qs)


GAP_S = (0.05, 0.10)           # [s] stream gaps counted by stream_figures


def stream_figures(received, t_from, t_to, period_s=None):
    """
    Inter-arrival figures of one stream between receive times ``t_from`` and ``t_to`` [s].

    ``received``: [(receive time [ns], header stamp [ns])]. Returns a dict: messages, max and
    p99 inter-arrival [s], counts of gaps over each of GAP_S, and (with ``period_s``, the
    stream's sample period) the samples missing from the stamp grid.

    >>> r = [(int(t * 1e9), int(s * 1e9)) for t, s in [(0, 0), (.005, .005), (.1, .01)]]
    >>> f = stream_figures(r, 0.0, 1.0, 0.005)
    >>> f['messages'], round(f['max_gap_s'], 3), f['gaps_over_50ms'], f['missing_samples']
    (3, 0.095, 1, 0)
    """
    import numpy as np
    rows = [(r * 1e-9, s * 1e-9) for r, s in received if t_from <= r * 1e-9 <= t_to]
    recv = np.array([r for r, _ in rows])
    gaps = np.diff(recv) if recv.size > 1 else np.zeros(0)
    out = {'messages': int(recv.size),
           'max_gap_s': float(gaps.max()) if gaps.size else float('nan'),
           'p99_gap_s': percentiles(gaps, (99,))[0]}
    for limit in GAP_S:
        out[f'gaps_over_{int(limit * 1e3)}ms'] = int(np.sum(gaps > limit))
    if period_s:
        stamps = np.unique([s for _, s in rows])
        steps = np.rint(np.diff(stamps) / period_s) if stamps.size > 1 else np.zeros(0)
        out['missing_samples'] = int(np.sum(np.maximum(steps - 1, 0)))
    return out
