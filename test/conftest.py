"""
System tests of the whole suite (root ``test/``): private DDS domains 16..20, source code.

Every system test runs the suite on its own ``ROS_DOMAIN_ID`` (16 for this process, 17..20 for
the entry-script runs the tests start), with discovery kept on this machine. The source trees of
all packages go first on the path (this process and its children), so the tests run the code in
``src/``, the same code the package tests check.
"""

from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))
from _common import use_source_tree  # noqa: E402, I100 - bench/_common.py: one path set-up

use_source_tree()

from hubo_common.testing import isolate_ros_domain  # noqa: E402, I202 - after the path set-up

isolate_ros_domain(16)

# Domain ids of the suite runs started by the system tests (one per test, never shared).
DOMAIN_SYSTEM = 17
DOMAIN_FAULTS = 18
DOMAIN_SINGLE_PROCESS = 19
DOMAIN_SPARE = 20
