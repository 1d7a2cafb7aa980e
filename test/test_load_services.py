"""
System test: 8 client processes call the kinematics services 10,000 times in total, concurrently.

The node (``hubo_kinematics.node``, source tree) runs as a real process on the private domain 21;
8 client processes (own rclpy Context each) send a seeded mix of /hubo/compute_fk and
/hubo/solve_ik requests (both legs, frames dh_base and base_link), one call in flight per client,
each with a timeout. Passes when no call is lost or unanswered, every call succeeds, every FK
answer equals the hubo_kinematics core and the core FK of every IK answer is within the IK
tolerance of its target. Latency p50/p99 are printed (``-s``), not asserted: timing belongs to
``bench/load_services``. The load code is shared with that script (``bench/_service_load.py``).
"""

from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))

import _service_load as load  # noqa: E402, I100 - bench/ is put on the path above

DOMAIN_ID = 21
CLIENTS = 8
CALLS = 10_000
CALL_TIMEOUT = 30.0   # [s] per call; an unanswered call counts as lost


@pytest.fixture(scope='module')
def kinematics_node():
    """Run the kinematics node as a process on domain 21 (the environment restored after)."""
    from hubo_common.testing import node_process, private_ros_domain
    with private_ros_domain(DOMAIN_ID) as domain:
        with node_process('hubo_kinematics.node') as proc:
            yield proc, domain


@pytest.fixture(scope='module')
def load_run(kinematics_node):
    proc, domain = kinematics_node
    requests = load.make_requests(CALLS, rng_seed=1)
    result = load.run_load(requests, clients=CLIENTS, domain_id=domain, timeout=CALL_TIMEOUT,
                           node_pid=proc.pid)
    summary = load.check(requests, result)
    alive = proc.poll() is None
    print(f'\nservice load: {CALLS} calls from {CLIENTS} processes in {result["wall"]:.1f} s, '
          f'node CPU {result.get("node_cpu", float("nan")):.0f} %')
    for name in ('compute_fk', 'solve_ik'):
        s = summary[name]
        print(f'  /hubo/{name}: {s["calls"]} calls, {s["answered"]} ok, {s["refused"]} refused, '
              f'{s["lost"]} lost, {s["wrong"]} wrong; latency p50 {s["p50_ms"]:.2f} ms, '
              f'p99 {s["p99_ms"]:.2f} ms, max {s["max_ms"]:.1f} ms')
    return requests, result, summary, alive


def test_every_client_ran(load_run):
    _, result, _, alive = load_run
    assert result['errors'] == []
    assert alive, 'the kinematics node died under load'


def test_no_call_lost_or_refused(load_run):
    _, _, summary, _ = load_run
    total = summary['all']
    assert total['calls'] == CALLS
    assert summary['compute_fk']['calls'] > 0.4 * CALLS
    assert summary['solve_ik']['calls'] > 0.4 * CALLS
    assert total['lost'] == 0, summary
    assert total['refused'] == 0, summary['failures']
    assert total['answered'] == CALLS


def test_every_answer_equals_the_core(load_run):
    _, _, summary, _ = load_run
    assert summary['compute_fk']['wrong'] == 0, summary['failures']
    assert summary['solve_ik']['wrong'] == 0, summary['failures']


def test_check_detects_a_wrong_answer(load_run):
    """The checker is not vacuous: a perturbed FK and IK answer are both reported wrong."""
    import numpy as np
    requests, result, _, _ = load_run
    tampered = dict(result, answer=result['answer'].copy())
    fk_row = int(np.nonzero(requests['kind'] == load.FK)[0][0])
    ik_row = int(np.nonzero(requests['kind'] == load.IK)[0][0])
    tampered['answer'][fk_row, 0] += 1e-9
    tampered['answer'][ik_row, 0] += 1e-3
    summary = load.check(requests, tampered)
    assert summary['compute_fk']['wrong'] == 1
    assert summary['solve_ik']['wrong'] == 1
