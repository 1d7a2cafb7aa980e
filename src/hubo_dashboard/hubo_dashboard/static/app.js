// hubo_dashboard page: panels that call the suite through the dashboard's JSON API, and live
// figures fed by its server-sent events. No external scripts: it works without internet.
'use strict';

const JOINTS = ['hip_yaw', 'hip_roll', 'hip_pitch', 'knee_pitch', 'ankle_pitch', 'ankle_roll'];
const PREFIX = {left: 'l_', right: 'r_'};
const COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b'];
const $ = (id) => document.getElementById(id);
const fmt = (x, digits = 4) => (Number.isFinite(x) ? x.toFixed(digits) : '-');

function show(id, ok, text) {
  const el = $(id);
  el.textContent = text;
  el.className = 'message ' + (ok ? 'ok' : 'error');
}

// POST a JSON object; the server validates it. Returns {ok, ...} or {ok: false, message}.
async function call(name, payload) {
  try {
    const reply = await fetch('/api/' + name, {
      method: 'POST', headers: {'Content-Type': 'application/json'},
      body: JSON.stringify(payload)});
    const body = await reply.json();
    if (!reply.ok) return {ok: false, message: body.error || reply.statusText};
    return body;
  } catch (err) {
    return {ok: false, message: 'dashboard not reachable: ' + err};
  }
}

// The text of a number box as typed: the server decides whether it is a number.
const raw = (id) => $(id).value.trim();

// ---- FK panel: six boxes per leg, degrees shown, the server converts to radians.
for (const leg of ['left', 'right']) {
  const box = document.querySelector(`.leg[data-leg="${leg}"]`);
  for (const [k, joint] of JOINTS.entries()) {
    const label = document.createElement('label');
    label.innerHTML = `${joint} <input id="fk-${leg}-${k}" value="${k === 3 ? 30 : k === 4 ? -30 : 0}">`;
    box.appendChild(label);
  }
  const button = document.createElement('button');
  button.textContent = `FK ${leg}`;
  button.id = `fk-${leg}`;
  button.onclick = async () => {
    const reply = await call('fk', {leg, frame: $('fk-frame').value,
      joints_deg: JOINTS.map((_, k) => raw(`fk-${leg}-${k}`))});
    const pos = reply.ok && reply.position ? reply.position : [NaN, NaN, NaN];
    ['x', 'y', 'z'].forEach((axis, i) => { $(`fk-${axis}`).value = fmt(pos[i], 6); });
    show('fk-message', reply.ok, reply.message);
  };
  box.appendChild(button);
}

// ---- IK panel.
for (let k = 0; k < 6; k++) {
  const out = document.createElement('input');
  out.id = `ik-q-${k}`;
  out.size = 7;
  out.readOnly = true;
  $('ik-joints').appendChild(out);
}
$('ik-solve').onclick = async () => {
  const reply = await call('ik', {leg: $('ik-leg').value, x: raw('ik-x'), y: raw('ik-y'),
    z: raw('ik-z'), frame: $('ik-frame').value, method: $('ik-method').value});
  const q = reply.joints_deg || [];
  for (let k = 0; k < 6; k++) $(`ik-q-${k}`).value = k < q.length ? fmt(q[k], 2) : '';
  $('ik-error').textContent = 'position_error' in reply ? reply.position_error.toExponential(3) : '';
  show('ik-message', reply.ok, reply.message);
};

// ---- Motions.
for (const button of document.querySelectorAll('button.play')) {
  button.onclick = async () => {
    const reply = await call('play', {motion: button.dataset.motion,
      loop: $('play-loop').checked, speed: raw('play-speed')});
    show('play-message', reply.ok, reply.message);
  };
}
const liveBody = document.querySelector('#live-joints tbody');
for (const joint of JOINTS) {
  const row = document.createElement('tr');
  row.innerHTML = `<td>${joint}</td><td><output id="live-l_${joint}"></output></td>` +
                  `<td><output id="live-r_${joint}"></output></td>`;
  liveBody.appendChild(row);
}

// ---- Vibration disturbance.
$('dist-inject').onclick = async () => {
  const reply = await call('disturb', {axis: $('dist-axis').value, kind: $('dist-kind').value,
    magnitude: raw('dist-magnitude')});
  show('dist-message', reply.ok, reply.message);
};

// ---- The robot from its URDF: forward kinematics of every link frame in base_link.
const mat = {
  mul(a, b) {
    const c = new Array(16).fill(0);
    for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) for (let k = 0; k < 4; k++)
      c[4 * i + j] += a[4 * i + k] * b[4 * k + j];
    return c;
  },
  origin(xyz, rpy) {  // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    const [r, p, y] = rpy, [cr, sr, cp, sp, cy, sy] =
      [Math.cos(r), Math.sin(r), Math.cos(p), Math.sin(p), Math.cos(y), Math.sin(y)];
    return [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, xyz[0],
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, xyz[1],
            -sp, cp * sr, cp * cr, xyz[2], 0, 0, 0, 1];
  },
  rotZ(q) {
    const c = Math.cos(q), s = Math.sin(q);
    return [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  },
};
let robot = null;           // {joints: [{name, type, parent, child, T}], root}
function parseUrdf(text) {
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const nums = (s) => (s || '0 0 0').trim().split(/\s+/).map(Number);
  const joints = [...doc.querySelectorAll('robot > joint')].map((j) => {
    const o = j.querySelector('origin');
    return {name: j.getAttribute('name'), type: j.getAttribute('type'),
      parent: j.querySelector('parent').getAttribute('link'),
      child: j.querySelector('child').getAttribute('link'),
      T: mat.origin(nums(o && o.getAttribute('xyz')), nums(o && o.getAttribute('rpy')))};
  });
  return {joints, root: 'base_link'};
}
function linkPoses(q) {     // q: {joint name: angle [rad]} -> {link: 4x4 in base_link}
  const poses = {[robot.root]: mat.origin([0, 0, 0], [0, 0, 0])};
  let added = true;
  while (added) {
    added = false;
    for (const j of robot.joints) {
      if (j.child in poses || !(j.parent in poses)) continue;
      let T = mat.mul(poses[j.parent], j.T);
      if (j.type === 'revolute') T = mat.mul(T, mat.rotZ(q[j.name] || 0));
      poses[j.child] = T;
      added = true;
    }
  }
  return poses;
}
let urdfPending = false;
async function loadUrdf() {  // until it is known (the suite may not have published it yet)
  urdfPending = true;
  try {
    const reply = await fetch('/api/urdf');
    if (reply.ok) robot = parseUrdf(await reply.text());
  } catch (err) { /* the next update tries again */ }
  urdfPending = false;
}

// ---- 3D view: orthographic, turned by dragging.
const view = {yaw: 0.6, pitch: 0.25, drag: null};
$('view').onmousedown = (e) => { view.drag = [e.clientX, e.clientY]; };
window.onmouseup = () => { view.drag = null; };
window.onmousemove = (e) => {
  if (!view.drag) return;
  view.yaw += (e.clientX - view.drag[0]) * 0.01;
  view.pitch += (e.clientY - view.drag[1]) * 0.01;
  view.drag = [e.clientX, e.clientY];
};
function drawView(poses) {
  const canvas = $('view'), g = canvas.getContext('2d');
  g.clearRect(0, 0, canvas.width, canvas.height);
  if (!poses) { g.fillText('waiting for /robot_description and /joint_states', 20, 20); return; }
  const [cy, sy, cp, sp] = [Math.cos(view.yaw), Math.sin(view.yaw), Math.cos(view.pitch),
                            Math.sin(view.pitch)];
  const scale = canvas.height / 1.6;
  const project = (T) => {
    const [x, y, z] = [T[3], T[7], T[11]];
    const u = -sy * x + cy * y, w = cy * x + sy * y;          // turn about z
    const v = z * cp - w * sp;                                  // then tilt
    return [canvas.width / 2 - u * scale, canvas.height * 0.12 - v * scale];
  };
  g.lineWidth = 5;
  g.lineCap = 'round';
  for (const j of robot.joints) {
    if (!(j.parent in poses) || !(j.child in poses)) continue;
    const [a, b] = [project(poses[j.parent]), project(poses[j.child])];
    g.strokeStyle = j.name.startsWith('l_') ? '#1f77b4' : j.name.startsWith('r_') ? '#d62728' : '#555';
    g.beginPath(); g.moveTo(...a); g.lineTo(...b); g.stroke();
  }
  for (const sole of ['l_sole', 'r_sole']) {
    if (!(sole in poses)) continue;
    const [x, y] = project(poses[sole]);
    g.fillStyle = '#222'; g.beginPath(); g.arc(x, y, 4, 0, 2 * Math.PI); g.fill();
  }
}

// ---- Scrolling figures: a window of the last seconds, one line per series.
const history = {torques: [], vibration_state: [], vibration_open_loop: []};
const names = {};
let windowSeconds = 5;
function addPoints(stream, data) {
  names[stream] = data.names;
  for (let i = 0; i < data.t.length; i++) history[stream].push([data.t[i], data.values[i]]);
  const all = history[stream];
  if (all.length) {
    const newest = all[all.length - 1][0];
    while (all.length && all[0][0] < newest - windowSeconds) all.shift();
  }
}
function drawChart(id, series, labels) {  // series: [{points: [[t, v]], color, dash}]
  const canvas = $(id), g = canvas.getContext('2d');
  const [w, h, left] = [canvas.width, canvas.height, 50];
  g.clearRect(0, 0, w, h);
  const pts = series.flatMap((s) => s.points);
  if (!pts.length) { g.fillText('no data yet', left, 20); return; }
  const t1 = Math.max(...pts.map((p) => p[0])), t0 = t1 - windowSeconds;
  let lo = Math.min(...pts.map((p) => p[1])), hi = Math.max(...pts.map((p) => p[1]));
  if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
  const X = (t) => left + (t - t0) / windowSeconds * (w - left - 10);
  const Y = (v) => h - 20 - (v - lo) / (hi - lo) * (h - 40);
  g.strokeStyle = '#ccc'; g.lineWidth = 1;
  g.beginPath(); g.moveTo(left, Y(0)); g.lineTo(w - 10, Y(0)); g.stroke();
  g.fillStyle = '#444';
  g.fillText(hi.toPrecision(3), 2, Y(hi) + 4); g.fillText(lo.toPrecision(3), 2, Y(lo));
  g.fillText(`last ${windowSeconds} s`, w - 70, h - 4);
  for (const s of series) {
    g.strokeStyle = s.color; g.setLineDash(s.dash || []); g.lineWidth = 1.5;
    g.beginPath();
    s.points.forEach(([t, v], i) => (i ? g.lineTo(X(t), Y(v)) : g.moveTo(X(t), Y(v))));
    g.stroke();
  }
  g.setLineDash([]);
  labels.forEach((text, i) => { g.fillStyle = series[i] ? series[i].color : '#444';
                                 g.fillText(text, left + 5 + 90 * i, 12); });
}
function drawFigures() {
  for (const [leg, offset] of [['left', 0], ['right', 6]]) {
    const series = JOINTS.map((_, k) => ({color: COLORS[k],
      points: history.torques.map(([t, v]) => [t, v[offset + k]])}));
    drawChart(`torque-${leg}`, series, JOINTS.map((j) => PREFIX[leg] + j));
  }
  const vib = [];
  const labels = [];
  for (const [stream, dash, tag] of [['vibration_state', [], 'PD'],
                                     ['vibration_open_loop', [4, 3], 'open']]) {
    (names[stream] || []).forEach((name, k) => {
      vib.push({color: COLORS[k], dash, points: history[stream].map(([t, v]) => [t, v[k]])});
      labels.push(`${name} ${tag}`);
    });
  }
  drawChart('vibration', vib, labels);
}

// ---- Live updates: an EventSource reconnects by itself when the dashboard restarts.
let lastJoints = null;
function connect() {
  const events = new EventSource('/events');
  events.onopen = () => {
    $('status').textContent = 'live';
    $('status').className = 'status up';
  };
  events.onerror = () => {
    $('status').textContent = 'reconnecting...';
    $('status').className = 'status down';
  };
  events.onmessage = (event) => {
    const update = JSON.parse(event.data);
    for (const stream of Object.keys(history)) addPoints(stream, update[stream]);
    if (update.joints && update.joints.names.length) lastJoints = update.joints;
    $('motion').textContent = update.motion ? `motion: ${update.motion}` : '';
    if (!robot && !urdfPending) loadUrdf();
    updateJoints();
  };
}
let poses = null;            // link frames in base_link of the last joint state
function updateJoints() {   // text boxes: at every update (a hidden tab draws no frames)
  if (!lastJoints) return;
  const q = {};
  lastJoints.names.forEach((name, i) => {
    q[name] = lastJoints.positions[i];
    const out = $(`live-${name}`);
    if (out) out.textContent = fmt(lastJoints.positions[i] * 180 / Math.PI, 2);
  });
  if (!robot) return;
  poses = linkPoses(q);
  for (const [leg, sole] of [['left', 'l_sole'], ['right', 'r_sole']]) {
    const T = poses[sole];
    if (T) $(`foot-${leg}`).textContent = `(${fmt(T[3])}, ${fmt(T[7])}, ${fmt(T[11])}) in base_link`;
  }
}
function render() {         // figures: once per displayed frame
  drawView(poses);
  drawFigures();
  requestAnimationFrame(render);
}
// A script error is shown, not hidden in the console.
window.addEventListener('error', (e) => show('play-message', false, 'page error: ' + e.message));
// A script error is shown, not hidden in the console.
window.addEventListener('error', (e) => show('play-message', false, 'page error: ' + e.message));
connect();
requestAnimationFrame(render);
