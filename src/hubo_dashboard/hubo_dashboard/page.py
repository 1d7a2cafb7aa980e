"""
The dashboard page in NiceGUI: the report's GUI (section E), one instance per browser tab.

No ROS here: ``backend`` gives the live data (``update(since)`` of
:class:`~hubo_dashboard.live.LiveState`, ``urdf()``), ``calls`` the suite's services
(:class:`~hubo_dashboard.calls.SuiteCalls`: ``fk``, ``ik``, ``play``, ``disturb``; they block
until the answer, so they run in NiceGUI's I/O threads, never on its event loop). Every field
is sent as typed: ``calls`` validates it on the server (:mod:`hubo_dashboard.inputs`).

What NiceGUI gives and this module does not write: the server and its websocket, a tab's
reconnection (and reload after a dashboard restart), the Quasar widgets, the plotly figures
(extended with only the new points each update, the window kept by plotly's ``maxPoints``) and
the three.js scene (the bodies of :class:`~hubo_dashboard.view.RobotView` as nested groups).
Test hooks: each text box's ``<input>`` has an ``id`` (Quasar's ``for``), other elements a
``hubo-*`` class.
"""

import contextlib
import math

from hubo_description import registry
from hubo_description.model import load_model
from nicegui import run, ui

from .inputs import InputError

LEG_COLORS = {'left': '#1f77b4', 'right': '#d62728', '': '#777777'}
TRACE_COLORS = ('#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b')
FULL_FIGURE_PERIOD_S = 2.0    # [s] between whole-figure updates (in between: new points only)
LIVE_AFTER_S = 2.0            # a joint state younger than this: the suite is streaming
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
    A plotly figure of stream columns side by side in ``panels``, extended with each update.

    A trace is ``(stream, column index, label, dash, panel)``. The figure keeps the last
    ``max_points`` points of each trace. Updates send only the new points (plotly's
    ``extendTraces``), and every ``full_every``-th update sends the whole figure: plotly loads
    after the page, and a call that came before it is lost, so a new tab's figure is whole after
    its first full update (the library's ``update`` waits for plotly; its method calls do not).
    """

    def __init__(self, name, panels, unit, max_points, full_every):
        """Make the figure (class ``hubo-<name>``) with one plot per title of ``panels``."""
        self.panels, self.unit, self.max_points = tuple(panels), unit, int(max_points)
        self.full_every, self.count = max(1, int(full_every)), 0
        self.traces, self.t0 = (), None
        self.figure = self._figure(())
        self.plot = ui.plotly(self.figure).classes(f'hubo-{name} w-full')

    def _figure(self, traces):
        n, gap = len(self.panels), 0.06
        width = (1.0 - gap * (n - 1)) / n
        data = [{'type': 'scatter', 'mode': 'lines', 'x': [], 'y': [], 'name': label,
                 'legendgroup': label, 'showlegend': panel == 0,
                 'xaxis': f'x{panel + 1}', 'yaxis': f'y{panel + 1}',
                 'line': {'color': TRACE_COLORS[k % len(TRACE_COLORS)], 'width': 1.5,
                          'dash': dash}}
                for k, (_, _, label, dash, panel) in enumerate(traces)]
        layout = {'height': 280, 'margin': {'l': 50, 'r': 10, 't': 30, 'b': 40},
                  'hovermode': False,
                  'legend': {'font': {'size': 10}, 'orientation': 'h', 'y': -0.3},
                  'annotations': []}
        for k, title in enumerate(self.panels):
            x0 = k * (width + gap)
            layout[f'xaxis{k + 1}'] = {'domain': [x0, x0 + width], 'anchor': f'y{k + 1}',
                                       'title': {'text': 't [s]'}}
            layout[f'yaxis{k + 1}'] = {'anchor': f'x{k + 1}', 'title': {'text': self.unit}}
            layout['annotations'].append({'text': title, 'showarrow': False, 'x': x0 + width / 2,
                                          'y': 1.08, 'xref': 'paper', 'yref': 'paper'})
        return {'data': data, 'layout': layout, 'config': {'displayModeBar': False}}

    def show(self, update, traces):
        """Add the new points of ``traces`` in ``update`` (:meth:`LiveState.update`)."""
        traces = tuple(traces)
        if traces != self.traces:              # first data, or other columns: start over
            self.traces, self.figure['data'] = traces, self._figure(traces)['data']
            self.count = 0
        xs, ys, indices = [], [], []
        for k, (stream, col, *_) in enumerate(traces):
            part = update[stream]
            if part['t'] and col < len(part['names']):
                if self.t0 is None:
                    self.t0 = part['t'][0]
                xs.append([round(t - self.t0, 3) for t in part['t']])
                ys.append([row[col] for row in part['values']])
                indices.append(k)
                trace = self.figure['data'][k]
                trace['x'] = (trace['x'] + xs[-1])[-self.max_points:]
                trace['y'] = (trace['y'] + ys[-1])[-self.max_points:]
        if self.count % self.full_every == 0:
            self.plot.update()
        elif indices:
            self.plot.run_plot_method('extendTraces', {'x': xs, 'y': ys}, indices,
                                      self.max_points)
        self.count += 1


class DashboardPage:
    """One tab's page: panels that call the suite, and live boxes and figures."""

    def __init__(self, backend, calls, periods, window_s, points_per_s):
        """
        Build the page; ``periods`` [s]: ``(update, view, figure)``.

        The live table updates every ``update``, the 3D view draws every ``view`` and the
        figures every ``figure`` seconds (with ``points_per_s`` points a second over
        ``window_s`` [s]). Drawing is what a tab costs its browser: in headless chromium with
        software WebGL here a 3D frame takes about 25 ms and a redraw of both figures about
        100 ms (bench/dashboard), so the defaults draw less often than the table updates.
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
        max_points = window_s * points_per_s
        full_every = round(FULL_FIGURE_PERIOD_S / figure_period)
        with ui.row().classes('w-full items-start no-wrap'):
            with ui.card().classes('w-3/5'):
                ui.label('Joint torques (/hubo/joint_torques)').classes('font-bold')
                self.torques = LiveFigure('torques', [f'{leg} leg' for leg in registry.LEGS],
                                          'N m', max_points, full_every)
            with ui.card().classes('w-2/5'):
                ui.label('Swing-leg hip vibration').classes('font-bold')
                self.vibration = LiveFigure('vibration', ['with PD (solid), without (dashed)'],
                                            'rad', max_points, full_every)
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
            # One element for the 12 angles and both feet: one update a tick, not 18.
            left = self.legs[registry.LEG_LEFT]
            self.live_rows = [name.removeprefix(left.prefix) + ' [deg]'
                              for name in left.joint_names] + [
                f'foot {axis} [m] (base_link)' for axis in 'xyz']
            columns = [{'name': 'quantity', 'label': '', 'field': 'quantity', 'align': 'left'}] + [
                {'name': leg, 'label': leg, 'field': leg} for leg in registry.LEGS]
            self.live = ui.table(columns=columns, rows=self._live_rows({}, {}),
                                 row_key='quantity').props('dense flat bordered').classes(
                                     'hubo-live')

    def _view_panel(self):
        with ui.card():
            ui.label('Both legs (/robot_description, /joint_states)').classes('font-bold')
            self.scene = ui.scene(width=340, height=440, grid=(4, 40),
                                  fps=round(1.0 / self.view_period)).classes('hubo-view')
            self.scene.move_camera(x=2.4, y=1.4, z=1.3, look_at_z=0.65)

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

    def _live_rows(self, angles, feet):
        rows = [{'quantity': label} for label in self.live_rows]
        for leg in registry.LEGS:
            joints = self.legs[leg].joint_names
            for k, name in enumerate(joints):
                rows[k][leg] = _fmt(math.degrees(angles[name]), 2) if name in angles else ''
            for k in range(3):
                rows[len(joints) + k][leg] = _fmt(float(feet[leg][k])) if leg in feet else ''
        return rows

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
            self.live.rows = self._live_rows(angles, feet)
            self.live.update()

    def _tick_figures(self):
        update, self.since = self.backend.update(self.since)
        names = update['torques']['names']
        self.torques.show(update, [
            ('torques', names.index(name), name.removeprefix(self.legs[leg].prefix), 'solid',
             panel) for panel, leg in enumerate(registry.LEGS)
            for name in self.legs[leg].joint_names if name in names])
        # By position (hip roll, hip pitch), so that a swing-leg change keeps the lines going.
        self.vibration.show(update, [
            (stream, k, name.removeprefix(self.legs[leg].prefix) + suffix, dash, 0)
            for stream, dash, suffix in (('vibration_state', 'solid', ''),
                                         ('vibration_open_loop', 'dash', ' open loop'))
            for k, name in enumerate(update[stream]['names'])
            for leg in registry.LEGS if name.startswith(self.legs[leg].prefix)])
