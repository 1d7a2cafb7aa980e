"""
Service load on the kinematics node: N client processes call /hubo/solve_ik and /hubo/compute_fk.

Used by ``bench/load_services`` (figures) and ``test/test_load_services.py`` (pass/fail on
completeness and correctness, never on timing). The caller starts ``hubo_kinematics.node`` on a
private domain; :func:`run_load` then starts ``clients`` processes (multiprocessing 'spawn', each
with its own rclpy Context and EventsExecutor), releases them together on a barrier, and each
keeps ``window`` calls in flight until its share of the requests is done. Every call has a
timeout: a call not answered within it is counted lost (and removed from the client). Clients
use a reliable reply queue of :data:`CLIENT_DEPTH` (env ``HUBO_LOAD_CLIENT_DEPTH``, 0 = rclpy's
default of 10) and env ``HUBO_LOAD_CLIENT_EXECUTOR=single`` gives them a SingleThreadedExecutor.

Requests (seeded, mixed at random): FK of uniform random in-limit configurations, and IK of
reachable targets (FK of uniform random in-limit configurations), both legs, frames ``dh_base``
and ``base_link``. IK targets are kept only when the core (hubo_kinematics.ik.solve_ik with the
node's defaults) solves them, so a correct node answers every one with success.

Checks (:func:`check`): every call answered; FK answers equal the core
(hubo_kinematics.kinematics.forward_kinematics and position_jacobian, moved to the frame by
hubo_description.frames) within :data:`FK_TOL`; every IK answer has success, 6 in-limit values,
and the core FK of the answer is within the IK tolerance (ik.DEFAULT_TOL) of the target.

Single-client comparison (:func:`single_client_round_trips`, ``bench/load_services --single``):
one client process, one call at a time, round robin over :data:`SINGLE_SERVICES`: the trivial
std_srvs/Trigger service and the replayed FK and IK answers of ``bench/_floor_server.py`` (the
floor of rclpy and of these message types), and the node's /hubo/compute_fk and /hubo/solve_ik
for the README's requests (:func:`single_requests`). The same client code for all: an
EventsExecutor spun until the call's future completes (hubo_common.ros
.wait_for_future, as the ``hubo`` CLI does), or a SingleThreadedExecutor in ``spin_once``
slices (:data:`SINGLE_CLIENTS`).
"""

import multiprocessing
import os
import time

from hubo_description import registry
import numpy as np

FK, IK = 0, 1
KIND_NAMES = {FK: 'compute_fk', IK: 'solve_ik'}
LEGS = registry.LEGS
FRAMES = ('dh_base', 'base_link')
ANSWERED, REFUSED, LOST = 0, 1, 2     # status per call: success, success=false, no answer
FK_TOL = 1e-12       # [m] and [m/rad]: node FK vs core (same math, different rounding)
ROT_TOL = 1e-9       # rotation matrix from the returned quaternion vs core
IK_SLACK = 1e-12     # [m] on top of the IK tolerance, for rounding of the check
# Reply queue of each client (reliable, keep last). rclpy's default service QoS keeps 10: replies
# were seen lost with it when 8 clients share 2 cores (1 in 10,000 calls, 1 in flight each).
CLIENT_DEPTH = 1000


# Single-client comparison: (name, service type, service), in the order they are printed.
TRIVIAL = '/bench/trivial'
REPLAY_FK, REPLAY_IK = '/bench/replay/compute_fk', '/bench/replay/solve_ik'
SINGLE_SERVICES = (('trivial', 'Trigger', TRIVIAL), ('replay compute_fk', 'ComputeFK', REPLAY_FK),
                   ('replay solve_ik', 'SolveIK', REPLAY_IK),
                   ('compute_fk', 'ComputeFK', registry.COMPUTE_FK),
                   ('solve_ik', 'SolveIK', registry.SOLVE_IK))


def single_requests():
    """The README's requests: {'compute_fk': ComputeFK.Request, 'solve_ik': SolveIK.Request}."""
    from geometry_msgs.msg import PointStamped
    from hubo_interfaces.srv import ComputeFK, SolveIK
    target = PointStamped()
    target.header.frame_id = 'base_link'
    target.point.x, target.point.y, target.point.z = 0.1, -0.15, -1.1
    return {'compute_fk': ComputeFK.Request(leg='left', joint_positions=[0.0, 0.0, 0.0, 0.5,
                                                                         -0.5, 0.0],
                                            frame_id='base_link'),
            'solve_ik': SolveIK.Request(leg='right', target=target, method='')}


def _answer_values(response):
    """The numbers and text of an FK or IK answer (its stamp left out), for comparisons."""
    if hasattr(response, 'jacobian'):
        pose = response.foot_pose
        p, o = pose.pose.position, pose.pose.orientation
        return (response.success, response.message, pose.header.frame_id,
                (p.x, p.y, p.z, o.x, o.y, o.z, o.w), tuple(response.jacobian))
    # The message ends with the solve time, which differs from call to call.
    return (response.success, response.message.rsplit(',', 1)[0],
            tuple(response.joint_positions), response.position_error,
            tuple(tuple(pt.positions) for pt in response.path.points))


# Client executors of the single-client comparison: rclpy's EventsExecutor spun until the
# future completes (what the ``hubo`` CLI does), or a SingleThreadedExecutor spun in
# ``spin_once`` slices (what most rclpy clients do, and the measurement did).
SINGLE_CLIENTS = ('events', 'spin_once')


def _single_client(domain_id, calls, warmup, timeout, queue, client_kind='events'):
    """Body of the single client process: every service of SINGLE_SERVICES, round robin."""
    from hubo_common.ros import SERVICE_QOS
    from hubo_common.services import client_executor, wait_for_future
    from hubo_interfaces.srv import ComputeFK, SolveIK
    import rclpy
    from rclpy.context import Context
    from std_srvs.srv import Trigger

    types = {'Trigger': Trigger, 'ComputeFK': ComputeFK, 'SolveIK': SolveIK}
    requests = single_requests()
    requests.update({'trivial': Trigger.Request(), 'replay compute_fk': requests['compute_fk'],
                     'replay solve_ik': requests['solve_ik']})
    latency = {name: [] for name, _, _ in SINGLE_SERVICES}
    answers, errors = {}, []
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('single_client', context=context)
    if client_kind == 'events':
        executor = client_executor(context)
    else:
        from rclpy.executors import SingleThreadedExecutor
        executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        clients = {name: node.create_client(types[kind], service, qos_profile=SERVICE_QOS)
                   for name, kind, service in SINGLE_SERVICES}
        for name, client in clients.items():
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError(f'service {client.srv_name} not found')
        for i in range(warmup + calls):
            for name, client in clients.items():
                t0 = time.perf_counter()
                future = client.call_async(requests[name])
                done = wait_for_future(executor, future, timeout)
                took = time.perf_counter() - t0
                if not done:
                    client.remove_pending_request(future)
                    errors.append(f'{name}: no answer within {timeout:g} s')
                elif not future.result().success:
                    errors.append(f'{name}: success=false: {future.result().message}')
                elif i >= warmup:
                    latency[name].append(took)
                if done and name != 'trivial' and name not in answers:
                    answers[name] = _answer_values(future.result())
            if len(errors) > 10:
                break
        for kind in ('compute_fk', 'solve_ik'):
            if answers.get(kind) != answers.get(f'replay {kind}'):
                errors.append(f"the replayed {kind} answer differs from the node's")
    except Exception as exc:  # noqa: B902 - reported to the parent, which fails loudly
        errors.append(repr(exc))
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    queue.put({'latency': latency, 'errors': errors})


def single_client_round_trips(calls, domain_id=None, timeout=10.0, warmup=100,
                              client_kind='events'):
    """
    Round trips [s] of one client, one call at a time, to every service of SINGLE_SERVICES.

    ``client_kind``: one of :data:`SINGLE_CLIENTS`, the client's executor.

    ``calls`` measured calls per service after ``warmup`` unmeasured rounds, round robin (so a
    drift of the machine's speed hits every service alike). The services must be up: the
    kinematics node and ``bench/_floor_server.py``. Returns ``{'latency': {name: [s, ...]},
    'errors': [text]}``.
    """
    if domain_id is None:
        domain_id = int(os.environ['ROS_DOMAIN_ID'])
    ctx = multiprocessing.get_context('spawn')
    queue = ctx.Queue()
    proc = ctx.Process(target=_single_client, daemon=True,
                       args=(domain_id, calls, warmup, timeout, queue, client_kind))
    proc.start()
    try:
        return queue.get(timeout=120.0 + (calls + warmup) * len(SINGLE_SERVICES) * 0.05)
    except Exception as exc:  # noqa: B902 - a client that hung or died: reported, not raised
        return {'latency': {name: [] for name, _, _ in SINGLE_SERVICES},
                'errors': [f'single client: {exc!r}']}
    finally:
        proc.join(timeout=10.0)
        if proc.is_alive():
            proc.terminate()
            proc.join(timeout=5.0)


def make_requests(n_calls, rng_seed=0, ik_fraction=0.5):
    """
    Seeded mixed requests: dict of arrays kind (n,), leg (n,), frame (n,), data (n, 6).

    data is q (6) [rad] for FK, and the target (3) [m] in the request frame (then 3 zeros) for IK.
    IK targets the core does not solve are replaced by others (there are very few).
    """
    from hubo_description import frames
    from hubo_description.model import load_model
    from hubo_kinematics import ik
    from hubo_kinematics.exceptions import KinematicsError
    from hubo_kinematics.kinematics import foot_position
    from hubo_kinematics.workspace import sample_joint_space

    model = load_model()
    rng = np.random.default_rng(rng_seed)
    kind = (rng.random(n_calls) < ik_fraction).astype(int)
    leg = rng.integers(0, 2, n_calls)
    frame = rng.integers(0, 2, n_calls)
    data = np.zeros((n_calls, 6))
    for li, name in enumerate(LEGS):
        rows = np.nonzero(leg == li)[0]
        data[rows] = sample_joint_space(name, rows.size, rng)
        for i in rows[kind[rows] == IK]:
            while True:
                target = foot_position(model.leg(name), data[i])
                try:
                    ik.solve_ik(name, target, model=model, timeout=5.0)
                    break
                except KinematicsError:
                    data[i] = sample_joint_space(name, 1, rng)[0]
            data[i, :3] = frames.point_from_dh_base(target, FRAMES[frame[i]], model)
            data[i, 3:] = 0.0
    return {'kind': kind, 'leg': leg, 'frame': frame, 'data': data}


def _split(requests, index, clients):
    return {key: value[index::clients] for key, value in requests.items()}


def _client(index, requests, domain_id, timeout, window, barrier, queue):
    """Body of one client process: call every request, return statuses, latencies, answers."""
    from geometry_msgs.msg import PointStamped
    from hubo_interfaces.srv import ComputeFK, SolveIK
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    n = len(requests['kind'])
    status = np.full(n, LOST)
    latency = np.full(n, np.nan)
    answer = np.full((n, 25), np.nan)     # FK: p(3) quat(4) J(18); IK: q(6) error(1)
    messages = {}
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node(f'load_client_{index}', context=context)
    if os.environ.get('HUBO_LOAD_CLIENT_EXECUTOR', 'events') == 'single':
        from rclpy.executors import SingleThreadedExecutor
        executor = SingleThreadedExecutor(context=context)
    else:
        executor = EventsExecutor(context=context)
    executor.add_node(node)
    error = None
    try:
        depth = int(os.environ.get('HUBO_LOAD_CLIENT_DEPTH', CLIENT_DEPTH))   # 0: rclpy's
        kw = {'qos_profile': QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                                        history=HistoryPolicy.KEEP_LAST)} if depth else {}
        clients = {FK: node.create_client(ComputeFK, registry.COMPUTE_FK, **kw),
                   IK: node.create_client(SolveIK, registry.SOLVE_IK, **kw)}
        for client in clients.values():
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError(f'client {index}: service {client.srv_name} not found')
        built = []
        for kind, leg, frame, data in zip(requests['kind'], requests['leg'], requests['frame'],
                                          requests['data']):
            if kind == FK:
                built.append(ComputeFK.Request(leg=LEGS[leg], frame_id=FRAMES[frame],
                                               joint_positions=data.tolist()))
            else:
                target = PointStamped()
                target.header.frame_id = FRAMES[frame]
                target.point.x, target.point.y, target.point.z = (float(v) for v in data[:3])
                built.append(SolveIK.Request(leg=LEGS[leg], target=target))
        barrier.wait(timeout=120.0)
        t_begin = time.perf_counter()
        pending, sent = {}, 0
        while sent < n or pending:
            while len(pending) < window and sent < n:
                kind = int(requests['kind'][sent])
                pending[sent] = (clients[kind].call_async(built[sent]), time.perf_counter())
                sent += 1
            executor.spin_once(timeout_sec=0.01)
            now = time.perf_counter()
            for i, (future, t0) in list(pending.items()):
                if future.done():
                    response = future.result()
                    latency[i] = now - t0
                    status[i] = ANSWERED if response.success else REFUSED
                    if not response.success:
                        messages[i] = response.message
                    elif requests['kind'][i] == FK:
                        pose = response.foot_pose.pose
                        p, o = pose.position, pose.orientation
                        answer[i, :7] = (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
                        answer[i, 7:] = response.jacobian if len(response.jacobian) == 18 \
                            else np.nan
                    elif len(response.joint_positions) == 6:
                        answer[i, :6] = response.joint_positions
                        answer[i, 6] = response.position_error
                    del pending[i]
                elif now - t0 > timeout:
                    kind = int(requests['kind'][i])
                    if hasattr(clients[kind], 'remove_pending_request'):
                        clients[kind].remove_pending_request(future)
                    del pending[i]
        wall = time.perf_counter() - t_begin
    except Exception as exc:  # noqa: B902 - reported to the parent, which fails loudly
        error, wall = repr(exc), float('nan')
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    queue.put({'index': index, 'status': status, 'latency': latency, 'answer': answer,
               'messages': messages, 'wall': wall, 'error': error})


def run_load(requests, clients=8, domain_id=None, timeout=10.0, window=1, node_pid=None):
    """
    Run the requests from ``clients`` processes against a running kinematics node.

    Returns dict: status (n,), latency (n,) [s], answer (n, 25), messages {i: text}, wall [s]
    (longest client), errors [text], node_cpu [% of one core] when ``node_pid`` is given.
    Entries are in the order of ``requests``.
    """
    if domain_id is None:
        domain_id = int(os.environ['ROS_DOMAIN_ID'])
    ctx = multiprocessing.get_context('spawn')
    barrier = ctx.Barrier(clients + 1)
    queue = ctx.Queue()
    procs = [ctx.Process(target=_client, daemon=True, args=(
        i, _split(requests, i, clients), domain_id, timeout, window, barrier, queue))
        for i in range(clients)]
    for p in procs:
        p.start()
    n = len(requests['kind'])
    out = {'status': np.full(n, LOST), 'latency': np.full(n, np.nan),
           'answer': np.full((n, 25), np.nan), 'messages': {}, 'errors': [], 'wall': 0.0}
    node = None
    try:
        barrier.wait(timeout=180.0)
        if node_pid is not None:
            import psutil
            node = psutil.Process(node_pid)
            cpu0, t0 = node.cpu_times(), time.perf_counter()
        deadline = time.monotonic() + 60.0 + timeout * n / clients / window
        for _ in procs:
            part = queue.get(timeout=max(1.0, deadline - time.monotonic()))
            rows = np.arange(part['index'], n, clients)
            for key in ('status', 'latency', 'answer'):
                out[key][rows] = part[key]
            out['messages'].update({int(rows[i]): m for i, m in part['messages'].items()})
            out['wall'] = max(out['wall'], part['wall'])
            if part['error']:
                out['errors'].append(part['error'])
        if node is not None:
            cpu1 = node.cpu_times()
            out['node_cpu'] = 100.0 * (cpu1.user + cpu1.system - cpu0.user - cpu0.system) / (
                time.perf_counter() - t0)
    except Exception as exc:  # noqa: B902 - a client that hung or died: reported, not raised
        out['errors'].append(f'collecting results: {exc!r}')
    finally:
        for p in procs:
            p.join(timeout=10.0)
            if p.is_alive():
                p.terminate()
                p.join(timeout=5.0)
    return out


def check(requests, result):
    """
    Compare every answer with the core; return a dict of counts and the first few failures.

    Keys: calls, answered, refused, lost, wrong (answered but not equal to the core), and per
    kind the same; failures: list of (index, text).
    """
    from hubo_description import frames
    from hubo_description.model import load_model
    from hubo_kinematics import ik
    from hubo_kinematics.kinematics import foot_position, forward_kinematics, position_jacobian

    model = load_model()
    kind, status, answer = requests['kind'], result['status'], result['answer']
    wrong = np.zeros(len(kind), bool)
    failures = []
    for i in np.nonzero(status == ANSWERED)[0]:
        leg, frame = model.leg(LEGS[requests['leg'][i]]), FRAMES[requests['frame'][i]]
        a = answer[i]
        if kind[i] == FK:
            q = requests['data'][i]
            T = frames.transform_from_dh_base(forward_kinematics(leg, q), frame, model)
            J = frames.jacobian_from_dh_base(position_jacobian(leg, q), frame, model)
            R = frames.matrix_from_quaternion(a[3:7])
            d = max(np.max(np.abs(a[:3] - T[:3, 3])), np.max(np.abs(a[7:] - J.reshape(-1))))
            dr = np.max(np.abs(R - T[:3, :3]))
            bad = not (d <= FK_TOL and dr <= ROT_TOL)
            text = f'FK differs from the core by {d:.1e} (rotation {dr:.1e})'
        else:
            target = frames.point_to_dh_base(requests['data'][i, :3], frame, model)
            q = a[:6]
            err = float(np.linalg.norm(foot_position(leg, q) - target)) \
                if np.all(np.isfinite(q)) else np.inf
            bad = not (err <= ik.DEFAULT_TOL + IK_SLACK and bool(leg.within_limits(q)))
            text = f'FK of the IK answer is {err:.2e} m from the target (limits ' \
                   f'{"ok" if np.all(np.isfinite(q)) and leg.within_limits(q) else "violated"})'
        if bad:
            wrong[i] = True
            if len(failures) < 10:
                failures.append((int(i), text))
    for i in np.nonzero(status == REFUSED)[0][:10]:
        failures.append((int(i), 'refused: ' + result['messages'].get(int(i), '')))
    out = {'failures': failures}
    for name, rows in (('all', np.ones(len(kind), bool)), ('compute_fk', kind == FK),
                       ('solve_ik', kind == IK)):
        out[name] = {'calls': int(rows.sum()),
                     'answered': int(np.sum(rows & (status == ANSWERED))),
                     'refused': int(np.sum(rows & (status == REFUSED))),
                     'lost': int(np.sum(rows & (status == LOST))),
                     'wrong': int(np.sum(rows & wrong))}
        lat = result['latency'][rows & (status != LOST)] * 1e3
        out[name].update({'p50_ms': float(np.percentile(lat, 50)) if lat.size else np.nan,
                          'p99_ms': float(np.percentile(lat, 99)) if lat.size else np.nan,
                          'max_ms': float(lat.max()) if lat.size else np.nan})
    return out
