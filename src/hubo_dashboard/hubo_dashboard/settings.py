"""
The dashboard node's parameters, and the page's address they give (pure Python, no ROS).

>>> page_url({'host': '127.0.0.1', 'port': 8080})
'http://127.0.0.1:8080/'
"""

from hubo_common.params import defaults, DOUBLE, INTEGER, ParamSpec, STRING

SPECS = (
    ParamSpec('host', STRING, 'address to serve the page on (127.0.0.1: this machine only)',
              default='127.0.0.1', read_only=True),
    ParamSpec('port', INTEGER, 'TCP port of the page (0: any free port, printed)', 0, 65535,
              default=8080, read_only=True),
    ParamSpec('update_rate', DOUBLE, 'updates per second of the live joint and foot table [Hz]',
              1.0, 60.0, default=25.0, read_only=True),
    ParamSpec('view_rate', DOUBLE, 'most frames per second the 3D view draws [Hz] (the browser '
              'waits 1/view_rate after each of its animation frames: it draws fewer)', 1.0, 60.0,
              default=30.0, read_only=True),
    ParamSpec('figure_rate', DOUBLE, 'redraws per second of the torque and vibration figures '
              '[Hz]', 0.5, 60.0, default=25.0, read_only=True),
    ParamSpec('window', DOUBLE, 'seconds of torque and vibration history on the page [s]', 1.0,
              60.0, default=5.0, read_only=True),
    ParamSpec('call_timeout', DOUBLE, 'longest wait for a service answer [s]', 0.1, 60.0,
              default=10.0, read_only=True),
)
"""The node's parameters, in declaration order."""

STAMP_ROW = 'stamp [s]'
"""The live table's row of the shown joint state's stamp: how far behind the suite a tab is."""


def page_url(values=None):
    """Return the page's address for parameter ``values`` (missing ones: the defaults)."""
    values = {**defaults(SPECS), **(values or {})}
    return f'http://{values["host"]}:{values["port"]}/'


def page_answers(url, timeout=0.5):
    """Tell whether ``url`` answers HTTP 200 now (a refused connection returns at once)."""
    import urllib.error
    import urllib.request
    try:
        with urllib.request.urlopen(url, timeout=timeout) as reply:
            return reply.status == 200
    except (OSError, urllib.error.HTTPError):
        return False
