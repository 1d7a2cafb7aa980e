"""
Calling a service: the one helper every client of the suite uses (the CLIs, the bringup, tests).

A call waits for the service to appear, sends the request and spins until the answer comes,
each within a time budget; running out of either raises :class:`ServiceUnavailable`.
"""

import os
import time

import rclpy

from .ros import SERVICE_QOS, SPIN_PERIOD_S

# [s] spin_once slice while the service is not yet discovered, and of rclpy's own executors
# while an answer is awaited.
SPIN_SLICE_S = 0.05


class ServiceUnavailable(TimeoutError):
    """The service did not appear, or did not answer, in time."""


def client_executor(context=None):
    """
    Return the executor for a service client: rclpy's EventsExecutor.

    It takes a response in C++: 0.1 ms less per round trip than the SingleThreadedExecutor
    for a ComputeFK answer here (``bench/load_services --single`` uses it, as ``hubo`` does).
    """
    from rclpy.experimental import EventsExecutor
    return EventsExecutor(context=context)


def wait_for_future(executor, future, timeout):
    """
    Spin ``executor`` until ``future`` is done or ``timeout`` [s] passed; tell whether it is done.

    The EventsExecutor's ``spin_until_future_complete`` returns the moment the future completes
    and leaves nothing behind; rclpy's own executors are spun in ``spin_once`` slices instead
    (their ``spin_until_future_complete`` leaves a done callback behind per call).
    """
    deadline = time.monotonic() + timeout
    events = not isinstance(executor, rclpy.executors.Executor)
    while not future.done():
        left = deadline - time.monotonic()
        if left <= 0.0:
            break
        if events:
            executor.spin_until_future_complete(future, timeout_sec=min(left, SPIN_PERIOD_S))
        else:
            executor.spin_once(timeout_sec=min(left, SPIN_SLICE_S))
    return future.done()


def call(client, request, executor, wait_timeout, call_timeout=None):
    """
    Call ``client``'s service once with ``request``, spinning ``executor``; return the response.

    Waits up to ``wait_timeout`` [s] for the service and then up to ``call_timeout`` [s] for the
    answer (None: what is left of ``wait_timeout``, one budget for both); raises
    :class:`ServiceUnavailable` (with the service name and the domain) when one runs out. A
    refused request is not an exception: the response says so.
    """
    name = client.srv_name
    deadline = time.monotonic() + wait_timeout
    while not client.service_is_ready():
        if time.monotonic() > deadline:
            raise ServiceUnavailable(
                f'service {name} not available after {wait_timeout:g} s: is the node running '
                f'(ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")})?')
        executor.spin_once(timeout_sec=SPIN_SLICE_S)
    if call_timeout is None:
        call_timeout = max(0.0, deadline - time.monotonic())
    future = client.call_async(request)
    if not wait_for_future(executor, future, call_timeout):
        client.remove_pending_request(future)
        raise ServiceUnavailable(f'service {name} did not answer within {call_timeout:g} s')
    return future.result()


def call_service(srv_type, name, request, wait_timeout=10.0, call_timeout=30.0):
    """
    Call service ``name`` once from a short-lived node of its own; return the response.

    For a command-line tool: rclpy is initialised and shut down around the call. Raises
    :class:`ServiceUnavailable` as :func:`call`.
    """
    rclpy.init()
    node = rclpy.create_node(f'hubo_cli_{os.getpid()}')
    executor = client_executor()
    executor.add_node(node)
    try:
        client = node.create_client(srv_type, name, qos_profile=SERVICE_QOS)
        return call(client, request, executor, wait_timeout, call_timeout)
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
