(function () {
'use strict';
var errors = [];
window.addEventListener('error', function (e) { errors.push(String(e.message)); });
var D = JSON.parse(document.getElementById('replay-data').textContent);
var NB = D.bodies.length, NO = D.obstacles.length, NF = D.t.length;
if (NF === 0) {
  // Nothing was recorded (e.g. RRT* found no plan): say so instead of drawing.
  var msg = document.createElement('p');
  msg.id = 'empty';
  msg.style.margin = '2em';
  msg.textContent = D.scenario + ' / ' + D.planner + ': this run recorded no samples' +
    (D.metrics.note ? ' (' + D.metrics.note + ')' : '') + '.';
  document.body.appendChild(msg);
  document.body.setAttribute('data-selfcheck', 'ok: no samples');
  document.body.setAttribute('data-frames', '0');
  window.replayState = Object.freeze({ready: true, selfCheck: 'ok: no samples', frames: 0, frame: -1,
                                      errors: errors.slice()});
  return;
}
var T0 = D.t[0], T1 = D.t[NF - 1];
var LINK_COLOURS = ['#4e79a7', '#59a14f', '#9c755f', '#76b7b2', '#edc948', '#b07aa1'];
var FLAGS = [
  {bit: 1, key: 'tangential', label: 'tangential', colour: '#1f77b4'},
  {bit: 2, key: 'safety_active', label: 'safety layer', colour: '#ff7f0e'},
  {bit: 4, key: 'safety_stop', label: 'safety stop', colour: '#d62728'},
  {bit: 8, key: 'monitor_limited', label: 'monitor', colour: '#9467bd'},
  {bit: 16, key: 'contact', label: 'contact', colour: '#000000'}
];
var SERIES = [
  {key: 'd0', label: 'd0 (target)', colour: '#1f77b4', dash: []},
  {key: 'd1', label: 'd1 (' + (D.obstacle_a || '-') + ')', colour: '#ff7f0e', dash: []},
  {key: 'd2', label: 'd2 (' + (D.obstacle_b || '-') + ')', colour: '#2ca02c', dash: []},
  {key: 'd_min', label: 'd_min (any)', colour: '#d62728', dash: [5, 3]}
];

function el(tag, attrs, parent, text) {
  var e = document.createElement(tag);
  Object.keys(attrs || {}).forEach(function (k) { e.setAttribute(k, attrs[k]); });
  if (text !== undefined) { e.textContent = text; }
  if (parent) { parent.appendChild(e); }
  return e;
}
function cm(d) { return d === null || d === undefined ? '-' : (100 * d).toFixed(2) + ' cm'; }
function bodyName(b) { return b < 0 ? '-' : D.bodies[b].name + ' (link ' + D.bodies[b].link + ')'; }

// ---- DOM ----
var app = el('div', {id: 'app'}, document.body);
var view = el('div', {id: 'view'}, app);
var info = el('div', {id: 'info'}, view);
var legend = el('div', {id: 'legend'}, view);
var bar = el('div', {id: 'bar'}, app);
var playBtn = el('button', {id: 'play', type: 'button', title: 'play / pause (space)'}, bar, 'Play');
var slider = el('input', {id: 'time', type: 'range', min: 0, max: NF - 1, step: 1, value: 0}, bar);
var timeLabel = el('span', {id: 'time-label'}, bar);
el('label', {'for': 'speed'}, bar, 'speed');
var speedSel = el('select', {id: 'speed'}, bar);
[0.1, 0.25, 0.5, 1, 2, 4].forEach(function (v) {
  var o = el('option', {value: String(v)}, speedSel, v + 'x');
  if (v === 1) { o.selected = true; }
});
var viewBtn = el('button', {id: 'reset-view', type: 'button'}, bar, 'Reset view');
var plot = el('canvas', {id: 'plot'}, app);

// ---- scene ----
var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.insertBefore(renderer.domElement, info);
var scene = new THREE.Scene();
scene.background = new THREE.Color(0xf2f3f5);
var camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
camera.up.set(0, 0, 1);
var hemi = new THREE.HemisphereLight(0xffffff, 0x777777, 0.75);
hemi.position.set(0, 0, 1);
scene.add(hemi);
var sun = new THREE.DirectionalLight(0xffffff, 0.55);
sun.position.set(1.5, -1.0, 2.5);
scene.add(sun);
var grid = new THREE.GridHelper(2, 20, 0xb0b0b0, 0xd8d8d8);
grid.rotation.x = Math.PI / 2;
scene.add(grid);
scene.add(new THREE.AxesHelper(0.2));

function makeShape(desc, material, edges) {
  var g = new THREE.Group();
  if (desc.kind === 'sphere') {
    g.add(new THREE.Mesh(new THREE.SphereBufferGeometry(desc.radius, 28, 18), material));
  } else if (desc.kind === 'capsule') {
    g.add(new THREE.Mesh(new THREE.CylinderBufferGeometry(desc.radius, desc.radius, desc.length, 24, 1, true), material));
    [1, -1].forEach(function (s) {
      var cap = new THREE.Mesh(new THREE.SphereBufferGeometry(desc.radius, 24, 14), material);
      cap.position.y = s * desc.length / 2;
      g.add(cap);
    });
  } else if (desc.kind === 'box') {
    var h = desc.half_extents;
    var geo = new THREE.BoxBufferGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
    g.add(new THREE.Mesh(geo, material));
    if (edges) {
      g.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo), new THREE.LineBasicMaterial({color: 0x444444})));
    }
  }
  return g;
}
function setPose(obj, arr, k) {
  obj.position.set(arr[k], arr[k + 1], arr[k + 2]);
  obj.quaternion.set(arr[k + 3], arr[k + 4], arr[k + 5], arr[k + 6]);
}

var bodies = D.bodies.map(function (b) {
  var mat = new THREE.MeshLambertMaterial({color: LINK_COLOURS[(b.link - 1) % 6]});
  var g = makeShape(b, mat, false);
  g.userData = {kind: 'arm-body', name: b.name, material: mat, colour: mat.color.clone()};
  scene.add(g);
  return g;
});
var obstacles = D.obstacles.map(function (o) {
  var mat = new THREE.MeshLambertMaterial({color: o['static'] ? 0x8c96a8 : 0xe8684a, transparent: true,
                                           opacity: 0.45, depthWrite: false, side: THREE.DoubleSide});
  var g = makeShape(o, mat, true);
  g.userData = {kind: 'obstacle', name: o.name};
  g.renderOrder = 1;
  scene.add(g);
  return g;
});

// Target: its arrival tolerance as a wire sphere, the point itself solid.
var tp = D.target.position;
var target = new THREE.Group();
target.add(new THREE.Mesh(new THREE.SphereBufferGeometry(0.008, 16, 10), new THREE.MeshLambertMaterial({color: 0x2ca02c})));
target.add(new THREE.Mesh(new THREE.SphereBufferGeometry(Math.max(D.target.tolerance, 0.01), 16, 10),
                          new THREE.MeshBasicMaterial({color: 0x2ca02c, wireframe: true, transparent: true, opacity: 0.5})));
target.position.set(tp[0], tp[1], tp[2]);
target.userData = {kind: 'target'};
scene.add(target);

function lineOf(points, colour, opacity) {
  var geo = new THREE.BufferGeometry();
  geo.addAttribute('position', new THREE.Float32BufferAttribute(points, 3));
  return new THREE.Line(geo, new THREE.LineBasicMaterial({color: colour, transparent: opacity < 1, opacity: opacity}));
}
// Tool path: all of it faint, the part travelled so far dark.
var pathAll = lineOf(D.ee, 0x555555, 0.3);
var pathDone = lineOf(D.ee, 0x111111, 1);
pathAll.userData = {kind: 'tool-path'};
scene.add(pathAll);
scene.add(pathDone);
// Moving obstacles: the path of their centres.
D.obstacles.forEach(function (o, j) {
  if (o['static']) { return; }
  var pts = [];
  for (var f = 0; f < NF; ++f) {
    var k = (f * NO + j) * 7;
    pts.push(D.obstacle_pose[k], D.obstacle_pose[k + 1], D.obstacle_pose[k + 2]);
  }
  scene.add(lineOf(pts, 0xe8684a, 0.6));
});
// Tool point marker.
var tool = new THREE.Mesh(new THREE.SphereBufferGeometry(0.006, 12, 8), new THREE.MeshBasicMaterial({color: 0x111111}));
scene.add(tool);

// Closest pair per obstacle: a thin rod from the arm's point to the obstacle's, coloured by distance.
var Y = new THREE.Vector3(0, 1, 0);
var closest = D.obstacles.map(function () {
  var mat = new THREE.MeshBasicMaterial({color: 0xff0000});
  var g = new THREE.Group();
  var rod = new THREE.Mesh(new THREE.CylinderBufferGeometry(0.0025, 0.0025, 1, 8, 1), mat);
  var ea = new THREE.Mesh(new THREE.SphereBufferGeometry(0.005, 12, 8), mat);
  var eb = new THREE.Mesh(new THREE.SphereBufferGeometry(0.005, 12, 8), mat);
  g.add(rod); g.add(ea); g.add(eb);
  g.userData = {kind: 'closest-pair', rod: rod, a: ea, b: eb, material: mat};
  scene.add(g);
  return g;
});
function distanceColour(d, c) {
  if (d === null) { return c.set(0x999999); }
  if (d <= 0) { return c.set(0xd00000); }
  return c.setHSL(0.33 * Math.min(1, d / 0.10), 0.9, 0.42);
}

// Camera: looking at the middle of everything drawn (obstacles at their frame-0 poses).
D.obstacles.forEach(function (o, j) { setPose(obstacles[j], D.obstacle_pose, j * 7); });
var box = new THREE.Box3();
box.expandByPoint(new THREE.Vector3(0, 0, 0));
box.expandByPoint(target.position);
for (var i = 0; i < D.ee.length; i += 3) { box.expandByPoint(new THREE.Vector3(D.ee[i], D.ee[i + 1], D.ee[i + 2])); }
obstacles.forEach(function (g) { g.updateMatrixWorld(true); box.expandByObject(g); });
for (var b0 = 0; b0 < NB; ++b0) {
  setPose(bodies[b0], D.body_pose, b0 * 7);
  bodies[b0].updateMatrixWorld(true);
  box.expandByObject(bodies[b0]);
}
// ... and wherever the arm's bodies go later (their centres, every 10th frame).
for (var f0 = 0; f0 < NF; f0 += 10) {
  for (var b1 = 0; b1 < NB; ++b1) {
    var k1 = (f0 * NB + b1) * 7;
    box.expandByPoint(new THREE.Vector3(D.body_pose[k1], D.body_pose[k1 + 1], D.body_pose[k1 + 2]));
  }
}
var centre = box.getCenter(new THREE.Vector3());
var radius = Math.max(0.3, box.getSize(new THREE.Vector3()).length() / 2);
var controls = new THREE.OrbitControls(camera, renderer.domElement);
function resetView() {
  controls.target.copy(centre);
  // Far enough that a sphere of `radius` around the centre fits the narrower field of view.
  var half = Math.min(camera.fov, camera.fov * camera.aspect) * Math.PI / 360;
  var dir = new THREE.Vector3(1.0, -1.5, 0.75).normalize();
  camera.position.copy(centre).addScaledVector(dir, 0.85 * radius / Math.sin(half));
  camera.lookAt(centre);
  controls.update();
}
viewBtn.addEventListener('click', resetView);

// ---- legend ----
(function () {
  var rows = [['arm, link 1..6', LINK_COLOURS.join(',')], ['static obstacle', '#8c96a8'], ['moving obstacle', '#e8684a'],
              ['target (tolerance)', '#2ca02c'], ['tool path', '#111111']];
  rows.forEach(function (r) {
    var d = el('div', {}, legend);
    r[1].split(',').forEach(function (c) { el('span', {'class': 'sw', style: 'background:' + c}, d); });
    d.appendChild(document.createTextNode(r[0]));
  });
  var d = el('div', {}, legend);
  el('span', {'class': 'sw', style: 'background:linear-gradient(90deg,#d00000,#d6d600,#0c0)'}, d);
  d.appendChild(document.createTextNode('closest pair: 0 .. 10 cm'));
  el('div', {style: 'color:#666;margin-top:4px'}, legend, 'drag: orbit, right-drag: pan, wheel: zoom');
})();

// ---- info panel ----
var m = D.metrics;
var infoHead = el('div', {}, info);
el('b', {}, infoHead, D.scenario + ' / ' + D.planner);
el('div', {style: 'color:#555'}, infoHead, D.description);
el('div', {}, infoHead, 'arrived: ' + (m.arrived ? 'yes at ' + m.time_s.toFixed(2) + ' s' : 'no') +
   ' \u00b7 collision: ' + (m.collision ? 'yes at ' + m.collision_time_s.toFixed(2) + ' s with ' + m.collision_with : 'no') +
   (m.planning_failed ? ' \u00b7 planning failed: ' + m.note : ''));
var infoNow = el('div', {}, info);
var table = el('table', {}, info);
var hr = el('tr', {}, table);
['obstacle', 'now', 'closest body now', 'closest over the run'].forEach(function (h) { el('th', {}, hr, h); });
var rows = D.obstacles.map(function (o, j) {
  var tr = el('tr', {}, table);
  el('td', {}, tr, o.name);
  var now = el('td', {}, tr);
  var who = el('td', {}, tr);
  var ca = D.closest_approach[j];
  var td = el('td', {}, tr, cm(ca.distance) + ', ' + bodyName(ca.body) + ' at ' + ca.t.toFixed(2) + ' s ');
  var go = el('button', {type: 'button', 'class': 'goto'}, td, 'go');
  go.addEventListener('click', function () { pause(); seekTime(ca.t); });
  return {now: now, who: who};
});
var flagBox = el('div', {style: 'margin-top:3px'}, info);
var flagEls = FLAGS.map(function (f) { return el('span', {'class': 'flag'}, flagBox, f.label); });
// Contacts (Metrics::contacts), the first few with a jump.
if (D.contacts.length) {
  var cbox = el('div', {style: 'margin-top:3px'}, info, D.contacts.length + ' contact(s): ');
  D.contacts.slice(0, 4).forEach(function (ct) {
    var sp = el('span', {'class': 'contact-entry'}, cbox, 't ' + ct.t.toFixed(2) + ' s ' + ct.obstacle + ' link ' + ct.link +
                (ct['static'] ? ' static' : ' moving') + ', approach ' + (100 * ct.approach_speed_m_s).toFixed(1) + ' cm/s ');
    var go = el('button', {type: 'button'}, sp, 'go');
    go.addEventListener('click', function () { pause(); seekTime(ct.t); });
    sp.appendChild(document.createTextNode(' '));
  });
  if (D.contacts.length > 4) { cbox.appendChild(document.createTextNode('...')); }
}
el('div', {style: 'color:#666'}, info, 'replayed at ' + (D.frames > 1 ? (1 / ((T1 - T0) / (NF - 1))).toFixed(0) : '-') +
   ' Hz: ' + NF + ' of ' + D.source_samples + ' samples (every ' + D.stride + 'th); layers: ' + D.layers);

// ---- frame update ----
var frame = -1;
var RED = new THREE.Color(0xd00000);
var tmpA = new THREE.Vector3(), tmpB = new THREE.Vector3(), tmpD = new THREE.Vector3(), tmpC = new THREE.Color();
function showFrame(f) {
  frame = f;
  for (var b = 0; b < NB; ++b) {
    setPose(bodies[b], D.body_pose, (f * NB + b) * 7);
    bodies[b].userData.material.color.copy(bodies[b].userData.colour);
  }
  for (var j = 0; j < NO; ++j) {
    setPose(obstacles[j], D.obstacle_pose, (f * NO + j) * 7);
    var k = (f * NO + j) * 8, c = D.closest, d = c[k + 6], body = c[k + 7];
    var g = closest[j], u = g.userData;
    tmpA.set(c[k], c[k + 1], c[k + 2]);
    tmpB.set(c[k + 3], c[k + 4], c[k + 5]);
    u.a.position.copy(tmpA);
    u.b.position.copy(tmpB);
    tmpD.subVectors(tmpB, tmpA);
    var len = tmpD.length();
    u.rod.visible = len > 1e-6;
    if (u.rod.visible) {
      u.rod.position.addVectors(tmpA, tmpB).multiplyScalar(0.5);
      u.rod.quaternion.setFromUnitVectors(Y, tmpD.normalize());
      u.rod.scale.set(1, len, 1);
    }
    g.visible = d !== null && body >= 0;
    distanceColour(d, u.material.color);
    // A body within 5 cm of an obstacle turns red, fully at contact.
    if (d !== null && body >= 0 && d < 0.05) {
      bodies[body].userData.material.color.lerp(RED, d <= 0 ? 0.9 : 0.6 * (1 - d / 0.05) + 0.2);
    }
    rows[j].now.textContent = cm(d);
    rows[j].now.style.color = '#' + distanceColour(d, tmpC).getHexString();
    rows[j].who.textContent = bodyName(body);
  }
  tool.position.set(D.ee[3 * f], D.ee[3 * f + 1], D.ee[3 * f + 2]);
  pathDone.geometry.setDrawRange(0, f + 1);
  var fl = D.flags[f];
  FLAGS.forEach(function (x, i) {
    var on = (fl & x.bit) !== 0;
    flagEls[i].className = on ? 'flag on' : 'flag';
    flagEls[i].style.background = on ? x.colour : '';
  });
  infoNow.textContent = 't = ' + D.t[f].toFixed(3) + ' s \u00b7 d0 = ' + cm(D.d0[f]) + ' \u00b7 d_min = ' + cm(D.d_min[f]);
  timeLabel.textContent = 't = ' + D.t[f].toFixed(2) + ' / ' + T1.toFixed(2) + ' s';
  slider.value = String(f);
  plotDirty = true;
}
function frameAt(t) {
  var lo = 0, hi = NF - 1;
  if (t <= D.t[0]) { return 0; }
  while (lo < hi) {
    var mid = (lo + hi + 1) >> 1;
    if (D.t[mid] <= t) { lo = mid; } else { hi = mid - 1; }
  }
  return lo;
}

// ---- playback ----
var playing = false, speed = 1, simTime = T0, lastWall = null, renders = 0;
function setPlaying(p) {
  playing = p;
  lastWall = null;
  playBtn.textContent = p ? 'Pause' : 'Play';
}
function pause() { setPlaying(false); }
function seekTime(t) { simTime = Math.max(T0, Math.min(T1, t)); showFrame(frameAt(simTime)); }
playBtn.addEventListener('click', function () {
  if (!playing && frame >= NF - 1) { seekTime(T0); }
  setPlaying(!playing);
});
slider.addEventListener('input', function () { pause(); simTime = D.t[Number(slider.value)]; showFrame(Number(slider.value)); });
speedSel.addEventListener('change', function () { speed = Number(speedSel.value); });
document.addEventListener('keydown', function (e) {
  if (e.code === 'Space' && e.target.tagName !== 'BUTTON') { e.preventDefault(); playBtn.click(); }
});

// ---- the distance plot ----
var plotDirty = true;
var PL = 78, PR = 12, PT = 22, ROW = 11, NROWS = FLAGS.length, PB = 30 + NROWS * ROW;
var ymin = 0, ymax = 0;
SERIES.forEach(function (s) {
  D[s.key].forEach(function (v) { if (v !== null) { ymin = Math.min(ymin, v); ymax = Math.max(ymax, v); } });
});
if (ymax <= ymin) { ymax = ymin + 1; }
ymax *= 1.05;
function plotGeometry() {
  var w = plot.clientWidth, h = plot.clientHeight;
  return {w: w, h: h, x0: PL, x1: w - PR, y0: PT, y1: h - PB};
}
function xOf(g, t) { return g.x0 + (g.x1 - g.x0) * (T1 > T0 ? (t - T0) / (T1 - T0) : 0); }
function yOf(g, v) { return g.y1 - (g.y1 - g.y0) * (v - ymin) / (ymax - ymin); }
// The smallest of 1, 2, 5 x 10^k giving at most `most` intervals over `range`.
function niceStep(range, most) {
  var p = Math.pow(10, Math.floor(Math.log10(range / most)));
  var steps = [1, 2, 5, 10];
  for (var i = 0; i < steps.length; ++i) { if (range / (steps[i] * p) <= most) { return steps[i] * p; } }
  return 10 * p;
}
function drawPlot() {
  plotDirty = false;
  var dpr = window.devicePixelRatio || 1, g = plotGeometry();
  if (plot.width !== Math.round(g.w * dpr) || plot.height !== Math.round(g.h * dpr)) {
    plot.width = Math.round(g.w * dpr);
    plot.height = Math.round(g.h * dpr);
  }
  var c = plot.getContext('2d');
  c.setTransform(dpr, 0, 0, dpr, 0, 0);
  c.clearRect(0, 0, g.w, g.h);
  c.font = '11px sans-serif';
  // Axes and ticks.
  c.strokeStyle = '#ccc'; c.fillStyle = '#444'; c.lineWidth = 1;
  var step = niceStep(ymax - ymin, 6);
  c.textAlign = 'right'; c.textBaseline = 'middle';
  for (var v = Math.ceil(ymin / step) * step; v <= ymax; v += step) {
    var y = yOf(g, v);
    c.beginPath(); c.moveTo(g.x0, y); c.lineTo(g.x1, y); c.stroke();
    c.fillText((100 * v).toFixed(step < 0.01 ? 1 : 0) + ' cm', g.x0 - 4, y);
  }
  var tstep = niceStep(Math.max(1e-3, T1 - T0), 12);
  c.textAlign = 'center'; c.textBaseline = 'top';
  for (var t = Math.ceil(T0 / tstep) * tstep; t <= T1 + 1e-9; t += tstep) {
    var x = xOf(g, t);
    c.beginPath(); c.moveTo(x, g.y0); c.lineTo(x, g.y1); c.stroke();
    c.fillText(t.toFixed(tstep < 1 ? 1 : 0), x, g.y1 + 2);
  }
  c.fillText('t (s)', g.x1 - 12, g.y1 + 12);
  // Samples in contact (d_min <= 0), shaded.
  c.fillStyle = 'rgba(208,0,0,0.12)';
  for (var fc = 0; fc < NF; ++fc) {
    if (D.d_min[fc] !== null && D.d_min[fc] <= 0) {
      var xa0 = xOf(g, D.t[Math.max(0, fc - 1)]), xb0 = xOf(g, D.t[Math.min(NF - 1, fc + 1)]);
      c.fillRect(xa0, g.y0, Math.max(1, (xb0 - xa0) / 2), g.y1 - g.y0);
    }
  }
  c.strokeStyle = '#888';
  c.strokeRect(g.x0, g.y0, g.x1 - g.x0, g.y1 - g.y0);
  if (ymin < 0) { c.strokeStyle = '#d00000'; c.beginPath(); c.moveTo(g.x0, yOf(g, 0)); c.lineTo(g.x1, yOf(g, 0)); c.stroke(); }
  // Series.
  SERIES.forEach(function (s) {
    var a = D[s.key], pen = false;
    c.strokeStyle = s.colour; c.lineWidth = 1.6; c.setLineDash(s.dash);
    c.beginPath();
    for (var f = 0; f < NF; ++f) {
      if (a[f] === null) { pen = false; continue; }
      var px = xOf(g, D.t[f]), py = yOf(g, a[f]);
      if (pen) { c.lineTo(px, py); } else { c.moveTo(px, py); pen = true; }
    }
    c.stroke();
  });
  c.setLineDash([]);
  // Key above the data.
  c.textAlign = 'left'; c.textBaseline = 'middle';
  var kx = g.x0;
  SERIES.forEach(function (s) {
    c.strokeStyle = s.colour; c.lineWidth = 2; c.setLineDash(s.dash);
    c.beginPath(); c.moveTo(kx, PT / 2); c.lineTo(kx + 18, PT / 2); c.stroke();
    c.setLineDash([]);
    c.fillStyle = '#222'; c.fillText(s.label, kx + 22, PT / 2);
    kx += 30 + c.measureText(s.label).width;
  });
  // Timeline rows: what the layers did, and the contacts.
  var ty = g.y1 + 24;
  FLAGS.forEach(function (fl, i) {
    var y0 = ty + i * ROW;
    c.fillStyle = '#555'; c.textAlign = 'right';
    c.fillText(fl.label, g.x0 - 4, y0 + ROW / 2);
    c.fillStyle = '#f0f0f0'; c.fillRect(g.x0, y0 + 1, g.x1 - g.x0, ROW - 2);
    c.fillStyle = fl.colour;
    (D.intervals[fl.key] || []).forEach(function (iv) {
      var xa = xOf(g, iv[0]), xb = Math.max(xa + 2, xOf(g, iv[1]));
      c.fillRect(xa, y0 + 1, xb - xa, ROW - 2);
    });
    if (fl.key === 'contact') {
      D.contacts.forEach(function (ct) {
        var x = xOf(g, ct.t);
        c.beginPath(); c.moveTo(x, y0 + ROW); c.lineTo(x - 4, y0 - 3); c.lineTo(x + 4, y0 - 3); c.closePath(); c.fill();
      });
    }
  });
  // Cursor.
  if (frame >= 0) {
    var cx = xOf(g, D.t[frame]);
    c.strokeStyle = '#000'; c.lineWidth = 1.2;
    c.beginPath(); c.moveTo(cx, g.y0); c.lineTo(cx, ty + NROWS * ROW); c.stroke();
  }
}
var dragging = false;
function seekFromPlot(e) {
  var g = plotGeometry(), r = plot.getBoundingClientRect();
  var x = Math.max(g.x0, Math.min(g.x1, e.clientX - r.left));
  pause();
  seekTime(T0 + (x - g.x0) / (g.x1 - g.x0) * (T1 - T0));
}
plot.addEventListener('mousedown', function (e) { dragging = true; seekFromPlot(e); });
window.addEventListener('mousemove', function (e) { if (dragging) { seekFromPlot(e); } });
window.addEventListener('mouseup', function () { dragging = false; });

// ---- layout and the loop ----
function resize() {
  var w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  // Shift the picture right by half the info panel, so that it does not hide the middle.
  var shift = Math.min(info.offsetWidth + 8, 0.4 * w) / 2;
  camera.setViewOffset(w, h, -shift, 0, w, h);
  camera.updateProjectionMatrix();
  plotDirty = true;
}
window.addEventListener('resize', resize);
resize();
resetView();
function tick(now) {
  if (playing) {
    if (lastWall !== null) { simTime += (now - lastWall) / 1000 * speed; }
    lastWall = now;
    if (simTime >= T1) { simTime = T1; setPlaying(false); }
    var f = frameAt(simTime);
    if (f !== frame) { showFrame(f); }
  }
  controls.update();
  renderer.render(scene, camera);
  renders += 1;
  if (plotDirty) { drawPlot(); }
  window.requestAnimationFrame(tick);
}

// ---- start, self-check, the read-only state for tests ----
var params = new URLSearchParams(window.location.search);
if (params.has('speed')) { speed = Number(params.get('speed')) || 1; speedSel.value = String(speed); }
seekTime(params.has('t') ? Number(params.get('t')) : T0);
function countKind(kind) {
  var n = 0;
  scene.traverse(function (o) { if (o.userData && o.userData.kind === kind) { n += 1; } });
  return n;
}
var expectedFrames = Math.ceil(D.source_samples / D.stride) + ((D.source_samples - 1) % D.stride !== 0 ? 1 : 0);
var problems = [];
if (NF !== D.frames) { problems.push('frames ' + NF + ' != ' + D.frames); }
if (D.source_samples > 0 && NF !== expectedFrames) { problems.push('frames ' + NF + ' != expected ' + expectedFrames); }
if (NB < 1 || countKind('arm-body') !== NB) { problems.push('arm bodies in the scene ' + countKind('arm-body') + ' != ' + NB); }
if (countKind('obstacle') !== NO) { problems.push('obstacles in the scene ' + countKind('obstacle') + ' != ' + NO); }
if (D.body_pose.length !== NF * NB * 7) { problems.push('body poses ' + D.body_pose.length); }
if (D.obstacle_pose.length !== NF * NO * 7) { problems.push('obstacle poses ' + D.obstacle_pose.length); }
if (D.closest.length !== NF * NO * 8) { problems.push('closest pairs ' + D.closest.length); }
renderer.render(scene, camera);
if (renderer.info.render.calls < NB) { problems.push('draw calls ' + renderer.info.render.calls); }
if (errors.length) { problems.push('errors: ' + errors.join('; ')); }
var selfCheck = problems.length ? 'fail: ' + problems.join(', ') : 'ok';
document.body.setAttribute('data-selfcheck', selfCheck);
document.body.setAttribute('data-frames', String(NF));
document.body.setAttribute('data-bodies', String(countKind('arm-body')));
document.body.setAttribute('data-obstacles', String(countKind('obstacle')));
document.body.setAttribute('data-source-samples', String(D.source_samples));
window.replayState = Object.freeze({
  get ready() { return true; },
  get selfCheck() { return selfCheck; },
  get frame() { return frame; },
  get frames() { return NF; },
  get time() { return D.t[frame]; },
  get playing() { return playing; },
  get speed() { return speed; },
  get renders() { return renders; },
  get sourceSamples() { return D.source_samples; },
  get stride() { return D.stride; },
  get bodies() { return countKind('arm-body'); },
  get obstacles() { return countKind('obstacle'); },
  get errors() { return errors.slice(); },
  bodyPosition: function (b) { var p = bodies[b].position; return [p.x, p.y, p.z]; },
  obstaclePosition: function (j) { var p = obstacles[j].position; return [p.x, p.y, p.z]; },
  cameraPosition: function () { return [camera.position.x, camera.position.y, camera.position.z]; }
});
if (params.get('play') === '1') { setPlaying(true); }
window.requestAnimationFrame(tick);
})();
