// glovebake view: plays every animation of one baked .glb in the browser, with three.js.
//
// The page is one file (docs/viewer.md): three.js comes from an import map of data: URLs put
// in at build time, the .glb from the base64 text in #glovebake-glb (up to the inline limit)
// or, above it, from the .glb beside the page, which a page opened from disk may not read by
// itself: it then asks for the file (a file picker, or dropped on the page).
//
// Poses are never decimated: every take is played from its own keys, at every frame. Posing
// evaluates each track's interpolant at the current time (a cached key search, so scrubbing
// a one-hour take costs the same as a short one) and sets the nodes directly.
//
// Live (config.live, the page served by `capture --live`): the .glb is the rest-pose hand from
// the server, and the frames of its event stream (config.live) set the segment nodes' own
// translation and rotation as they come; the curves panel shows the last seconds of sensors.
//
// window.glovebakeView is the page's state for tests and the console (tests/external/view_check.mjs).

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const config = JSON.parse($('glovebake-config').textContent);
document.title = `${config.name} — glovebake view`;

const view = {
  ready: false,        // the file is loaded and the first frame is drawn
  error: null,         // what went wrong, when something did
  takes: [],           // [{name, fps, frames, duration}] in the file's order
  take: -1,            // the take shown
  frame: 0,            // the frame the slider shows
  renderedFrame: -1,   // the frame of the last image drawn
  renders: 0,          // images drawn so far
  hover: '',           // the segment under the pointer
  handBox: () => null, // the hand's box on the screen, CSS px: {x, y, width, height}
  live: null,          // live mode: {connected, hello, received, frame, time_s, rate_hz}
};
window.glovebakeView = view;

// ---- the .glb's bytes ----------------------------------------------------------------------

const kBase64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';

/// RFC 4648 base64 (padded, no whitespace, as glovebake view writes it) to bytes.
function decode_base64(text) {
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
  const table = new Uint8Array(256).fill(255);
  for (let i = 0; i < kBase64.length; ++i) table[kBase64.charCodeAt(i)] = i;
  let n = text.length;
  while (n > 0 && text.charCodeAt(n - 1) === 61) --n;  // '='
  const out = new Uint8Array(Math.floor((n * 3) / 4));
  let o = 0;
  let i = 0;
  for (; i + 4 <= n; i += 4) {
    const v = (table[text.charCodeAt(i)] << 18) | (table[text.charCodeAt(i + 1)] << 12) |
              (table[text.charCodeAt(i + 2)] << 6) | table[text.charCodeAt(i + 3)];
    out[o++] = v >> 16;
    out[o++] = (v >> 8) & 255;
    out[o++] = v & 255;
  }
  if (n - i === 2) {
    out[o++] = (table[text.charCodeAt(i)] << 2) | (table[text.charCodeAt(i + 1)] >> 4);
  } else if (n - i === 3) {
    const v = (table[text.charCodeAt(i)] << 10) | (table[text.charCodeAt(i + 1)] << 4) |
              (table[text.charCodeAt(i + 2)] >> 2);
    out[o++] = v >> 8;
    out[o++] = v & 255;
  }
  return out;
}

function show_message(text) {
  $('message-text').textContent = text;
  $('message').hidden = false;
}

/// A page opened from disk (file:) may not read other files by itself; over http it fetches
/// the .glb beside it. Either way the user can pick or drop the file.
function ask_for_file(reason) {
  show_message(reason);
  $('pick-name').textContent = config.name;
  $('pick').hidden = false;
  return new Promise((resolve) => {
    const take = (file) => {
      if (!file) return;
      $('message-text').textContent = `reading ${file.name} (${(file.size / 1e6).toFixed(1)} MB)…`;
      $('pick').hidden = true;
      resolve(file.arrayBuffer());
    };
    $('pick-file').addEventListener('change', (e) => take(e.target.files[0]));
    const stage = $('message');
    stage.addEventListener('dragover', (e) => {
      e.preventDefault();
      stage.classList.add('dragging');
    });
    stage.addEventListener('dragleave', () => stage.classList.remove('dragging'));
    stage.addEventListener('drop', (e) => {
      e.preventDefault();
      stage.classList.remove('dragging');
      take(e.dataTransfer.files[0]);
    });
  });
}

async function glb_bytes() {
  if (config.inline) {
    const bytes = decode_base64($('glovebake-glb').textContent);
    $('glovebake-glb').textContent = '';  // the text is as large as the file: let it go
    return bytes.buffer;
  }
  const size = `${(config.bytes / 1e6).toFixed(0)} MB`;
  if (location.protocol === 'file:') {
    return ask_for_file(`${config.name} (${size}) is not inside this page: it is read from ` +
                        `beside it, and a browser does not let a page opened from disk read ` +
                        `files by itself. (Served over http, e.g. python3 -m http.server in ` +
                        `this folder, the page loads it itself.)`);
  }
  const url = config.file.split('/').map(encodeURIComponent).join('/');
  show_message(`loading ${config.name} (${size})…`);
  if (config.live) {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`the preview server did not send the hand (${response.status})`);
    return response.arrayBuffer();
  }
  const response = await fetch(url).catch(() => null);
  if (response && response.ok) return response.arrayBuffer();
  return ask_for_file(`${config.name} (${size}) was not found beside this page.`);
}

// ---- the scene -----------------------------------------------------------------------------

const canvas = $('canvas');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x2b3038);
scene.add(new THREE.HemisphereLight(0xf4f1ea, 0x404450, 1.6));
const light = new THREE.DirectionalLight(0xffffff, 1.8);  // rides with the camera shown
light.position.set(0.4, 0.8, 0);
light.target.position.set(0, 0, -1);

const orbit_camera = new THREE.PerspectiveCamera(35, 1, 0.001, 100);
scene.add(orbit_camera);
const controls = new OrbitControls(orbit_camera, canvas);
let camera = orbit_camera;

function use_camera(next) {
  camera = next;
  camera.add(light);
  camera.add(light.target);
  controls.enabled = camera === orbit_camera;
  resize();
}

function resize() {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (w === 0 || h === 0) return;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;  // a file's camera keeps its vertical field of view
  camera.updateProjectionMatrix();
  request_render();
}

let render_pending = false;
function request_render() {
  if (render_pending) return;
  render_pending = true;
  requestAnimationFrame(render);
}

function render(now) {
  render_pending = false;
  if (playing) advance(now);
  if (config.live) draw_live_curves();
  renderer.render(scene, camera);
  if (config.live) note_live_drawn();
  view.renderedFrame = view.frame;
  view.renders += 1;
  if (playing) request_render();
}

// ---- takes ---------------------------------------------------------------------------------

let gltf = null;     // {scene, animations, cameras}: the parser and its buffers let go
let node_names = new Map();  // object -> the file's node name
let segments = [];   // the meshes, for hover and the hand's box
let rest = [];       // [object, position, quaternion, scale] of every node, unanimated
let bindings = [];   // the take shown: [{object, property, interpolant}]
let time_s = 0;

/// Key rate and frame count: glovebake's extras ({"fps", "frames"}, docs/formats.md), else
/// the rate of the first track's keys.
function take_of(clip) {
  const extras = clip.userData || {};
  let fps = Number(extras.fps);
  let frames = Number(extras.frames);
  if (!(fps > 0)) {
    const times = clip.tracks.length ? clip.tracks[0].times : [];
    const n = times.length;
    fps = n > 1 ? (n - 1) / (times[n - 1] - times[0]) : 30;
  }
  if (!(frames > 0)) frames = Math.round(clip.duration * fps) + 1;
  return { name: clip.name, fps, frames, duration: clip.duration, clip };
}

function select_take(index) {
  for (const [object, p, q, s] of rest) {
    object.position.copy(p);
    object.quaternion.copy(q);
    object.scale.copy(s);
  }
  view.take = index;
  bindings = [];
  const take = view.takes[index];
  for (const track of take.clip.tracks) {
    const parsed = THREE.PropertyBinding.parseTrackName(track.name);
    const object = gltf.scene.getObjectByName(parsed.nodeName);
    if (!object || !['position', 'quaternion', 'scale'].includes(parsed.propertyName)) continue;
    bindings.push({ object, property: parsed.propertyName, interpolant: track.createInterpolant() });
  }
  const slider = $('slider');
  slider.max = String(take.frames - 1);
  $('summary').textContent =
      `${take.frames} frames · ${format_number(take.fps)} fps · ${take.duration.toFixed(3)} s`;
  Object.assign($('summary').dataset,
                { frames: take.frames, fps: take.fps, duration: take.duration });
  set_time(0);
}

function format_number(x) {
  return String(Number(x.toFixed(3)));
}

function pose(t) {
  for (const { object, property, interpolant } of bindings) {
    object[property].fromArray(interpolant.evaluate(t));
  }
  skinned_bounds_stale = true;
}

// ---- sensor curves: the take's glove stream under the view ---------------------------------

let curves_image = null;  // {take, width, height, canvas, lanes, x0, plot_width}

/// The per-frame tables an animation's extras name (glovebake_sensors, glovebake_spread;
/// docs/formats.md), copied out of the file's buffer so the parser can be let go.
async function read_tables(parser, index) {
  const extras = (parser.json.animations[index] || {}).extras || {};
  const tables = {};
  for (const key of ['glovebake_sensors', 'glovebake_spread']) {
    const t = extras[key];
    if (!t || !Array.isArray(t.columns) || !(t.columns.length > 0)) continue;
    const attribute = await parser.getDependency('accessor', t.accessor);
    tables[key] = { columns: t.columns.map(String), unit: String(t.unit || ''),
                    values: new Float32Array(attribute.array) };
  }
  return tables;
}

/// One lane per sensor and one for the largest completion spread of any segment: each pixel
/// column the min..max of its frames (a plot of every frame, not of a thinned take).
function build_curves(take, width, height) {
  const sensors = take.tables.glovebake_sensors;
  const spread = take.tables.glovebake_spread;
  const lanes = [];
  if (sensors) {
    sensors.columns.forEach((name, c) => lanes.push({
      name, value: (f) => sensors.values[f * sensors.columns.length + c], color: '#8fb8e8' }));
  }
  if (spread) {
    const n = spread.columns.length;
    lanes.push({ name: `spread (${spread.unit})`, color: '#f07050', zero: true, value: (f) => {
      let m = 0;
      for (let c = 0; c < n; ++c) m = Math.max(m, spread.values[f * n + c]);
      return m;
    } });
  }
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const ctx = canvas.getContext('2d');
  const dpr = window.devicePixelRatio || 1;
  const x0 = Math.round(118 * dpr);
  const plot_width = Math.max(1, width - x0 - Math.round(4 * dpr));
  const lane_height = height / Math.max(1, lanes.length);
  ctx.font = `${Math.max(8, Math.floor(lane_height * 0.8))}px system-ui, sans-serif`;
  ctx.textBaseline = 'middle';
  const frames = take.frames;
  lanes.forEach((lane, i) => {
    const top = i * lane_height;
    let lo = lane.zero ? 0 : Infinity, hi = -Infinity;
    for (let f = 0; f < frames; ++f) {
      const v = lane.value(f);
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    if (!(hi > lo)) hi = lo + 1;
    ctx.fillStyle = i % 2 ? '#262b33' : '#22262d';
    ctx.fillRect(0, top, width, lane_height);
    ctx.fillStyle = '#9aa3ad';
    ctx.fillText(lane.name, 4 * dpr, top + lane_height / 2);
    ctx.strokeStyle = lane.color;
    ctx.lineWidth = 1;
    ctx.beginPath();
    const y = (v) => top + lane_height - 1 - ((v - lo) / (hi - lo)) * (lane_height - 2);
    for (let px = 0; px < plot_width; ++px) {
      const f0 = Math.floor((px * frames) / plot_width);
      const f1 = Math.max(f0 + 1, Math.floor(((px + 1) * frames) / plot_width));
      let a = Infinity, b = -Infinity;
      for (let f = f0; f < Math.min(f1, frames); ++f) {
        const v = lane.value(f);
        if (v < a) a = v;
        if (v > b) b = v;
      }
      if (!(b >= a)) continue;
      ctx.moveTo(x0 + px + 0.5, y(a) + 0.5);
      ctx.lineTo(x0 + px + 0.5, y(b) - 0.5);
    }
    ctx.stroke();
  });
  return { take: view.take, width, height, canvas, lanes: lanes.map((l) => l.name), x0,
           plot_width };
}

/// The curves with the cursor at the shown frame (the panel hidden for a file without them).
function draw_curves() {
  const panel = $('curves-panel');
  const take = view.takes[view.take];
  const has = take && take.tables && (take.tables.glovebake_sensors || take.tables.glovebake_spread);
  if (panel.hidden !== !has) {
    panel.hidden = !has;
    resize();
  }
  if (!has) {
    view.curves = null;
    return;
  }
  const c = $('curves');
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(c.clientWidth * dpr));
  const height = Math.max(1, Math.round(c.clientHeight * dpr));
  if (!curves_image || curves_image.take !== view.take || curves_image.width !== width ||
      curves_image.height !== height) {
    curves_image = build_curves(take, width, height);
  }
  c.width = width;
  c.height = height;
  const ctx = c.getContext('2d');
  ctx.drawImage(curves_image.canvas, 0, 0);
  const x = curves_image.x0 + ((view.frame + 0.5) / take.frames) * curves_image.plot_width;
  ctx.fillStyle = '#f0a030';
  ctx.fillRect(Math.round(x) - Math.max(1, Math.round(dpr / 2)), 0, Math.max(2, Math.round(dpr)),
               height);
  view.curves = { lanes: curves_image.lanes, cursor_x: x / dpr, frame: view.frame,
                  plot_x: curves_image.x0 / dpr, plot_width: curves_image.plot_width / dpr };
}

/// Shows time t (s): the pose at t, the slider at t's nearest frame.
function set_time(t) {
  const take = view.takes[view.take];
  time_s = Math.min(Math.max(t, 0), take.duration);
  pose(time_s);
  view.frame = Math.min(Math.max(Math.round(time_s * take.fps), 0), take.frames - 1);
  $('slider').value = String(view.frame);
  $('frame').textContent = `frame ${view.frame} / ${take.frames - 1}`;
  $('time').textContent = `${time_s.toFixed(3)} s / ${take.duration.toFixed(3)} s`;
  draw_curves();
  request_render();
}

function set_frame(frame) {
  const take = view.takes[view.take];
  set_time(Math.min(Math.max(frame, 0), take.frames - 1) / take.fps);
}

// ---- playback ------------------------------------------------------------------------------

let playing = false;
let last_tick = null;

function set_playing(on) {
  playing = on && view.takes.length > 0;
  last_tick = null;
  $('play').innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
  if (playing) request_render();
}

function advance(now) {
  if (last_tick !== null) {
    const take = view.takes[view.take];
    let t = time_s + ((now - last_tick) / 1000) * Number($('speed').value);
    if (t > take.duration) t = 0;  // loop
    set_time(t);
  }
  last_tick = now;
}

// ---- hover: the segment under the pointer --------------------------------------------------

const raycaster = new THREE.Raycaster();
let skinned_bounds_stale = true;
let highlighted = null;

/// The glTF node an object is (or is part of), by the file's name for it (three.js's names
/// are sanitised).
function node_name(object) {
  for (let o = object; o; o = o.parent) {
    if (node_names.has(o)) return node_names.get(o);
  }
  return object.name;
}

/// The segment a hit is on: its node, or for a skinned mesh the joint that weighs most at the
/// hit triangle's corners.
function segment_at(hit) {
  const mesh = hit.object;
  if (mesh.isSkinnedMesh && hit.face) {
    const index = mesh.geometry.attributes.skinIndex;
    const weight = mesh.geometry.attributes.skinWeight;
    let best = -1;
    let best_weight = -1;
    for (const v of [hit.face.a, hit.face.b, hit.face.c]) {
      for (let c = 0; c < 4; ++c) {
        if (weight.getComponent(v, c) > best_weight) {
          best_weight = weight.getComponent(v, c);
          best = index.getComponent(v, c);
        }
      }
    }
    if (best >= 0) return { name: node_name(mesh.skeleton.bones[best]), mesh: null };
  }
  return { name: node_name(mesh), mesh };
}

function highlight(mesh) {
  if (highlighted === mesh) return;
  if (highlighted) highlighted.material.emissive.setHex(0x000000);
  highlighted = mesh;
  if (mesh && mesh.material.emissive) mesh.material.emissive.setHex(0x3a2a10);
  request_render();
}

function hover(event) {
  if (!gltf) return;
  const rect = canvas.getBoundingClientRect();
  const pointer = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
                                    -((event.clientY - rect.top) / rect.height) * 2 + 1);
  if (skinned_bounds_stale) {
    for (const mesh of segments) if (mesh.isSkinnedMesh) mesh.computeBoundingSphere();
    skinned_bounds_stale = false;
  }
  raycaster.setFromCamera(pointer, camera);
  const hit = raycaster.intersectObjects(segments, false)[0];
  const tooltip = $('tooltip');
  if (!hit) {
    tooltip.hidden = true;
    view.hover = '';
    highlight(null);
    return;
  }
  const segment = segment_at(hit);
  view.hover = segment.name;
  tooltip.textContent = segment.name;
  tooltip.style.left = `${event.clientX - rect.left + 14}px`;
  tooltip.style.top = `${event.clientY - rect.top + 10}px`;
  tooltip.hidden = false;
  highlight(segment.mesh);
}

/// The hand's box on the screen (CSS px, viewport): every vertex of every segment as posed
/// now, projected with the camera shown.
function hand_box() {
  const rect = canvas.getBoundingClientRect();
  const v = new THREE.Vector3();
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  scene.updateMatrixWorld(true);
  for (const mesh of segments) {
    const count = mesh.geometry.attributes.position.count;
    for (let i = 0; i < count; ++i) {
      mesh.getVertexPosition(i, v);
      v.applyMatrix4(mesh.matrixWorld).project(camera);
      const x = rect.left + ((v.x + 1) / 2) * rect.width;
      const y = rect.top + ((1 - v.y) / 2) * rect.height;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x);
      y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
  }
  return { x: x0, y: y0, width: x1 - x0, height: y1 - y0 };
}

/// The orbit camera looking at the hand as posed now: from a little above (glTF is +Y up),
/// across the hand's longer horizontal extent (forearm to fingertips), so the fingers show.
function frame_hand() {
  const box = new THREE.Box3();
  scene.updateMatrixWorld(true);
  for (const mesh of segments) box.expandByObject(mesh, true);
  if (box.isEmpty()) box.set(new THREE.Vector3(-0.1, -0.1, -0.1), new THREE.Vector3(0.1, 0.1, 0.1));
  const size = box.getSize(new THREE.Vector3());
  const across = size.x >= size.z ? new THREE.Vector3(0.2, 0.6, 1) : new THREE.Vector3(1, 0.6, 0.2);
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const distance = sphere.radius / Math.sin(THREE.MathUtils.degToRad(orbit_camera.fov / 2));
  controls.target.copy(sphere.center);
  orbit_camera.position.copy(sphere.center).add(across.normalize().multiplyScalar(distance));
  orbit_camera.near = distance / 100;
  orbit_camera.far = distance * 100;
  orbit_camera.updateProjectionMatrix();
  controls.update();
  request_render();
}

// ---- live: frames from the capture's event stream -------------------------------------------

const kLiveSeconds = 5;  // the curves panel's window
let live_nodes = [];     // segment index -> object
let live_sensors = null; // {names, history: Float32Array ring of kept samples, count, next}

function start_live() {
  view.live = { connected: false, hello: null, received: 0, frame: -1, time_s: 0, rate_hz: 0,
                paused: false };
  // A capture has no timeline to scrub, takes to pick or speed to set.
  $('slider').hidden = true;
  for (const id of ['take', 'speed']) $(id).closest('label').hidden = true;
  // ❚❚ / ▶: follow the capture, or hold the hand where it is (frames still counted).
  const play = $('play');
  play.disabled = false;
  play.title = 'follow the capture / hold the pose shown (space)';
  play.innerHTML = '&#10074;&#10074;';
  const toggle = () => {
    view.live.paused = !view.live.paused;
    play.innerHTML = view.live.paused ? '&#9654;' : '&#10074;&#10074;';
  };
  play.addEventListener('click', toggle);
  window.addEventListener('keydown', (e) => {
    if (e.key !== ' ' || e.target instanceof HTMLButtonElement) return;
    toggle();
    e.preventDefault();
  });
  const arrivals = [];
  $('summary').textContent = 'live: connecting…';
  $('frame').textContent = 'frame –';
  $('time').textContent = '– s';
  const stream = new EventSource(config.live);
  stream.addEventListener('open', () => { view.live.connected = true; });
  stream.addEventListener('error', () => {
    view.live.connected = false;
    $('summary').textContent = 'live: the capture is not reachable; trying again…';
  });
  stream.addEventListener('hello', (e) => {
    const hello = JSON.parse(e.data);
    view.live.hello = hello;
    const by_name = new Map();
    for (const [object, name] of node_names) by_name.set(name, object);
    live_nodes = hello.segments.map((name) => by_name.get(name) || null);
    const names = hello.sensors;
    const keep = Math.round(kLiveSeconds * 1000);  // up to a 1 kHz glove's five seconds
    live_sensors = { names, keep, history: new Float32Array(keep * names.length),
                     times: new Float64Array(keep), count: 0, next: 0 };
    $('summary').textContent = `live ${hello.mode}: ${hello.title} · ${hello.profile}`;
  });
  stream.addEventListener('pose', (e) => {
    const frame = JSON.parse(e.data);
    const now = performance.now();
    arrivals.push(now);
    while (arrivals.length > 2 && now - arrivals[0] > 1000) arrivals.shift();
    const span_s = (arrivals[arrivals.length - 1] - arrivals[0]) / 1000;
    view.live.received += 1;
    view.live.rate_hz = span_s > 0 ? (arrivals.length - 1) / span_s : 0;
    if (view.live.paused) {
      // The hand stays; the label says how far the capture has gone meanwhile.
      $('frame').textContent = `frame ${view.live.frame} (held; live ${frame.frame})`;
      return;
    }
    frame.nodes.forEach((trs, n) => {
      const object = live_nodes[n];
      if (!object) return;
      object.position.set(trs[0], trs[1], trs[2]);
      object.quaternion.set(trs[3], trs[4], trs[5], trs[6]);
    });
    skinned_bounds_stale = true;
    if (live_pending_since === null) live_pending_since = now;
    Object.assign(view.live, { frame: frame.frame, time_s: frame.time });
    view.frame = frame.frame;
    $('frame').textContent = `frame ${frame.frame}`;
    $('time').textContent = `${frame.time.toFixed(3)} s`;
    if (live_sensors && frame.sensors.length === live_sensors.names.length) {
      const n = live_sensors.names.length;
      live_sensors.history.set(frame.sensors, live_sensors.next * n);
      live_sensors.times[live_sensors.next] = frame.time;
      live_sensors.next = (live_sensors.next + 1) % live_sensors.keep;
      live_sensors.count = Math.min(live_sensors.count + 1, live_sensors.keep);
    }
    live_curves_stale = true;
    request_render();
  });
}

let live_curves_stale = false;
let live_pending_since = null;  // when the oldest frame not yet drawn arrived
const live_draw_ms = [];        // arrival of a frame -> the image with it drawn, the last 240

/// The browser's side of the latency: a frame's arrival to the end of the render that shows it.
function note_live_drawn() {
  if (live_pending_since === null) return;
  live_draw_ms.push(performance.now() - live_pending_since);
  live_pending_since = null;
  if (live_draw_ms.length > 240) live_draw_ms.shift();
  const sorted = live_draw_ms.slice().sort((a, b) => a - b);
  view.live.drawn_ms = { median: sorted[Math.floor(sorted.length / 2)],
                         max: sorted[sorted.length - 1], frames: sorted.length };
}

/// The last samples of every sensor, one lane each, newest at the right (drawn once per
/// image, not per frame received).
function draw_live_curves() {
  if (!live_sensors || !live_curves_stale) return;
  live_curves_stale = false;
  const panel = $('curves-panel');
  if (panel.hidden) {
    panel.hidden = false;
    resize();
  }
  const c = $('curves');
  const dpr = window.devicePixelRatio || 1;
  c.width = Math.max(1, Math.round(c.clientWidth * dpr));
  c.height = Math.max(1, Math.round(c.clientHeight * dpr));
  const ctx = c.getContext('2d');
  const { names, keep, history, times, count, next } = live_sensors;
  const n = names.length;
  const lane_height = c.height / Math.max(1, n);
  const x0 = Math.round(118 * dpr);
  const plot_width = Math.max(1, c.width - x0 - Math.round(4 * dpr));
  ctx.font = `${Math.max(8, Math.floor(lane_height * 0.8))}px system-ui, sans-serif`;
  ctx.textBaseline = 'middle';
  const slot = (k) => (next - count + k + keep) % keep;
  const sample = (k, s) => history[slot(k) * n + s];
  // x by the samples' own times: the newest at the right edge, five seconds before it at the left.
  const newest = count ? times[slot(count - 1)] : 0;
  const x_of = (k) => x0 + plot_width * (1 - (newest - times[slot(k)]) / kLiveSeconds);
  for (let s = 0; s < n; ++s) {
    const top = s * lane_height;
    let lo = Infinity, hi = -Infinity;
    for (let k = 0; k < count; ++k) {
      if (x_of(k) < x0) continue;
      const v = sample(k, s);
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    if (!(hi > lo)) hi = lo + 1;
    ctx.fillStyle = s % 2 ? '#262b33' : '#22262d';
    ctx.fillRect(0, top, c.width, lane_height);
    ctx.fillStyle = '#9aa3ad';
    ctx.fillText(names[s], 4 * dpr, top + lane_height / 2);
    ctx.strokeStyle = '#8fb8e8';
    ctx.beginPath();
    let started = false;
    for (let k = 0; k < count; ++k) {
      const x = x_of(k);
      if (x < x0) continue;
      const y = top + lane_height - 1 - ((sample(k, s) - lo) / (hi - lo)) * (lane_height - 2);
      if (started) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      started = true;
    }
    ctx.stroke();
  }
  view.curves = { lanes: names.slice(), samples: count };
}

// ---- start ---------------------------------------------------------------------------------

function wire_controls() {
  $('slider').addEventListener('input', (e) => {
    set_playing(false);
    set_frame(Number(e.target.value));
  });
  $('play').addEventListener('click', () => set_playing(!playing));
  $('take').addEventListener('change', (e) => {
    select_take(Number(e.target.value));
    set_playing(playing);
  });
  $('camera').addEventListener('change', (e) => {
    use_camera(e.target.value === 'orbit' ? orbit_camera : gltf.cameras[Number(e.target.value)]);
  });
  controls.addEventListener('change', request_render);
  canvas.addEventListener('pointermove', hover);
  canvas.addEventListener('pointerleave', () => {
    $('tooltip').hidden = true;
    view.hover = '';
    highlight(null);
  });
  window.addEventListener('keydown', (e) => {
    if (!view.takes.length || e.target instanceof HTMLSelectElement) return;
    const take = view.takes[view.take];
    const steps = { ArrowLeft: -1, ArrowRight: 1, PageDown: -take.fps, PageUp: take.fps };
    if (e.key === ' ' && !(e.target instanceof HTMLButtonElement)) {  // a button clicks itself
      set_playing(!playing);
    } else if (e.key in steps && e.target !== $('slider')) {
      set_playing(false);
      set_frame(view.frame + steps[e.key]);
    } else if (e.key === 'f') {
      frame_hand();
    } else {
      return;
    }
    e.preventDefault();
  });
  new ResizeObserver(resize).observe(canvas);
  new ResizeObserver(() => {
    if (view.takes.length) draw_curves();
    if (config.live) {
      live_curves_stale = true;
      request_render();
    }
  }).observe($('curves'));
}

async function start() {
  wire_controls();
  use_camera(orbit_camera);
  const bytes = await glb_bytes();
  // Draco meshes (bake --draco): three's decoder, from the page itself (no fetch), only
  // loaded when the file has one; its workers end once the file is parsed. _loadLibrary is
  // DRACOLoader's private fetch of its decoder files (three is pinned; ViewPage.PlaysADracoFile
  // fails if an update renames it).
  const draco = new DRACOLoader();  // its WebAssembly build (the default where there is one)
  draco._loadLibrary = async (url) => {
    const { wasm_wrapper, wasm_base64 } = await import('glovebake/draco-decoder');
    if (!url.endsWith('.wasm')) return wasm_wrapper;
    return Uint8Array.from(atob(wasm_base64), (c) => c.charCodeAt(0)).buffer;
  };
  const loaded = await new GLTFLoader().setDRACOLoader(draco).parseAsync(bytes, '');
  draco.dispose();
  // Keep what the page uses, not the parser: it holds the file's bytes (a one-hour take's
  // ~200 MB, twice), while the tracks hold only their own keys.
  for (const [object, association] of loaded.parser.associations) {
    if (object.isObject3D && association.nodes !== undefined) {
      node_names.set(object, loaded.parser.json.nodes[association.nodes].name ?? object.name);
    }
  }
  const tables = [];
  for (let i = 0; i < loaded.animations.length; ++i) tables.push(await read_tables(loaded.parser, i));
  gltf = { scene: loaded.scene, animations: loaded.animations, cameras: loaded.cameras };
  scene.add(gltf.scene);
  gltf.scene.traverse((object) => {
    rest.push([object, object.position.clone(), object.quaternion.clone(), object.scale.clone()]);
    if (object.isMesh) {
      object.material = object.material.clone();  // one per segment: hover lights one up
      segments.push(object);
    }
  });
  view.takes = config.live ? [] : gltf.animations.map(take_of);
  view.takes.forEach((take, i) => { take.tables = tables[i]; });
  const picker = $('take');
  view.takes.forEach((take, i) => picker.add(new Option(take.name, String(i))));
  gltf.cameras.forEach((c, i) => $('camera').add(new Option(c.name || `camera ${i}`, String(i))));
  $('camera').disabled = gltf.cameras.length === 0;
  if (config.live) {
    start_live();
  } else if (view.takes.length) {
    select_take(0);
    for (const id of ['play', 'slider', 'take']) $(id).disabled = false;
  } else {
    $('summary').textContent = 'no animation: the rest pose';
  }
  $('message').hidden = true;
  frame_hand();
  view.handBox = hand_box;
  await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
  view.ready = true;
}

start().catch((error) => {
  view.error = String(error && error.message ? error.message : error);
  show_message(`cannot show ${config.name}: ${view.error}`);
  console.error(error);
});
