"""
The dashboard page in NiceGUI: the report's GUI (section E), one instance per browser tab.

No ROS here: ``backend`` gives the live data (``update(since)`` of
:class:`~hubo_dashboard.live.LiveState`, ``urdf()``), ``calls`` the suite's services
(:class:`~hubo_dashboard.calls.SuiteCalls`: ``fk``, ``ik``, ``play``, ``disturb``; they block
until the answer, so they run in NiceGUI's I/O threads, never on its event loop). Every field
is sent as typed: ``calls`` validates it on the server (:mod:`hubo_dashboard.inputs`).

What NiceGUI gives and this module does not write: the server and its websocket, a tab's
reconnection (and reload after a dashboard restart), the Quasar widgets, the ECharts figure
(the torques of both legs and the hip vibration, redrawn from the window at each update) and
the three.js scene (the bodies of :class:`~hubo_dashboard.view.RobotView` as nested groups).
Test hooks: each text box's ``<input>`` has an ``id`` (Quasar's ``for``), other elements a
``hubo-*`` class.
"""

import collections
import contextlib
import html
import math

from hubo_description import registry
from hubo_description.model import load_model
from nicegui import run, ui

from .inputs import InputError
from .settings import STAMP_ROW

LEG_COLORS = {'left': '#1f77b4', 'right': '#d62728', '': '#777777'}
TRACE_COLORS = ('#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b')
LIVE_AFTER_S = 2.0            # a joint state younger than this: the suite is streaming
# [px] of the 3D view: a browser drawing WebGL in software (no GPU) pays per pixel, and at
# 340 x 440 here it drew 10 frames a second beside the suite, at 240 x 320 22 (bench/dashboard).
VIEW_SIZE = (240, 320)
FK_START_DEG = (0.0, 0.0, 0.0, 30.0, -30.0, 0.0)
FRAMES = {registry.FRAME_BASE_LINK: registry.FRAME_BASE_LINK,
          registry.FRAME_DH_BASE: registry.FRAME_DH_BASE}


def _fmt(x, digits=4):
    return f'{x:.{digits}f}' if isinstance(x, float) and math.isfinite(x) else ''


def _box(label, box_id, value='', readonly=False, width='w-24'):
    """Return a text box whose ``<input>`` has id ``box_id`` (read-only: an output)."""
    props = f'for={box_id} dense outlined' + (' readonly' if readonly else '')
    return ui.input(label, value=value).props(props).classes(width)


def _message(name):
    return ui.label().classes(f'hubo-{name}-message hubo-message')


def _say(label, reply):
    label.set_text(reply.get('message', ''))
    state = ' ok text-positive' if reply.get('ok', False) else ' error text-negative'
    label.classes(replace=' '.join(label.classes[:2]) + state)


class LiveFigure:
    """
    One ECharts figure of stream columns in plots side by side, redrawn whole at each update.

    ``panels``: ``(title, unit)`` of each plot. A trace is ``(stream, column index, label,
    dash, panel)``. The figure keeps the last ``window_s`` [s] of each stream it draws as one
    dataset (rows ``[t, column 0, ...]``, t [s] from the tab's first sample), and each update
    sends the datasets whole, so a new tab, or one that missed an update, is right at its
    next one. One figure, not one per plot: a browser's cost of a redraw is mostly the same
    for one plot as for three (canvas, no animation; bench/dashboard).
    """

    def __init__(self, name, panels, window_s):
        """Make the figure (class ``hubo-<name>``) with one plot per ``(title, unit)``."""
        self.panels, self.window_s = tuple(panels), float(window_s)
        self.traces, self.streams, self.rows, self.t0 = (), (), {}, None
        self.chart = ui.echart(self._options(())).classes(f'hubo-{name} w-full h-72')

    def _options(self, traces):
        n, gap, axis = len(self.panels), 4.0, 5.0        # [% of the width]
        width = (100.0 - 1.0 - n * axis - gap * (n - 1)) / n
        lefts = [axis + k * (width + gap + axis) for k in range(n)]
        return {
            'animation': False,
            'title': [{'text': title, 'left': f'{x + width / 2:.1f}%', 'textAlign': 'center',
                       'textStyle': {'fontSize': 12, 'fontWeight': 'normal'}}
                      for (title, _), x in zip(self.panels, lefts)],
            'legend': {'bottom': 0, 'textStyle': {'fontSize': 10}, 'itemHeight': 8,
                       'data': list(dict.fromkeys(label for _, _, label, _, _ in traces))},
            'grid': [{'left': f'{x:.1f}%', 'width': f'{width:.1f}%', 'top': 30, 'bottom': 60}
                     for x in lefts],
            'xAxis': [{'type': 'value', 'gridIndex': k, 'name': 't [s]', 'nameLocation': 'middle',
                       'nameGap': 22, 'min': 'dataMin', 'max': 'dataMax',
                       'axisLabel': {'showMinLabel': False, 'showMaxLabel': False}}
                      for k in range(n)],
            'yAxis': [{'type': 'value', 'gridIndex': k, 'name': unit, 'scale': True}
                      for k, (_, unit) in enumerate(self.panels)],
            'dataset': [{'source': []} for _ in self.streams],
            'series': [{'type': 'line', 'name': label, 'datasetIndex': self.streams.index(stream),
                        'encode': {'x': 0, 'y': col + 1}, 'xAxisIndex': panel,
                        'yAxisIndex': panel, 'showSymbol': False, 'silent': True,
                        'color': TRACE_COLORS[k % len(TRACE_COLORS)],
                        'lineStyle': {'width': 1.5, 'type': dash}}
                       for k, (stream, col, label, dash, panel) in enumerate(traces)],
        }

    def show(self, update, traces):
        """Add the new points of ``traces`` in ``update`` (:meth:`LiveState.update`); redraw."""
        traces = tuple(traces)
        if traces != self.traces:              # first data, or other columns: start over
            self.traces = traces
            self.streams = tuple(dict.fromkeys(stream for stream, *_ in traces))
            self.rows = {stream: collections.deque() for stream in self.streams}
            self.chart.options.clear()
            self.chart.options.update(self._options(traces))
            self.chart.update()
        fresh = False
        for stream, rows in self.rows.items():
            part = update[stream]
            if not part['t']:
                continue
            if self.t0 is None:
                self.t0 = part['t'][0]
            rows.extend([round(t - self.t0, 3)] + [round(v, 4) for v in values]
                        for t, values in zip(part['t'], part['values']))
            while rows and rows[0][0] < rows[-1][0] - self.window_s:
                rows.popleft()
            fresh = True
        if fresh:
            # A method call, not the element's options: NiceGUI would make every number of
            # the window an observable and send the whole element (a third of a core, 25 Hz).
            self.chart.run_chart_method('setOption', {
                'dataset': [{'source': list(self.rows[s])} for s in self.streams]})


class DashboardPage:
    """One tab's page: panels that call the suite, and live boxes and figures."""

    def __init__(self, backend, calls, periods, window_s):
        """
        Build the page; ``periods`` [s]: ``(update, view, figure)``; ``window_s`` [s] of history.

        The live table and the 3D view's pose update every ``update``, the figures every
        ``figure`` seconds; the 3D view draws at most every ``view`` seconds (NiceGUI's scene
        draws continuously, waiting that long after each of the browser's animation frames, so
        it draws less often than that). What a tab costs its browser is bench/dashboard's: in
        headless chromium drawing in software here, a redraw of the figure takes about 20 ms of
        the page's thread, a table update about 8 ms and a 3D frame about 20 ms of the GPU
        process.
        """
        update_period, self.view_period, figure_period = periods
        self.backend, self.calls, self.since = backend, calls, {}
        self.legs = {leg: load_model().leg(leg) for leg in registry.LEGS}
        self.view, self.scene_motions, self.shown_stamp = None, [], None
        ui.button.default_props('no-caps')
        ui.toggle.default_props('no-caps')
        ui.page_title('HUBO FX-1 dashboard')
        with ui.header().classes('items-center py-1'):
            ui.label('HUBO FX-1').classes('text-lg font-bold')
            self.status = ui.label('waiting for the suite').classes('hubo-status')
            self.motion = ui.label().classes('hubo-motion')
        with ui.row().classes('w-full items-start no-wrap'):
            with ui.column():
                self._fk_panel()
                self._ik_panel()
            self._motion_panel()
            self._view_panel()
        with ui.row().classes('w-full items-start no-wrap'):
            with ui.card().classes('w-full'):
                ui.label('Joint torques (/hubo/joint_torques) and swing-leg hip vibration '
                         '(/hubo/vibration/state: solid, /hubo/vibration/open_loop: dashed)'
                         ).classes('font-bold')
                self.figures = LiveFigure('figures', [(f'{leg} leg torques', 'N m')
                                                      for leg in registry.LEGS]
                                          + [('hip vibration, with PD and without', 'rad')],
                                          window_s)
                self._disturbance_controls()
        ui.timer(update_period, self._tick)
        ui.timer(figure_period, self._tick_figures)

    # ---- panels
    def _fk_panel(self):
        with ui.card():
            ui.label('Forward kinematics [deg]').classes('font-bold')
            self.fk_boxes = {}
            for leg, model in self.legs.items():
                with ui.row().classes('items-center'):
                    self.fk_boxes[leg] = [
                        _box(name.removeprefix(model.prefix), f'fk-{leg}-{k}',
                             f'{FK_START_DEG[k]:g}', width='w-[5.5rem]')
                        for k, name in enumerate(model.joint_names)]
                    ui.button(f'FK {leg}', on_click=lambda _, leg=leg: self._fk(leg)).classes(
                        f'hubo-fk-{leg}')
            with ui.row().classes('items-center'):
                self.fk_frame = ui.toggle(FRAMES, value=registry.FRAME_BASE_LINK).classes(
                    'hubo-fk-frame')
                self.fk_out = [_box(f'foot {axis} [m]', f'fk-{axis}', readonly=True,
                                    width='w-20') for axis in 'xyz']
            self.fk_message = _message('fk')

    def _ik_panel(self):
        with ui.card():
            ui.label('Inverse kinematics').classes('font-bold')
            with ui.row().classes('items-center'):
                self.ik_leg = ui.toggle(list(registry.LEGS), value=registry.LEG_LEFT).classes(
                    'hubo-ik-leg')
                self.ik_target = [_box(f'{axis} [m]', f'ik-{axis}', value)
                                  for axis, value in zip('xyz', ('0.1', '0.15', '-1.1'))]
            with ui.row().classes('items-center'):
                self.ik_frame = ui.toggle(FRAMES, value=registry.FRAME_BASE_LINK).classes(
                    'hubo-ik-frame')
                self.ik_method = ui.toggle({'': 'robust', 'paper': 'paper'}, value='').classes(
                    'hubo-ik-method')
                ui.button('Solve IK', on_click=self._ik).classes('hubo-ik-solve')
            with ui.row():
                self.ik_out = [_box(f'q{k + 1} [deg]', f'ik-q-{k}', readonly=True,
                                    width='w-[5.5rem]')
                               for k in range(6)]
                self.ik_error = _box('error [m]', 'ik-error', readonly=True)
            self.ik_message = _message('ik')

    def _motion_panel(self):
        with ui.card():
            ui.label('Motions').classes('font-bold')
            with ui.row().classes('items-center'):
                for motion in registry.MOTIONS:
                    ui.button(motion, on_click=lambda _, m=motion: self._play(m)).classes(
                        f'hubo-play-{motion}')
                self.loop = ui.checkbox('loop', value=True)
                self.speed = _box('speed', 'play-speed', '1.0', width='w-16')
            self.play_message = _message('play')
            # One element for the 12 angles and both feet: one update a tick, not 18. A plain
            # HTML table: a browser redraws it for a fraction of what a Quasar table costs.
            left = self.legs[registry.LEG_LEFT]
            self.live_rows = [name.removeprefix(left.prefix) + ' [deg]'
                              for name in left.joint_names] + [
                f'foot {axis} [m] (base_link)' for axis in 'xyz'] + [STAMP_ROW]
            self.live = ui.html(self._live_table({}, {}), sanitize=False).classes('hubo-live')

    def _view_panel(self):
        with ui.card():
            ui.label('Both legs (/robot_description, /joint_states)').classes('font-bold')
            self.scene = ui.scene(width=VIEW_SIZE[0], height=VIEW_SIZE[1], grid=(4, 40),
                                  fps=round(1.0 / self.view_period)).classes('hubo-view')
            self.scene.move_camera(x=2.0, y=1.15, z=1.1, look_at_z=0.6)

    def _disturbance_controls(self):
        with ui.row().classes('items-center'):
            self.dist_axis = ui.toggle({'': 'both', 'roll': 'roll', 'pitch': 'pitch'},
                                       value='').classes('hubo-dist-axis')
            self.dist_kind = ui.toggle(['angle', 'impulse'], value='angle').classes(
                'hubo-dist-kind')
            self.dist_magnitude = _box('magnitude', 'dist-magnitude', '0.05', width='w-20')
            ui.button('Disturb', on_click=self._disturb).classes('hubo-dist-inject')
        self.dist_message = _message('dist')

    # ---- calls (validated by ``calls``; they block, so they run in I/O threads)
    async def _call(self, name, payload):
        try:
            return await run.io_bound(getattr(self.calls, name), payload)
        except InputError as exc:
            return {'ok': False, 'message': str(exc)}
        except Exception as exc:  # noqa: B902 - the page shows it, the dashboard lives on
            return {'ok': False, 'message': f'{exc.__class__.__name__}: {exc}'}

    async def _fk(self, leg):
        reply = await self._call('fk', {'leg': leg, 'frame': self.fk_frame.value,
                                        'joints_deg': [b.value for b in self.fk_boxes[leg]]})
        position = reply.get('position') if reply.get('ok') else None
        for k, box in enumerate(self.fk_out):
            box.set_value(_fmt(position[k], 6) if position else '')
        _say(self.fk_message, reply)

    async def _ik(self):
        x, y, z = (box.value for box in self.ik_target)
        reply = await self._call('ik', {'leg': self.ik_leg.value, 'x': x, 'y': y, 'z': z,
                                        'frame': self.ik_frame.value,
                                        'method': self.ik_method.value})
        q = reply.get('joints_deg', [])
        for k, box in enumerate(self.ik_out):
            box.set_value(_fmt(q[k], 2) if k < len(q) else '')
        error = reply.get('position_error')
        self.ik_error.set_value(f'{error:.3e}' if error is not None else '')
        _say(self.ik_message, reply)

    async def _play(self, motion):
        _say(self.play_message, await self._call('play', {
            'motion': motion, 'loop': self.loop.value, 'speed': self.speed.value}))

    async def _disturb(self):
        _say(self.dist_message, await self._call('disturb', {
            'axis': self.dist_axis.value, 'kind': self.dist_kind.value,
            'magnitude': self.dist_magnitude.value}))

    # ---- live
    def _build_scene(self):
        text = self.backend.urdf()
        if text is None:
            return
        from .view import RobotView            # pinocchio: web.py imports it off the loop
        self.view = RobotView(text)
        groups = []
        with self.scene:                       # the grid is the ground under straight legs
            robot = self.scene.group().move(z=self.view.standing_height())
            for body in self.view.bodies:
                parent = robot if body.parent < 0 else groups[body.parent]
                with parent:
                    origin = self.scene.group().move(*body.position).rotate_R(
                        body.rotation.tolist())
                with origin:
                    moving = self.scene.group()
                groups.append(moving)
                with moving:
                    for cyl in body.cylinders:
                        self.scene.cylinder(cyl.radius, cyl.radius, cyl.length, 16).move(
                            *cyl.position).rotate_R(cyl.rotation.tolist()).material(
                                LEG_COLORS[body.leg], opacity=0.85)
                    for sole in body.soles:
                        self.scene.sphere(0.03).move(*sole).material('#222222')
        self.scene_motions = groups

    def _live_table(self, angles, feet, stamp=None):
        """Return the live table's HTML: a row per joint, foot axis and the state's stamp."""
        cells = [[label] for label in self.live_rows]
        for leg in registry.LEGS:
            joints = self.legs[leg].joint_names
            for k, name in enumerate(joints):
                cells[k].append(_fmt(math.degrees(angles[name]), 2) if name in angles else '')
            for k in range(3):
                cells[len(joints) + k].append(_fmt(float(feet[leg][k])) if leg in feet else '')
            cells[-1].append('' if stamp is None else f'{stamp:.3f}')
        head = ''.join(f'<th class="px-2">{html.escape(leg)}</th>' for leg in registry.LEGS)
        body = ''.join(
            f'<tr><td class="pr-2 whitespace-nowrap">{html.escape(row[0])}</td>' + ''.join(
                f'<td class="px-2 text-right font-mono">{value}</td>' for value in row[1:])
            + '</tr>' for row in cells)
        return (f'<table class="text-sm"><thead><tr><th></th>{head}</tr></thead>'
                f'<tbody>{body}</tbody></table>')

    def _one_scene_message(self):
        # The 12 rotations as one websocket message, not 12: NiceGUI's own batching of scene
        # calls (what it uses to resend a scene), private in 3.18; without it, 12 messages.
        return getattr(self.scene, '_batch_calls', contextlib.nullcontext)()

    def _tick(self):
        update = self.backend.latest()
        joints, age = update['joints'], update['joints_age']
        self.status.set_text('live' if age is not None and age < LIVE_AFTER_S else
                             'waiting for the suite')
        self.motion.set_text(f'motion: {update["motion"]}' if update['motion'] else '')
        if self.view is None:
            self._build_scene()
        if joints['names'] and joints['stamp'] != self.shown_stamp:
            self.shown_stamp = joints['stamp']
            angles = dict(zip(joints['names'], joints['positions']))
            feet = {}
            if self.view is not None:
                motions, feet = self.view.pose(
                    self.view.configuration(joints['names'], joints['positions']))
                with self._one_scene_message():
                    for group, rotation in zip(self.scene_motions, motions):
                        group.rotate_R(rotation.tolist())
            self.live.set_content(self._live_table(angles, feet, joints['stamp']))

    def _tick_figures(self):
        update, self.since = self.backend.update(self.since)
        names = update['torques']['names']
        torques = [
            ('torques', names.index(name), name.removeprefix(self.legs[leg].prefix), 'solid',
             panel) for panel, leg in enumerate(registry.LEGS)
            for name in self.legs[leg].joint_names if name in names]
        # By position (hip roll, hip pitch), so that a swing-leg change keeps the lines going.
        vibration = [
            (stream, k, name.removeprefix(self.legs[leg].prefix) + suffix, dash,
             len(registry.LEGS))
            for stream, dash, suffix in (('vibration_state', 'solid', ''),
                                         ('vibration_open_loop', 'dashed', ' open loop'))
            for k, name in enumerate(update[stream]['names'])
            for leg in registry.LEGS if name.startswith(self.legs[leg].prefix)]
        self.figures.show(update, torques + vibration)
