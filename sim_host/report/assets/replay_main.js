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
var cellWanted = (cell.mounting_plane ? 1 : 0) + cell.shapes.length + cell.zones.length;
var cellDrawn = countKind('cell-plane') + countKind('cell-shape') + countKind('cell-zone');
if (cellDrawn !== cellWanted) { problems.push('cell elements in the scene ' + cellDrawn + ' != ' + cellWanted); }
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
  get cellShapes() { return countKind('cell-shape'); },
  get cellZones() { return countKind('cell-zone'); },
  get errors() { return errors.slice(); },
  bodyPosition: function (b) { var p = bodies[b].position; return [p.x, p.y, p.z]; },
  obstaclePosition: function (j) { var p = obstacles[j].position; return [p.x, p.y, p.z]; },
  cameraPosition: function () { return [camera.position.x, camera.position.y, camera.position.z]; }
});
if (params.get('play') === '1') { setPlaying(true); }
window.requestAnimationFrame(tick);
