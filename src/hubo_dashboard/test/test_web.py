"""The web server with a fake backend: pages, calls, errors and the event stream."""

import json
import threading
import time
import urllib.error
import urllib.request

from hubo_common.testing import wait_for
from hubo_dashboard.inputs import fk_request
from hubo_dashboard.live import LiveState
from hubo_dashboard.testing import post_json
from hubo_dashboard.web import DashboardServer
import pytest


class FakeBackend:
    def __init__(self):
        self.live, self.sent, self.description = LiveState(), [], None

    def update(self, since):
        return self.live.update(since)

    def urdf(self):
        return self.description

    def fk(self, payload):
        leg, q, frame = fk_request(payload)        # InputError before anything is "sent"
        self.sent.append((leg, q, frame))
        return {'ok': True, 'message': 'fake', 'position': [0.0, 0.0, -1.0]}

    def ik(self, payload):
        raise RuntimeError('solver exploded')

    play = disturb = ik


@pytest.fixture
def server():
    backend = FakeBackend()
    srv = DashboardServer('127.0.0.1', 0, backend, update_period=0.02).start()
    yield srv, backend
    srv.stop()


def get(url):
    with urllib.request.urlopen(url, timeout=5) as reply:
        return reply.status, reply.headers.get('Content-Type'), reply.read().decode()


def test_the_page_and_its_files_are_served_locally(server):
    srv, _ = server
    assert srv.url.startswith('http://127.0.0.1:')
    status, kind, page = get(srv.url)
    assert status == 200 and kind.startswith('text/html')
    for name in ('/static/app.js', '/static/style.css'):
        assert name in page
        assert get(srv.url.rstrip('/') + name)[0] == 200
    assert 'http' not in page.replace(srv.url, '').lower().replace('http-equiv', '')
    for bad in ('/static/../web.py', '/static/%2e%2e/web.py', '/nothing'):
        with pytest.raises(urllib.error.HTTPError) as info:
            get(srv.url.rstrip('/') + bad)
        assert info.value.code == 404


def test_calls_answer_and_bad_input_is_refused_before_sending(server):
    srv, backend = server
    base = srv.url + 'api/'
    status, body = post_json(base + 'fk', {'leg': 'left', 'joints_deg': [0, 0, 0, 30, -30, 0]})
    assert status == 200 and body['ok'] and len(backend.sent) == 1
    status, body = post_json(base + 'fk', {'leg': 'left', 'joints_deg': [0, 0, 'x', 0, 0, 0]})
    assert status == 400 and body['error'] == "joint 3: 'x' is not a number"
    assert len(backend.sent) == 1                  # nothing sent
    assert post_json(base + 'fk', b'{not json')[0] == 400
    status, body = post_json(base + 'ik', {'leg': 'left'})
    assert status == 500 and 'solver exploded' in body['error']
    assert post_json(base + 'nothing', {})[0] == 404


def test_the_urdf_route_waits_for_the_description(server):
    srv, backend = server
    with pytest.raises(urllib.error.HTTPError) as info:
        get(srv.url + 'api/urdf')
    assert info.value.code == 503
    backend.description = '<robot name="x"/>'
    assert get(srv.url + 'api/urdf')[2] == '<robot name="x"/>'


def read_events(url, seconds, out):
    with urllib.request.urlopen(url, timeout=5) as reply:
        end = time.monotonic() + seconds
        for line in reply:
            if line.startswith(b'data: '):
                out.append((time.monotonic(), json.loads(line[6:])))
            if time.monotonic() > end:
                break


def test_several_tabs_stream_at_the_update_rate(server):
    srv, backend = server
    backend.live.joint_state(1.0, ['a'], [0.5])
    tabs = [[], [], []]
    threads = [threading.Thread(target=read_events, args=(srv.url + 'events', 1.0, tab))
               for tab in tabs]
    for thread in threads:
        thread.start()
    for k in range(100):
        backend.live.sample('torques', 1.0 + k * 0.01, ['a'], [k])
        time.sleep(0.005)
    for thread in threads:
        thread.join(timeout=5.0)
    for tab in tabs:
        assert len(tab) >= 20, len(tab)            # at least 20 updates a second
        assert tab[0][1]['joints']['positions'] == [0.5]
        times = [t for _, update in tab for t in update['torques']['t']]
        assert times == sorted(set(times))         # each point once, in order


def test_stopping_the_server_ends_the_streams(server):
    srv, _ = server
    got = []
    thread = threading.Thread(target=read_events, args=(srv.url + 'events', 30.0, got))
    thread.start()
    assert wait_for(lambda: got, 5.0), 'no event before the stop'   # the stream is open
    srv.stop()
    thread.join(timeout=5.0)
    assert not thread.is_alive() and got
