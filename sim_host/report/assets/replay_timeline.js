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

