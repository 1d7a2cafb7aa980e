"""
The dashboard's web server: NiceGUI's page (:mod:`hubo_dashboard.page`) and a JSON API.

No ROS: the node hands it a ``backend`` (``latest()``, ``update(since)``, ``urdf()``) and its
``calls``,
tests hand it fakes. NiceGUI is mounted in a FastAPI app (``ui.run_with``), served by uvicorn
in a background thread on a socket bound here, so that ``port`` 0 gives any free port and a
port in use fails at once with the reason. NiceGUI keeps one app per process: one
:class:`DashboardServer` per process.

Routes besides the page (for scripts and tests; the page itself does not need them):
  GET  /api/urdf           the robot description (``backend.urdf()``; 503 until known)
  GET  /api/live           what a new tab gets first: the latest joint state, the windows
  POST /api/fk, /api/ik, /api/play, /api/disturb
                           a JSON object in, ``calls.<name>(payload)`` -> a JSON object out;
                           :class:`~hubo_dashboard.inputs.InputError`: 400 with ``error``
"""

import importlib
import socket
import threading
import time

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, Response
from nicegui import run, ui
import uvicorn

from .inputs import InputError
from .page import DashboardPage

POST_ROUTES = ('fk', 'ik', 'play', 'disturb')
MAX_BODY = 16384                        # [bytes] of a request body: the panels send < 1 kB
START_TIMEOUT_S = 30.0
# A tab whose browser stalls (a busy machine drawing in software) keeps its page this long and
# reconnects to it; NiceGUI's default of 3 s made such a tab reload. It also sets the socket's
# ping interval (0.8 of it) and timeout (0.4 of it).
RECONNECT_TIMEOUT_S = 10.0


def _api(app, backend, calls):
    @app.get('/api/urdf')
    def urdf():
        text = backend.urdf()
        if text is None:
            return JSONResponse({'error': 'no /robot_description received yet'}, 503)
        return Response(text, media_type='application/xml')

    @app.get('/api/live')
    def live():
        return backend.update({})[0]

    @app.post('/api/{name}')
    async def call(name: str, request: Request):
        if name not in POST_ROUTES:
            return JSONResponse({'error': f'no such call: {name}'}, 404)
        body = await request.body()
        if not 0 < len(body) <= MAX_BODY:
            return JSONResponse({'error': f'a JSON body of 1 to {MAX_BODY} bytes is needed'},
                                400)
        try:
            payload = await request.json()
        except ValueError:
            return JSONResponse({'error': 'the body is not JSON'}, 400)
        try:
            return await run.io_bound(getattr(calls, name), payload)
        except InputError as exc:
            return JSONResponse({'error': str(exc)}, 400)
        except Exception as exc:  # noqa: B902 - the caller gets the error, the server lives
            return JSONResponse({'error': f'{exc.__class__.__name__}: {exc}'}, 500)


class DashboardServer:
    """The dashboard at ``http://host:port``; :meth:`start` serves it in a thread."""

    def __init__(self, host, port, backend, calls, periods=(0.04, 1.0 / 30.0, 0.04),
                 window_s=5.0):
        """
        Bind ``host``:``port`` (0: any free port); OSError if that cannot be done.

        ``periods`` [s]: of the live table, the 3D view and the figures of each tab
        (:class:`~hubo_dashboard.page.DashboardPage`); the figures hold ``window_s`` [s].
        """
        family = socket.AF_INET6 if ':' in host else socket.AF_INET
        self._socket = socket.socket(family, socket.SOCK_STREAM)
        self._socket.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self._socket.bind((host, port))
        except OSError:
            self._socket.close()
            raise
        self.host, self.port = host, self._socket.getsockname()[1]
        app = FastAPI()
        _api(app, backend, calls)
        ui.run_with(app, root=lambda: DashboardPage(backend, calls, periods, window_s),
                    title='HUBO FX-1 dashboard', show_welcome_message=False,
                    reconnect_timeout=RECONNECT_TIMEOUT_S)
        # Compressing a few hundred bytes 25 times a second per tab costs more than it saves
        # on loopback.
        self._server = uvicorn.Server(uvicorn.Config(app, log_level='warning', ws='wsproto',
                                                     ws_per_message_deflate=False,
                                                     lifespan='on'))
        self._thread = None

    @property
    def url(self):
        """Return the page's address."""
        host = f'[{self.host}]' if ':' in self.host else self.host
        return f'http://{host}:{self.port}/'

    def start(self):
        """Serve in a background thread; RuntimeError if the server did not come up."""
        # The 3D view's model needs pinocchio (a second to import): not at the node's start,
        # and not on the page's event loop when the first tab opens.
        threading.Thread(target=importlib.import_module, args=('hubo_dashboard.view',),
                         name='hubo_dashboard_import', daemon=True).start()
        self._thread = threading.Thread(target=self._server.run,
                                        kwargs={'sockets': [self._socket]},
                                        name='hubo_dashboard_http', daemon=True)
        self._thread.start()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError(f'the dashboard server did not start on {self.url}')
            time.sleep(0.02)
        return self

    def stop(self):
        """Close the tabs' connections (they reconnect later) and stop serving."""
        self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self._socket.close()
