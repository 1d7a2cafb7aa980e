"""
The web server on a fake suite, as a process: the page and its files, the JSON API, errors.

NiceGUI serves one app per process, so each test module runs its dashboard as
``python -m hubo_dashboard.testing`` (:func:`~hubo_dashboard.testing.fake_dashboard`).
"""

import json
import re
import urllib.error
import urllib.request

from hubo_common.testing import wait_for
from hubo_dashboard.settings import page_answers
from hubo_dashboard.testing import fake_dashboard, FAKE_Q, post_json
from hubo_description.urdf import robot_urdf
import pytest


@pytest.fixture(scope='module')
def dashboard():
    with fake_dashboard(args=['--urdf-after', '4']) as proc:
        yield proc.url
    assert 'Traceback' not in proc.output, proc.output


def get(url):
    with urllib.request.urlopen(url, timeout=10) as reply:
        body = reply.read()
        kind = reply.headers.get('Content-Type')
        textual = any(t in kind for t in ('text', 'json', 'xml'))
        return reply.status, kind, body.decode() if textual else body


def test_the_urdf_route_waits_for_the_description(dashboard):
    with pytest.raises(urllib.error.HTTPError) as info:      # up in < 4 s: not known yet
        get(dashboard + 'api/urdf')
    assert info.value.code == 503
    assert wait_for(lambda: page_answers(dashboard + 'api/urdf'), 20.0, period=0.2)
    assert get(dashboard + 'api/urdf')[2] == robot_urdf()


def test_the_page_and_every_file_it_loads_come_from_this_server(dashboard):
    status, kind, page = get(dashboard)
    assert status == 200 and kind.startswith('text/html')
    assert 'HUBO FX-1' in page
    # Every script, style, module and font the page names is a path of this server: no CDN.
    urls = set(re.findall(r'(?:src|href)="([^"]+)"', page))
    urls |= set(re.findall(r'"(/_nicegui/[^"]+)"', page))
    urls |= set(re.findall(r'url\("?([^")]+)"?\)', page))
    assert len(urls) > 10
    external = [u for u in urls if re.match(r'(https?:)?//', u)]
    assert external == []
    for url in sorted(u for u in urls if not u.endswith('/')):
        assert get(dashboard.rstrip('/') + url)[0] == 200, url


def test_calls_answer_and_bad_input_is_refused_before_sending(dashboard):
    base = dashboard + 'api/'
    status, body = post_json(base + 'fk', {'leg': 'left', 'joints_deg': [0, 0, 0, 30, -30, 0]})
    assert status == 200 and body['ok'] and body['message'].startswith('fake fk #')
    sent = int(body['message'].split('#')[1])
    status, body = post_json(base + 'fk', {'leg': 'left', 'joints_deg': [0, 0, 'x', 0, 0, 0]})
    assert status == 400 and body['error'] == "joint 3: 'x' is not a number"
    status, body = post_json(base + 'fk', {'leg': 'left', 'joints_deg': [0] * 6})
    assert body['message'] == f'fake fk #{sent + 1}'            # the refused one was not sent
    assert post_json(base + 'fk', b'{not json')[0] == 400
    assert post_json(base + 'fk', b'')[0] == 400
    assert post_json(base + 'fk', b'[' * 20000)[0] == 400     # too big
    status, body = post_json(base + 'ik', {'leg': 'left', 'x': 0, 'y': 0, 'z': -1})
    assert status == 500 and 'solver exploded' in body['error']
    assert post_json(base + 'nothing', {})[0] == 404


def test_the_live_route_has_the_latest_state_and_decimated_windows(dashboard):
    body = json.loads(get(dashboard + 'api/live')[2])
    assert body['joints']['positions'] == pytest.approx(FAKE_Q)
    assert body['joints_age'] < 1.0
    t = body['torques']['t']
    assert 20 < len(t) <= 5.0 * 50 + 1                 # at most 50 a second for 5 s
    assert min(b - a for a, b in zip(t, t[1:])) >= 0.02 - 1e-6
