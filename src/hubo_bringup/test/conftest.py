"""Test setup of hubo_bringup: a private, local DDS domain for every test run."""

import os
from pathlib import Path
import sys

from hubo_common.testing import isolate_ros_domain

isolate_ros_domain(15)

TEST_DIR = Path(__file__).resolve().parent
# The stand-in nodes (standin_node.py) are imported by module name by the children.
if str(TEST_DIR) not in sys.path:
    sys.path.insert(0, str(TEST_DIR))
_paths = [str(TEST_DIR), str(TEST_DIR.parent)] + [p for p in os.environ.get(
    'PYTHONPATH', '').split(os.pathsep) if p]
os.environ['PYTHONPATH'] = os.pathsep.join(dict.fromkeys(_paths))
