"""The dashboard node as a process beside the kinematics node: its page talks to the suite."""

import json
import time
import urllib.request

from hubo_common.ros import STREAM_QOS
from hubo_common.testing import client_node, node_process, wait_for
from hubo_dashboard.settings import page_answers
from hubo_dashboard.testing import free_port, post_json
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pytest
from sensor_msgs.msg import JointState

MODEL = load_model()


@pytest.fixture(scope='module')
def dashboard():
    port = free_port()
    url = f'http://127.0.0.1:{port}/'
    with node_process('hubo_kinematics.node') as kinematics, \
            node_process('hubo_dashboard.node', ros_args=['-p', f'port:={port}']) as node:
        # Up: the page answers and has the URDF the kinematics node latched.
        assert wait_for(lambda: page_answers(url + 'api/urdf', timeout=2.0), 40.0,
                        period=0.2), 'dashboard did not come up'
        yield url
        assert node.poll() is None and kinematics.poll() is None
    assert 'Traceback' not in node.output, node.output
    assert f'dashboard at {url}' in node.output


def test_the_page_shows_the_suites_urdf(dashboard):
    with urllib.request.urlopen(dashboard + 'api/urdf', timeout=5) as reply:
        assert reply.read().decode() == robot_urdf()


def test_fk_panel_calls_compute_fk(dashboard):
    q_deg = [5.0, -3.0, -20.0, 40.0, -20.0, 2.0]
    status, body = post_json(dashboard + 'api/fk', {'leg': 'left', 'joints_deg': q_deg,
                                                    'frame': 'base_link'})
    assert status == 200 and body['ok'], body
    T = frames.transform_from_dh_base(forward_kinematics('left', np.radians(q_deg)),
                                      registry.FRAME_BASE_LINK)
    np.testing.assert_allclose(body['position'], T[:3, 3], atol=1e-12)
    assert body['frame'] == 'base_link'


def test_ik_panel_calls_solve_ik_and_refusals_read_as_the_service_words_them(dashboard):
    status, body = post_json(dashboard + 'api/ik', {'leg': 'right', 'x': '0.1', 'y': '-0.15',
                                                    'z': '-1.1', 'frame': 'base_link'})
    assert status == 200 and body['ok'] and body['position_error'] < 1e-3, body
    assert len(body['joints_deg']) == 6
    status, body = post_json(dashboard + 'api/ik', {'leg': 'right', 'x': 0, 'y': 0, 'z': -4.0})
    assert status == 200 and not body['ok'] and body['message']     # out of reach: the node's


def test_bad_input_is_refused_on_the_server(dashboard):
    request = {'leg': 'left', 'joints_deg': [0, 0, 'NaN', 0, 0, 0]}
    status, body = post_json(dashboard + 'api/fk', request)
    assert status == 400 and 'joint 3' in body['error']


def test_a_missing_service_is_a_clear_answer(dashboard):
    status, body = post_json(dashboard + 'api/play', {'motion': 'walk', 'loop': True, 'speed': 1})
    assert status == 200 and not body['ok']
    assert '/hubo/play_motion is not available' in body['message']


def live(url):
    with urllib.request.urlopen(url + 'api/live', timeout=5) as reply:
        return json.loads(reply.read())


def test_the_page_gets_the_streams_the_node_subscribes(dashboard):
    names = list(MODEL.joint_names)
    with client_node('dashboard_test_publisher') as (node, executor):
        pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
        torques = node.create_publisher(JointState, registry.JOINT_TORQUES, STREAM_QOS)
        assert wait_for(lambda: pub.get_subscription_count() > 0, 20.0,
                        spin=lambda: executor.spin_once(timeout_sec=0.05))
        start = time.monotonic()
        while time.monotonic() - start < 2.0:               # 2 s at 200 Hz
            msg = JointState(name=names, position=[0.01 * j for j in range(12)],
                             effort=[float(j) for j in range(12)])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 10 ** 9)
            pub.publish(msg)
            torques.publish(msg)
            time.sleep(0.005)
    seen = live(dashboard)
    assert seen['joints']['names'] == names and seen['joints_age'] < 5.0
    assert seen['joints']['positions'] == pytest.approx([0.01 * j for j in range(12)])
    t, values = seen['torques']['t'], seen['torques']['values']
    assert values and values[-1] == [float(j) for j in range(12)]
    # Read at most 50 a second (the rate gate before the reader): about 100 of the 400 sent.
    assert 20 <= len(t) <= 2.0 * 50 + 2 and min(b - a for a, b in zip(t, t[1:])) >= 0.02 - 1e-6
