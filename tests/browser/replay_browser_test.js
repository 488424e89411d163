#!/usr/bin/env node
// Opens an ivpf-sim replay (SCENARIO_PLANNER.html) in headless Chromium and checks it for real:
//   1. the page loads with no console errors and no uncaught exceptions;
//   2. its self-check passes, its frame count is the CSV's sample count decimated as the writer
//      documents (every k-th sample at <= 50 Hz, and the last), and the scene holds the expected
//      number of arm bodies and obstacles;
//   3. a screenshot is not blank (pixels differ from the page's background);
//   4. clicking Play (a real mouse event) advances the replay's time, moves the hand and changes
//      the rendered pixels; with --moving J, obstacle J has moved;
//   5. a mouse drag over the 3D view orbits the camera.
// Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe: fd 3 in,
// fd 4 out, messages separated by NUL), so nothing but Node.js and Debian's chromium is needed.
//
//   node replay_browser_test.js --html PAGE --csv CSV --bodies N --obstacles M [--chromium PATH]
//                               [--shots DIR] [--moving OBSTACLE_INDEX]
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const zlib = require('zlib');
const {spawn} = require('child_process');

function fail(msg) {
  console.error('FAIL: ' + msg);
  process.exit(1);
}

// ---- arguments ----
const args = {chromium: process.env.IVPF_CHROMIUM || '/usr/bin/chromium', shots: ''};
for (let i = 2; i < process.argv.length; i += 2) {
  const k = process.argv[i].replace(/^--/, '');
  if (i + 1 >= process.argv.length) { fail('missing value for ' + process.argv[i]); }
  args[k] = process.argv[i + 1];
}
for (const k of ['html', 'csv', 'bodies', 'obstacles']) {
  if (!args[k]) { fail('--' + k + ' is required'); }
}
try {
  fs.accessSync(args.chromium, fs.constants.X_OK);
} catch (e) {
  fail('chromium not found at ' + args.chromium + ': install Debian\'s chromium package ' +
       '(scripts/install-deps --browser) or set IVPF_CHROMIUM');
}

// ---- the CSV: sample count and the decimation the writer applies ----
function expectedFrames(csvPath) {
  const lines = fs.readFileSync(csvPath, 'utf8').trim().split('\n');
  const t = lines.slice(1).map((l) => Number(l.split(',')[0]));
  const n = t.length;
  let stride = 1;
  if (n >= 2) {
    const dt = (t[n - 1] - t[0]) / (n - 1);
    if (dt > 0) { stride = Math.max(1, Math.floor(1 / (50 * dt) + 1e-9)); }
  }
  let frames = Math.ceil(n / stride);
  if ((n - 1) % stride !== 0) { frames += 1; }
  return {samples: n, stride: stride, frames: frames};
}

// ---- a small PNG decoder (8-bit RGB/RGBA, not interlaced: what Chromium writes) ----
function decodePng(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) { throw new Error('not a PNG'); }
  let off = 8, width = 0, height = 0, colourType = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('ascii', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) { throw new Error('unsupported PNG (bit depth / interlace)'); }
      colourType = data[9];
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    off += 12 + len;
  }
  const bpp = colourType === 6 ? 4 : colourType === 2 ? 3 : 0;
  if (!bpp) { throw new Error('unsupported PNG colour type ' + colourType); }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride), cur = Buffer.alloc(stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    raw.copy(cur, 0, y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      let v = cur[x];
      if (filter === 1) { v += a; } else if (filter === 2) { v += b; } else if (filter === 3) {
        v += (a + b) >> 1;
      } else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[x] = v & 0xff;
    }
    for (let x = 0; x < width; ++x) {
      const o = (y * width + x) * 4;
      out[o] = cur[x * bpp]; out[o + 1] = cur[x * bpp + 1]; out[o + 2] = cur[x * bpp + 2];
      out[o + 3] = bpp === 4 ? cur[x * bpp + 3] : 255;
    }
    cur.copy(prev);
  }
  return {width, height, data: out};
}
// Pixels of a region that differ from a colour, or between two images, by more than `tol` per channel.
function countDiffering(img, region, fn) {
  let n = 0;
  for (let y = region.y0; y < region.y1; ++y) {
    for (let x = region.x0; x < region.x1; ++x) {
      if (fn((y * img.width + x) * 4)) { n += 1; }
    }
  }
  return n;
}

// ---- the DevTools protocol over the pipe ----
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'ivpf-replay-browser-'));
const chrome = spawn(args.chromium, [
  '--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--remote-debugging-pipe', '--user-data-dir=' + userDir, '--window-size=1280,860',
  '--no-first-run', '--no-default-browser-check', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-quic', '--disable-default-apps',
  '--mute-audio', 'about:blank'], {stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe']});
let chromeStderr = '';
chrome.stderr.on('data', (d) => { chromeStderr += d; });
const toChrome = chrome.stdio[3], fromChrome = chrome.stdio[4];
let nextId = 1;
const pending = new Map();
const listeners = [];
let inbuf = Buffer.alloc(0);
fromChrome.on('data', (chunk) => {
  inbuf = Buffer.concat([inbuf, chunk]);
  let z;
  while ((z = inbuf.indexOf(0)) >= 0) {
    const msg = JSON.parse(inbuf.subarray(0, z).toString('utf8'));
    inbuf = inbuf.subarray(z + 1);
    if (msg.id !== undefined && pending.has(msg.id)) {
      const p = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) { p.reject(new Error(p.method + ': ' + JSON.stringify(msg.error))); } else { p.resolve(msg.result); }
    } else if (msg.method) {
      listeners.forEach((l) => l(msg));
    }
  }
});
chrome.on('exit', (code, signal) => {
  for (const p of pending.values()) {
    p.reject(new Error('chromium exited (' + (code !== null ? code : signal) + ')\n' + chromeStderr));
  }
  pending.clear();
});
function send(method, params, sessionId) {
  const id = nextId++;
  const msg = {id, method, params: params || {}};
  if (sessionId) { msg.sessionId = sessionId; }
  toChrome.write(JSON.stringify(msg) + '\0');
  return new Promise((resolve, reject) => { pending.set(id, {resolve, reject, method}); });
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function main() {
  const expected = expectedFrames(args.csv);
  const wantBodies = Number(args.bodies), wantObstacles = Number(args.obstacles);
  const {targetId} = await send('Target.createTarget', {url: 'about:blank'});
  const {sessionId} = await send('Target.attachToTarget', {targetId, flatten: true});
  const cmd = (m, p) => send(m, p, sessionId);
  const problems = [];
  let loaded = false;
  listeners.push((msg) => {
    if (msg.sessionId !== sessionId) { return; }
    if (msg.method === 'Runtime.consoleAPICalled' && (msg.params.type === 'error' || msg.params.type === 'assert')) {
      problems.push('console.' + msg.params.type + ': ' + msg.params.args.map((a) => a.value || a.description).join(' '));
    } else if (msg.method === 'Runtime.exceptionThrown') {
      const d = msg.params.exceptionDetails;
      problems.push('exception: ' + (d.exception && d.exception.description || d.text) + ' at line ' + d.lineNumber);
    } else if (msg.method === 'Log.entryAdded' && msg.params.entry.level === 'error') {
      problems.push('log error: ' + msg.params.entry.text + ' (' + (msg.params.entry.url || '') + ')');
    } else if (msg.method === 'Page.loadEventFired') {
      loaded = true;
    }
  });
  await cmd('Runtime.enable');
  await cmd('Log.enable');
  await cmd('Page.enable');
  await cmd('Emulation.setDeviceMetricsOverride', {width: 1280, height: 860, deviceScaleFactor: 1, mobile: false});
  const url = 'file://' + path.resolve(args.html);
  await cmd('Page.navigate', {url});
  const evaluate = async (expr) => {
    const r = await cmd('Runtime.evaluate', {expression: expr, returnByValue: true});
    if (r.exceptionDetails) { throw new Error(expr + ': ' + JSON.stringify(r.exceptionDetails)); }
    return r.result.value;
  };
  const t0 = Date.now();
  while (!(loaded && await evaluate('!!(window.replayState && window.replayState.ready && window.replayState.renders > 2)'))) {
    if (Date.now() - t0 > 30000) { throw new Error('the page did not become ready in 30 s; problems: ' + problems.join('; ')); }
    await sleep(100);
  }
  console.log('loaded ' + url + ' in ' + (Date.now() - t0) + ' ms');

  const state = async () => evaluate('(function(s){return {selfCheck: s.selfCheck, frame: s.frame, frames: s.frames,' +
    ' time: s.time, playing: s.playing, bodies: s.bodies, obstacles: s.obstacles, sourceSamples: s.sourceSamples,' +
    ' stride: s.stride, renders: s.renders, hand: s.bodyPosition(s.bodies - 1)};})(window.replayState)');
  const before = await state();
  console.log('state before play: ' + JSON.stringify(before));
  const check = (ok, what) => { console.log((ok ? 'ok   ' : 'FAIL ') + what); if (!ok) { problems.push(what); } };
  check(before.selfCheck === 'ok', 'page self-check: ' + before.selfCheck);
  check(before.sourceSamples === expected.samples, 'samples in the page ' + before.sourceSamples + ' == CSV rows ' + expected.samples);
  check(before.stride === expected.stride, 'decimation stride ' + before.stride + ' == ' + expected.stride + ' (<= 50 Hz)');
  check(before.frames === expected.frames, 'frames drawn ' + before.frames + ' == expected from the CSV ' + expected.frames);
  check(before.bodies === wantBodies, 'arm bodies in the scene ' + before.bodies + ' == ' + wantBodies);
  check(before.obstacles === wantObstacles, 'obstacles in the scene ' + before.obstacles + ' == ' + wantObstacles);
  check(before.frame === 0 && before.playing === false, 'starts paused at frame 0');

  // The 3D view is the page minus the control bar and the plot; sample its middle region,
  // away from the info panel and the legend.
  const view = await evaluate('(function(){var r=document.querySelector("#view canvas").getBoundingClientRect();' +
    'return {x:r.left,y:r.top,w:r.width,h:r.height};})()');
  const region = {x0: Math.round(view.x + view.w * 0.3), x1: Math.round(view.x + view.w * 0.7),
                  y0: Math.round(view.y + view.h * 0.1), y1: Math.round(view.y + view.h * 0.95)};
  const shot = async (name) => {
    const r = await cmd('Page.captureScreenshot', {format: 'png'});
    const buf = Buffer.from(r.data, 'base64');
    if (args.shots) { fs.mkdirSync(args.shots, {recursive: true}); fs.writeFileSync(path.join(args.shots, name), buf); }
    return decodePng(buf);
  };
  const img0 = await shot('replay_before.png');
  const bg = [0xf2, 0xf3, 0xf5];
  const area = (region.x1 - region.x0) * (region.y1 - region.y0);
  const drawn = countDiffering(img0, region, (o) =>
    Math.abs(img0.data[o] - bg[0]) > 24 || Math.abs(img0.data[o + 1] - bg[1]) > 24 || Math.abs(img0.data[o + 2] - bg[2]) > 24);
  check(drawn > area * 0.03, 'screenshot not blank: ' + drawn + ' of ' + area + ' pixels of the 3D view differ from the background');

  // Press Play with a real mouse click on the button.
  const btn = await evaluate('(function(){var r=document.getElementById("play").getBoundingClientRect();' +
    'return {x:r.left+r.width/2,y:r.top+r.height/2};})()');
  for (const type of ['mouseMoved', 'mousePressed', 'mouseReleased']) {
    await cmd('Input.dispatchMouseEvent', {type, x: btn.x, y: btn.y, button: 'left', clickCount: 1});
  }
  await sleep(2500);
  const after = await state();
  console.log('state after play: ' + JSON.stringify(after));
  const moved = Math.hypot(after.hand[0] - before.hand[0], after.hand[1] - before.hand[1], after.hand[2] - before.hand[2]);
  check(after.time > before.time + 0.3, 'Play advanced the time: ' + before.time + ' s -> ' + after.time + ' s');
  check(after.frame > before.frame, 'frame advanced: ' + before.frame + ' -> ' + after.frame);
  check(moved > 0.005, 'the hand moved ' + (1000 * moved).toFixed(1) + ' mm');
  if (args.moving !== undefined) {
    const j = Number(args.moving);
    const p0 = await evaluate('window.replayState.obstaclePosition(' + j + ')');
    await evaluate('document.getElementById("time").value = "0"; document.getElementById("time").dispatchEvent(new Event("input")); 0');
    const pStart = await evaluate('window.replayState.obstaclePosition(' + j + ')');
    const om = Math.hypot(p0[0] - pStart[0], p0[1] - pStart[1], p0[2] - pStart[2]);
    check(om > 0.01, 'moving obstacle ' + j + ' is ' + (1000 * om).toFixed(1) + ' mm from its start at t = ' + after.time + ' s');
    await evaluate('document.getElementById("time").value = "' + after.frame + '"; document.getElementById("time").dispatchEvent(new Event("input")); 0');
  }
  const img1 = await shot('replay_after.png');
  const changed = countDiffering(img1, region, (o) =>
    Math.abs(img1.data[o] - img0.data[o]) > 24 || Math.abs(img1.data[o + 1] - img0.data[o + 1]) > 24 ||
    Math.abs(img1.data[o + 2] - img0.data[o + 2]) > 24);
  check(changed > 200, 'the rendered arm changed: ' + changed + ' pixels of the 3D view differ after playing');
  // Orbit: a left-button drag across the 3D view turns the camera about its target.
  const cam0 = await evaluate('window.replayState.cameraPosition()');
  const cx = view.x + view.w * 0.6, cy = view.y + view.h * 0.5;
  await cmd('Input.dispatchMouseEvent', {type: 'mouseMoved', x: cx, y: cy});
  await cmd('Input.dispatchMouseEvent', {type: 'mousePressed', x: cx, y: cy, button: 'left', buttons: 1, clickCount: 1});
  for (let k = 1; k <= 10; ++k) {
    await cmd('Input.dispatchMouseEvent', {type: 'mouseMoved', x: cx + 15 * k, y: cy, button: 'left', buttons: 1});
  }
  await cmd('Input.dispatchMouseEvent', {type: 'mouseReleased', x: cx + 150, y: cy, button: 'left', buttons: 1, clickCount: 1});
  await sleep(300);
  const cam1 = await evaluate('window.replayState.cameraPosition()');
  const turned = Math.hypot(cam1[0] - cam0[0], cam1[1] - cam0[1], cam1[2] - cam0[2]);
  check(turned > 0.05, 'dragging orbits the camera: it moved ' + (1000 * turned).toFixed(0) + ' mm');
  check(problems.filter((p) => /^(console|exception|log)/.test(p)).length === 0, 'no console errors or exceptions');
  try { await send('Browser.close'); } catch (e) { /* it exits */ }
  return problems;
}

// Ends the browser (politely, then for sure) and removes its profile.
async function finish() {
  const exited = new Promise((r) => { if (chrome.exitCode !== null) { r(); } else { chrome.once('exit', r); } });
  await Promise.race([exited, sleep(3000)]);
  if (chrome.exitCode === null) { chrome.kill('SIGKILL'); await Promise.race([exited, sleep(2000)]); }
  try {
    fs.rmSync(userDir, {recursive: true, force: true, maxRetries: 5, retryDelay: 200});
  } catch (e) {
    console.error('note: could not remove ' + userDir + ': ' + e.message);
  }
}

const guard = setTimeout(() => { chrome.kill('SIGKILL'); fail('timed out after 90 s'); }, 90000);
main().then(async (problems) => {
  clearTimeout(guard);
  await finish();
  if (problems.length) { fail(problems.length + ' problem(s):\n  ' + problems.join('\n  ')); }
  console.log('PASS');
  process.exit(0);
}, async (e) => {
  clearTimeout(guard);
  chrome.kill('SIGKILL');
  await finish();
  fail(e.stack || String(e));
});
