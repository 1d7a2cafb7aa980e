"""
System tests of the whole suite (root ``test/``): private DDS domains 16..20, source code.

Every system test runs the suite on its own ``ROS_DOMAIN_ID`` (16 for this process, 17..20 for
the entry-script runs the tests start), with discovery kept on this machine. The source trees of
all packages go first on the path (this process and its children), so the tests run the code in
``src/``, the same code the package tests check.
"""

import os
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
SRC_DIRS = [str(p) for p in sorted((ROOT / 'src').iterdir())
            if p.is_dir() and (p / p.name).is_dir()]
for _path in reversed(SRC_DIRS):
    if _path not in sys.path:
        sys.path.insert(0, _path)
os.environ['PYTHONPATH'] = os.pathsep.join(dict.fromkeys(
    SRC_DIRS + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))

from hubo_common.testing import isolate_ros_domain  # noqa: E402 - after the path set-up

isolate_ros_domain(16)

# Domain ids of the suite runs started by the system tests (one per test, never shared).
DOMAIN_SYSTEM = 17
DOMAIN_FAULTS = 18
DOMAIN_SINGLE_PROCESS = 19
DOMAIN_SPARE = 20
