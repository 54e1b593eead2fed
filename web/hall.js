// The web build of the hall: hall.json (the plan, every exhibit's texts, place and file),
// hall.glb (floor, wall, gallery, plinths) and one GLB per exhibit, written by
// `hakka-museum web`, drawn with three.js. A visitor drags to look round, walks with the arrow
// keys or WASD (inside the wall, round the columns and plinths) and clicks an exhibit, or steps
// from one to the next, to walk up to it and read its card in Chinese and English.
// A click on the floor walks there. The try-on panel (tryon.js) dresses a cardigan on an avatar
// of the visitor's size. `window.hall` tells what the page is doing (for the tests and for anyone curious).

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { setupTryOn } from './tryon.js';

const EYE = 1.6;
const WALK = 1.6; // m/s, twice that with Shift
const STAND_OFF = 2.4; // how far in front of an exhibit a visitor stands to read it

const $ = (id) => document.getElementById(id);
const hall = {
  ready: false,
  error: null,
  exhibits: [],
  skipped: [],
  focused: -1,
  frames: 0,
};
window.hall = hall;

function fail(words) {
  hall.error = words;
  const s = $('status');
  s.textContent = words;
  s.className = 'error';
}

// The site's GLB files (quantised: KHR_mesh_quantization), read by three.js's glTF loader; a
// failure says which file and why, in words.
const gltf = new GLTFLoader();
async function loadGlb(url) {
  let res;
  try {
    res = await fetch(url);
  } catch (e) {
    throw new Error(`${url} could not be fetched: ${e.message}`);
  }
  if (!res.ok) throw new Error(`${url}: the server answered ${res.status}`);
  const buf = await res.arrayBuffer();
  if (buf.byteLength < 20 || new DataView(buf).getUint32(0, true) !== 0x46546c67) {
    throw new Error(`${url} is not a GLB file`);
  }
  try {
    const doc = await gltf.parseAsync(buf, '');
    return doc.scene;
  } catch (e) {
    throw new Error(`${url} is truncated or of a kind this viewer does not read (${e.message})`);
  }
}

const canvas = $('view');
let booth = null; // the try-on, once the renderer is made
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
} catch (e) {
  renderer = null;
}
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xcfe2ef);
const camera = new THREE.PerspectiveCamera(60, 1, 0.05, 80);
const visitor = { x: 0, z: 0, yaw: 0, pitch: -0.05 };
let walkTo = null; // {x, z, yaw, pitch, t} while walking up to an exhibit
let plan = null;
let floor = null;
const exhibitObjects = [];

scene.add(new THREE.HemisphereLight(0xfff3e0, 0x6b5a48, 1.6));
const sun = new THREE.DirectionalLight(0xfff2dd, 2.2);
sun.position.set(4, 12, 6);
scene.add(sun);
const lamp = new THREE.PointLight(0xffe6c0, 60, 30);
lamp.position.set(0, 5.5, 0);
scene.add(lamp);

function resize() {
  const w = window.innerWidth;
  const h = window.innerHeight;
  renderer.setSize(w, h, false);
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

// Keeps a visitor's place inside the wall and out of the columns and plinths (the app's
// clearances, from hall.json).
let obstacles = [];
function clamp(x, z) {
  const r = Math.hypot(x, z);
  const limit = plan.hall.radius - plan.hall.wall_clearance;
  if (r > limit) {
    x *= limit / r;
    z *= limit / r;
  }
  for (const [cx, cz, d] of obstacles) {
    const dx = x - cx;
    const dz = z - cz;
    const l = Math.hypot(dx, dz);
    if (l < d) {
      const s = l > 1e-6 ? d / l : 1;
      x = cx + (l > 1e-6 ? dx : d) * s;
      z = cz + (l > 1e-6 ? dz : 0) * s;
    }
  }
  return [x, z];
}

// Walks up to exhibit `i`: stands `STAND_OFF` in front of it and looks at its middle.
function focus(i) {
  if (!plan || plan.exhibits.length === 0) return;
  const n = plan.exhibits.length;
  i = ((i % n) + n) % n;
  const e = plan.exhibits[i];
  const [ex, , ez] = e.position;
  const r = Math.hypot(ex, ez) || 1;
  const [x, z] = [ex - (ex / r) * STAND_OFF, ez - (ez / r) * STAND_OFF];
  const mid = e.position[1] + 0.66 * (e.height - e.position[1]);
  const yaw = Math.atan2(-(ex - x), -(ez - z));
  const pitch = Math.atan2(mid - EYE, STAND_OFF);
  walkTo = { x, z, yaw, pitch, from: { ...visitor }, t: 0 };
  hall.focused = i;
  showCard(e);
}

function showCard(e) {
  $('card-zh').textContent = e.title.zh;
  $('card-en').textContent = e.title.en;
  $('card-meta').textContent = [e.date, `${e.region.zh} ${e.region.en}`.trim(), e.accession]
    .filter((s) => s && s.trim())
    .join(' · ');
  $('card-desc-zh').textContent = e.description.zh;
  $('card-desc-en').textContent = e.description.en;
  // The garment's measurements, as the app's card gives them (none for a piece not measured).
  const m = e.measurements || {};
  const cm = (x) => Math.round(100 * x);
  $('card-size').textContent = m.chest_girth_m > 0
    ? `胸围 chest ${cm(m.chest_girth_m)} cm · 衣长 length ${cm(m.length_m)} cm · 袖口 cuff ${cm(m.cuff_girth_m)} cm`
    : '';
  $('card-try').hidden = !e.garment;
  $('card-credits').textContent = [e.provenance, e.credits].filter((s) => s && s.trim()).join(' · ');
  $('card').hidden = false;
}

function closeCard() {
  $('card').hidden = true;
  hall.focused = -1;
}

// Pointer: a drag looks round, a click (little movement) picks an exhibit.
const ray = new THREE.Raycaster();
let drag = null;
canvas.addEventListener('pointerdown', (ev) => {
  if (booth && booth.active()) return;
  drag = { x: ev.clientX, y: ev.clientY, moved: 0 };
  canvas.setPointerCapture(ev.pointerId);
});
canvas.addEventListener('pointermove', (ev) => {
  if (!drag || (booth && booth.active())) return;
  const dx = ev.clientX - drag.x;
  const dy = ev.clientY - drag.y;
  drag.moved += Math.abs(dx) + Math.abs(dy);
  drag.x = ev.clientX;
  drag.y = ev.clientY;
  walkTo = null;
  visitor.yaw -= dx * 0.005;
  visitor.pitch = Math.max(-1.2, Math.min(1.2, visitor.pitch - dy * 0.005));
});
canvas.addEventListener('pointerup', (ev) => {
  const clicked = drag && drag.moved < 6;
  drag = null;
  if (!clicked || !plan) return;
  const rect = canvas.getBoundingClientRect();
  const p = new THREE.Vector2(
    ((ev.clientX - rect.left) / rect.width) * 2 - 1,
    -((ev.clientY - rect.top) / rect.height) * 2 + 1,
  );
  ray.setFromCamera(p, camera);
  const hit = ray.intersectObjects(exhibitObjects, true)[0];
  if (hit) {
    let o = hit.object;
    while (o && o.userData.slot === undefined) o = o.parent;
    if (o) focus(o.userData.slot);
    return;
  }
  // A click on the floor walks there (how a visitor with no keyboard walks).
  const ground = floor && ray.intersectObject(floor, true)[0];
  if (ground) {
    const [x, z] = clamp(ground.point.x, ground.point.z);
    walkTo = { x, z, yaw: visitor.yaw, pitch: visitor.pitch, from: { ...visitor }, t: 0 };
  }
});

const keys = new Set();
window.addEventListener('keydown', (ev) => {
  if (booth && booth.active()) return;
  if (ev.key === 'Escape') closeCard();
  if (ev.key === 'Tab') {
    // As in the app: Tab steps to the next exhibit (Shift-Tab the one before).
    ev.preventDefault();
    if (ev.shiftKey) focusPrevious();
    else focus(hall.focused + 1);
    return;
  }
  keys.add(ev.code);
  if (ev.code.startsWith('Arrow')) ev.preventDefault();
});
window.addEventListener('keyup', (ev) => keys.delete(ev.code));
window.addEventListener('blur', () => keys.clear());
$('next').addEventListener('click', () => focus(hall.focused + 1));
// The exhibit before the one in view (the last when none is).
const focusPrevious = () => focus(hall.focused < 0 ? -1 : hall.focused - 1);
$('prev').addEventListener('click', focusPrevious);
$('close').addEventListener('click', closeCard);
$('card-try').addEventListener('click', () => booth && booth.open(hall.focused));
$('open-tryon').addEventListener('click', () => booth && booth.open(hall.focused));

function step(dt) {
  const fwd = (keys.has('KeyW') || keys.has('ArrowUp') ? 1 : 0) - (keys.has('KeyS') || keys.has('ArrowDown') ? 1 : 0);
  const side = (keys.has('KeyD') || keys.has('ArrowRight') ? 1 : 0) - (keys.has('KeyA') || keys.has('ArrowLeft') ? 1 : 0);
  if (fwd || side) {
    walkTo = null;
    const speed = WALK * (keys.has('ShiftLeft') || keys.has('ShiftRight') ? 2 : 1) * dt;
    const f = [-Math.sin(visitor.yaw), -Math.cos(visitor.yaw)];
    const r = [Math.cos(visitor.yaw), -Math.sin(visitor.yaw)];
    const l = Math.hypot(fwd, side);
    [visitor.x, visitor.z] = clamp(
      visitor.x + ((f[0] * fwd + r[0] * side) / l) * speed,
      visitor.z + ((f[1] * fwd + r[1] * side) / l) * speed,
    );
  }
  if (walkTo) {
    walkTo.t = Math.min(1, walkTo.t + dt / 1.2);
    const s = walkTo.t * walkTo.t * (3 - 2 * walkTo.t);
    const a = walkTo.from;
    let dyaw = walkTo.yaw - a.yaw;
    dyaw = Math.atan2(Math.sin(dyaw), Math.cos(dyaw));
    visitor.x = a.x + (walkTo.x - a.x) * s;
    visitor.z = a.z + (walkTo.z - a.z) * s;
    visitor.yaw = a.yaw + dyaw * s;
    visitor.pitch = a.pitch + (walkTo.pitch - a.pitch) * s;
    if (walkTo.t >= 1) walkTo = null;
  }
  camera.position.set(visitor.x, EYE, visitor.z);
  camera.rotation.set(visitor.pitch, visitor.yaw, 0, 'YXZ');
}

// Name tags over the exhibits in view.
const tags = [];
function placeTags() {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  const v = new THREE.Vector3();
  plan.exhibits.forEach((e, i) => {
    v.set(e.position[0], e.height + 0.25, e.position[2]);
    const d = v.distanceTo(camera.position);
    v.project(camera);
    const show = v.z < 1 && Math.abs(v.x) < 1.1 && Math.abs(v.y) < 1.1 && d < 14 && hall.focused !== i;
    tags[i].style.display = show ? '' : 'none';
    if (show) {
      tags[i].style.left = `${((v.x + 1) / 2) * w}px`;
      tags[i].style.top = `${((1 - v.y) / 2) * h}px`;
    }
  });
}

let last = performance.now();
function frame(now) {
  const elapsed = now - last;
  const dt = Math.min(0.1, elapsed / 1000);
  last = now;
  if (booth.active()) {
    $('tags').hidden = true;
    // The time since the last frame as it was (the booth reports its slowest frame).
    booth.render(elapsed);
  } else {
    $('tags').hidden = false;
    step(dt);
    placeTags();
    renderer.render(scene, camera);
  }
  hall.frames += 1;
  requestAnimationFrame(frame);
}

// What the canvas shows, for a check that it is not blank: the share of pixels of each kind
// and the spread of their brightness.
hall.sample = () => {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let sum = 0;
  let sum2 = 0;
  let blue = 0;
  const n = w * h;
  for (let i = 0; i < px.length; i += 4) {
    const [r, g, b] = [px[i], px[i + 1], px[i + 2]];
    const y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    sum += y;
    sum2 += y * y;
    if (b > r + 25 && b > g + 10 && b < 200) blue += 1;
  }
  const mean = sum / n;
  return { width: w, height: h, luminance_std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), blue_share: blue / n };
};
hall.focus = focus;
hall.closeCard = closeCard;
hall.openTryOn = (slot) => booth.open(slot);
hall.where = () => ({ x: visitor.x, z: visitor.z, yaw: visitor.yaw });
// Whether the visitor is still walking up to an exhibit.
hall.walking = () => walkTo !== null;
// Where exhibit `i`'s middle is on the screen (CSS pixels), to click it.
hall.screenOf = (i) => {
  const e = plan.exhibits[i];
  const v = new THREE.Vector3(e.position[0], e.position[1] + 0.5 * (e.height - e.position[1]), e.position[2]);
  v.project(camera);
  return { x: ((v.x + 1) / 2) * canvas.clientWidth, y: ((1 - v.y) / 2) * canvas.clientHeight, inFront: v.z < 1 };
};

async function open() {
  if (!renderer) {
    fail('这台设备的浏览器无法显示三维展厅（需要 WebGL 2）。 · This browser cannot show the hall in 3D: it needs WebGL 2.');
    return;
  }
  resize();
  window.addEventListener('resize', resize);
  booth = setupTryOn({ renderer, canvas, hall });
  try {
    const res = await fetch('hall.json');
    if (!res.ok) throw new Error(`hall.json: the server answered ${res.status}`);
    plan = await res.json();
  } catch (e) {
    fail(`展厅无法打开 · The hall could not be opened: ${e.message}`);
    return;
  }
  try {
    const building = await loadGlb('hall.glb');
    floor = building.getObjectByName('floor') || null;
    scene.add(building);
  } catch (e) {
    fail(`展厅的建筑无法载入 · The hall's building could not be loaded: ${e.message}`);
    return;
  }
  const h = plan.hall;
  obstacles = h.columns
    .map(([cx, cz]) => [cx, cz, h.column_clearance])
    .concat(plan.exhibits.map((e) => [e.position[0], e.position[2], h.plinth_clearance]));
  const skipped = [...(plan.skipped || [])];
  let loaded = 0;
  const progress = () => {
    $('status').textContent = `正在载入展品 ${loaded}/${plan.exhibits.length} · Loading the exhibits: ${loaded} of ${plan.exhibits.length}`;
  };
  progress();
  await Promise.all(
    plan.exhibits.map(async (e, slot) => {
      try {
        const g = await loadGlb(e.file);
        g.position.set(e.position[0], e.position[1], e.position[2]);
        g.rotation.y = e.yaw;
        g.userData.slot = slot;
        scene.add(g);
        exhibitObjects.push(g);
      } catch (err) {
        skipped.push({ what: e.id, why: err.message });
      }
      loaded += 1;
      progress();
    }),
  );
  for (const e of plan.exhibits) {
    const t = document.createElement('div');
    t.className = 'tag';
    t.textContent = e.title.zh;
    const en = document.createElement('small');
    en.textContent = e.title.en;
    t.appendChild(en);
    $('tags').appendChild(t);
    tags.push(t);
  }
  hall.exhibits = plan.exhibits.map((e) => ({ id: e.id, title: e.title }));
  booth.setExhibits(plan.exhibits, plan.avatars);
  $('open-tryon').hidden = !plan.exhibits.some((e) => e.garment);
  hall.skipped = skipped;
  if (skipped.length) {
    const box = $('skipped');
    box.textContent = `${skipped.length} 件展品无法展示 · ${skipped.length} exhibit(s) could not be shown: `
      + skipped.map((s) => `${s.what} — ${s.why}`).join('; ');
    box.hidden = false;
  }
  if (plan.exhibits.length === 0) {
    $('status').textContent = '展厅里还没有展品 · There are no exhibits in the hall yet.';
  } else {
    $('status').className = 'done';
  }
  // In the courtyard, looking at the first exhibit.
  const first = plan.exhibits[0];
  if (first) visitor.yaw = Math.atan2(-first.position[0], -first.position[2]);
  step(0);
  hall.ready = true;
  requestAnimationFrame(frame);
}

open();
