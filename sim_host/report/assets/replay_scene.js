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

// The cell (constant): the mounting plane as a translucent sheet at plane_z, the fixed shapes in
// grey with their edges, the keep-out zones as red wire boxes (orange: tool-only zones).
var cell = D.cell || {mounting_plane: false, plane_z: 0, shapes: [], zones: []};
var cellObjects = [];
if (cell.mounting_plane) {
  var sheet = new THREE.Mesh(new THREE.PlaneBufferGeometry(2, 2),
                             new THREE.MeshBasicMaterial({color: 0x9aa5b1, transparent: true, opacity: 0.18,
                                                          depthWrite: false, side: THREE.DoubleSide}));
  sheet.position.z = cell.plane_z;
  sheet.userData = {kind: 'cell-plane', name: 'mounting plane'};
  scene.add(sheet);
  cellObjects.push(sheet);
}
cell.shapes.forEach(function (c) {
  var mat = new THREE.MeshLambertMaterial({color: 0x7d7f86, transparent: true, opacity: 0.6, depthWrite: false,
                                           side: THREE.DoubleSide});
  var g = makeShape(c, mat, true);
  setPose(g, c.pose, 0);
  g.userData = {kind: 'cell-shape', name: c.name};
  g.renderOrder = 1;
  scene.add(g);
  cellObjects.push(g);
});
cell.zones.forEach(function (z) {
  var h = z.half_extents;
  var geo = new THREE.BoxBufferGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
  var g = new THREE.Group();
  var colour = z.tool_only ? 0xf28e2b : 0xd62728;
  g.add(new THREE.Mesh(geo, new THREE.MeshBasicMaterial({color: colour, transparent: true, opacity: 0.08,
                                                         depthWrite: false, side: THREE.DoubleSide})));
  g.add(new THREE.LineSegments(new THREE.EdgesGeometry(geo), new THREE.LineBasicMaterial({color: colour})));
  setPose(g, z.pose, 0);
  g.userData = {kind: 'cell-zone', name: z.name};
  g.renderOrder = 1;
  scene.add(g);
  cellObjects.push(g);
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
  if (cell.shapes.length) { rows.push(['cell shape', '#7d7f86']); }
  if (cell.zones.length) { rows.push(['keep-out zone (arm, tool only)', '#d62728,#f28e2b']); }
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

