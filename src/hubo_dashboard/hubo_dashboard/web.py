"""
The dashboard's web server: the page, a JSON API and a server-sent event stream.

Pure Python (the standard library's threading HTTP server), no ROS: the node hands it a
``backend`` with the calls below, and tests hand it a fake one. One thread per connection, so
that any number of tabs can be open; each tab's ``/events`` stream is its own thread.

Routes:
  GET  /                   the page (``static/index.html``)
  GET  /static/<file>      its script and style (files of ``static/`` only)
  GET  /api/urdf           the robot description (``backend.urdf()``; 503 until known)
  GET  /events             ``text/event-stream``: one ``data: {json}`` event per update period
                           with what is new (``backend.update(since)``, see ``live.LiveState``)
  POST /api/fk, /api/ik, /api/play, /api/disturb
                           a JSON object in, ``calls.<name>(payload)`` -> a JSON object out;
                           :class:`~hubo_dashboard.inputs.InputError`: 400 with ``error``
"""

import http.server
import json
from pathlib import Path
import threading
import time

from .inputs import InputError

STATIC_DIR = Path(__file__).resolve().parent / 'static'
CONTENT_TYPES = {'.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
                 '.css': 'text/css; charset=utf-8'}
MAX_BODY = 16384                       # [bytes] of a request body: the panels send < 1 kB
POST_ROUTES = ('fk', 'ik', 'play', 'disturb')


class _Handler(http.server.BaseHTTPRequestHandler):
    server_version = 'hubo_dashboard'
    protocol_version = 'HTTP/1.1'

    def log_message(self, fmt, *args):           # the node logs what matters
        pass

    def _send(self, code, body, content_type='application/json'):
        data = body if isinstance(body, bytes) else body.encode()
        self.send_response(code)
        self.send_header('Content-Type', content_type)
        self.send_header('Content-Length', str(len(data)))
        self.send_header('Cache-Control', 'no-store')
        self.send_header('Connection', 'close')
        self.end_headers()
        self.close_connection = True
        self.wfile.write(data)

    def _json(self, code, obj):
        self._send(code, json.dumps(obj, allow_nan=False))

    def do_GET(self):                            # noqa: N802 - http.server's name
        path = self.path.split('?', 1)[0]
        if path in ('/', '/index.html'):
            return self._static('index.html')
        if path.startswith('/static/'):
            return self._static(path[len('/static/'):])
        if path == '/api/urdf':
            text = self.server.backend.urdf()
            if text is None:
                return self._json(503, {'error': 'no /robot_description received yet'})
            return self._send(200, text, 'application/xml; charset=utf-8')
        if path == '/events':
            return self._events()
        self._json(404, {'error': f'no such page: {path}'})

    def _static(self, name):
        files = {p.name: p for p in STATIC_DIR.iterdir() if p.is_file()}
        if name not in files:                    # no paths: only the files of static/
            return self._json(404, {'error': f'no such file: {name}'})
        content_type = CONTENT_TYPES.get(files[name].suffix, 'application/octet-stream')
        self._send(200, files[name].read_bytes(), content_type)

    def _events(self):
        self.send_response(200)
        self.send_header('Content-Type', 'text/event-stream')
        self.send_header('Cache-Control', 'no-store')
        self.send_header('Connection', 'close')
        self.end_headers()
        self.close_connection = True
        since, period = {}, self.server.update_period
        next_t = time.monotonic()
        try:
            # retry: the browser reconnects by itself 1 s after the stream ends (a restart).
            self.wfile.write(b'retry: 1000\n\n')
            while not self.server.stopping.is_set():
                update, since = self.server.backend.update(since)
                self.wfile.write(b'data: ' + json.dumps(update).encode() + b'\n\n')
                self.wfile.flush()
                next_t += period
                self.server.stopping.wait(max(0.0, next_t - time.monotonic()))
        except (BrokenPipeError, ConnectionResetError):
            pass                                 # the tab was closed

    def do_POST(self):                           # noqa: N802 - http.server's name
        name = self.path.split('?', 1)[0].removeprefix('/api/')
        if name not in POST_ROUTES:
            return self._json(404, {'error': f'no such call: {self.path}'})
        try:
            length = int(self.headers.get('Content-Length', '0'))
        except ValueError:
            length = -1
        if not 0 < length <= MAX_BODY:
            return self._json(400, {'error': f'a JSON body of 1 to {MAX_BODY} bytes is needed'})
        try:
            payload = json.loads(self.rfile.read(length))
        except ValueError:
            return self._json(400, {'error': 'the body is not JSON'})
        try:
            result = getattr(self.server.calls, name)(payload)
        except InputError as exc:
            return self._json(400, {'error': str(exc)})
        except Exception as exc:  # noqa: B902 - the page gets the error, the server lives
            return self._json(500, {'error': f'{exc.__class__.__name__}: {exc}'})
        self._json(200, result)


class DashboardServer(http.server.ThreadingHTTPServer):
    """The dashboard at ``http://host:port``, serving ``backend``; :meth:`start` runs it."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, host, port, backend, update_period=0.05, calls=None):
        """
        Bind ``host``:``port`` (port 0: any free one); updates every ``update_period`` s.

        ``backend`` gives ``update`` and ``urdf``; ``calls`` (default: ``backend``) the POST
        routes' ``fk``, ``ik``, ``play`` and ``disturb``.
        """
        super().__init__((host, port), _Handler)
        self.backend, self.update_period = backend, float(update_period)
        self.calls = backend if calls is None else calls
        self.stopping = threading.Event()
        self._thread = None

    @property
    def url(self):
        """Return the page's address."""
        host, port = self.server_address[:2]
        return f'http://{host}:{port}/'

    def start(self):
        """Serve in a background thread."""
        self._thread = threading.Thread(target=self.serve_forever, kwargs={'poll_interval': 0.2},
                                        name='hubo_dashboard_http', daemon=True)
        self._thread.start()
        return self

    def stop(self):
        """End the event streams and stop serving."""
        self.stopping.set()
        self.shutdown()
        self.server_close()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
