// The try-on in the page: a visitor picks a cardigan and an avatar (a size, or their own height,
// chest, waist and hip), presses try it on and watches the cardigan dressed and settle on the
// avatar, then poses it. The work is the museum's core in a worker (tryon-worker.js running
// hakka-web.wasm); this file is the panel and the booth it is drawn in, a scene of its own the
// hall's renderer shows while the panel is open. Nothing of it is fetched until a visitor opens
// the panel. `window.hall.tryon` tells what it is doing.

import * as THREE from 'three';

const $ = (id) => document.getElementById(id);

// The core's stages (its English words) as the panel shows them, in both languages.
const STAGES = {
  'loading the core': '载入试衣程序 · loading the try-on',
  'fetching the cardigan': '下载衣服 · fetching the cardigan',
  'fetching the avatar data': '下载身体模型（仅第一次） · fetching the avatar data (the first time only)',
  'making the avatar': '制作身形 · making the avatar',
  analysing: '分析衣服 · analysing the cardigan',
  sizing: '比较尺寸 · checking the size',
  positioning: '摆放 · placing it on the avatar',
  sewing: '缝合 · sewing the seams',
  recovering: '修正穿透 · bringing it clear of the skin',
  draping: '布料垂坠 · the cloth settling',
  'readying the poses': '准备动作 · readying the poses',
  'hanging in the pose': '布料随动作垂坠 · the cloth hanging in the pose',
};
const stageWords = (s) => STAGES[s] || s;

const MEASURES = [
  ['stature_cm', '身高 height'],
  ['chest_cm', '胸围 chest'],
  ['waist_cm', '腰围 waist'],
  ['hip_cm', '臀围 hip'],
];

export function setupTryOn({ renderer, canvas, hall }) {
  const state = {
    open: false,
    busy: false,
    stage: null,
    stages: [],
    dressed: false,
    error: null,
    report: null,
    pose: null,
    posedT: 0,
    shownPose: 'a-pose',
    posedInside: null,
    cuffMovedMm: 0,
    frameMs: [],
    longest: { what: null, ms: 0 },
    // When each stage began (ms from the press).
    timeline: [],
    frames: 0,
    garmentVertices: 0,
    startedAt: 0,
    tookMs: 0,
  };
  hall.tryon = state;
  let worker = null;
  let choices = null;
  let exhibits = [];
  let avatars = null; // the avatar data's URL, when the site has it

  // The booth: a platform, soft light, the avatar and the cardigan, a camera that orbits.
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xe9e1d3);
  scene.add(new THREE.HemisphereLight(0xfff6e8, 0x7a6a58, 1.7));
  const key = new THREE.DirectionalLight(0xfff0dc, 2.0);
  key.position.set(2, 4, 3);
  scene.add(key);
  const rim = new THREE.DirectionalLight(0xdde8ff, 0.8);
  rim.position.set(-3, 2, -2);
  scene.add(rim);
  const platform = new THREE.Mesh(
    new THREE.CylinderGeometry(0.6, 0.62, 0.06, 48),
    new THREE.MeshStandardMaterial({ color: 0x8a5a3a, roughness: 0.7 }),
  );
  platform.position.y = -0.03;
  scene.add(platform);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.05, 30);
  const orbit = { yaw: 0, pitch: 0.08, dist: 3.6, height: 1.0 };
  const avatarMaterial = new THREE.MeshStandardMaterial({ color: 0xd9c2a6, roughness: 0.8 });
  const clothMaterial = new THREE.MeshStandardMaterial({ color: 0x22406e, roughness: 0.9, side: THREE.DoubleSide });
  // A speck of each material under the platform, so their shaders are compiled when the panel
  // opens rather than in the middle of a try-on.
  for (const material of [avatarMaterial, clothMaterial]) {
    const speck = new THREE.Mesh(new THREE.BoxGeometry(0.01, 0.01, 0.01), material);
    speck.position.y = -0.05;
    scene.add(speck);
  }
  let avatar = null;
  let garment = null;
  // The booth is drawn only when something in it changed (a mesh moved, the view turned, the
  // window resized): the worker then has the machine to itself between a try-on's frames.
  let dirty = true;
  const changed = () => {
    dirty = true;
  };
  window.addEventListener('resize', changed);
  let avatarRest = null;
  let garmentRest = null;
  let gap = null; // each garment vertex's gap to the skin (m), once dressed (or hung in a pose)

  function meshOf(m, material) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(m.positions, 3));
    g.setAttribute('normal', new THREE.BufferAttribute(m.normals, 3));
    g.setIndex(new THREE.BufferAttribute(m.index, 1));
    const o = new THREE.Mesh(g, material);
    // It moves every frame and always stands in the booth's view: no bounds to keep.
    o.frustumCulled = false;
    scene.add(o);
    changed();
    return o;
  }
  // A mesh's new shape (positions and normals, both the core's).
  function setShape(o, s) {
    const a = o && o.geometry.attributes;
    if (!a || s.positions.length !== a.position.array.length) return;
    a.position.array.set(s.positions);
    a.normal.array.set(s.normals);
    a.position.needsUpdate = true;
    a.normal.needsUpdate = true;
    changed();
  }
  function clear() {
    for (const o of [avatar, garment]) {
      if (o) {
        scene.remove(o);
        o.geometry.dispose();
      }
    }
    avatar = null;
    garment = null;
    changed();
  }

  function say(words, error = false) {
    const s = $('tryon-stage');
    s.textContent = words;
    s.classList.toggle('error', error);
  }

  function ensureWorker() {
    if (worker) return;
    worker = new Worker('tryon-worker.js');
    worker.onmessage = (ev) => {
      const t0 = performance.now();
      onMessage(ev.data);
      note(`message ${ev.data.kind}`, performance.now() - t0);
    };
    worker.onerror = (ev) => {
      state.busy = false;
      state.error = ev.message || 'the try-on could not start';
      say(`试穿无法进行 · The try-on could not run: ${state.error}`, true);
      $('tryon-go').disabled = false;
    };
    worker.postMessage({ kind: 'choices' });
  }

  function fillChoices() {
    changed();
    const sex = $('tryon-sex');
    const size = $('tryon-size');
    sex.replaceChildren(...choices.sexes.map(([v, zh, en]) => new Option(`${zh} ${en}`, v)));
    size.replaceChildren(...choices.sizes.map((s) => new Option(s, s)));
    size.value = 'M';
    const box = $('tryon-measures');
    box.replaceChildren();
    for (const [name, label] of MEASURES) {
      const range = choices.own_range_cm.find((r) => r.name === name);
      const l = document.createElement('label');
      l.textContent = `${label} `;
      const input = document.createElement('input');
      Object.assign(input, { id: `tryon-${name}`, type: 'number', min: range.min, max: range.max, step: 0.5 });
      input.inputMode = 'decimal';
      l.append(input, ' cm');
      box.append(l);
    }
    prefill();
  }

  // The own-measurement fields start at the chosen size's, so a visitor changes only theirs.
  function prefill() {
    if (!choices) return;
    const sex = $('tryon-sex').value === 'male' ? 1 : 0;
    const m = choices.sizes_cm[sex][$('tryon-size').value];
    for (const [name] of MEASURES) $(`tryon-${name}`).value = (Math.round(m[name] * 2) / 2).toFixed(1);
  }

  function request() {
    const r = { sex: $('tryon-sex').value, size: $('tryon-size').value, body: $('tryon-body').value };
    if ($('tryon-own').checked) {
      for (const [name, label] of MEASURES) {
        const v = Number($(`tryon-${name}`).value);
        const range = choices.own_range_cm.find((x) => x.name === name);
        if (!(v >= range.min && v <= range.max)) {
          throw new Error(`${label}: 请填 ${range.min}–${range.max} cm · give ${range.min} to ${range.max} cm`);
        }
        r[name] = v;
      }
    }
    return r;
  }

  function start() {
    if (!choices) return;
    let req;
    try {
      req = request();
    } catch (e) {
      say(e.message, true);
      return;
    }
    const ex = exhibits[Number($('tryon-garment').value)];
    if (!ex || !ex.garment) {
      say('这件展品不能试穿 · This exhibit cannot be tried on.', true);
      return;
    }
    clear();
    Object.assign(state, {
      busy: true, stage: null, stages: [], dressed: false, error: null, report: null, pose: null,
      posedT: 0, shownPose: 'a-pose', posedInside: null, cuffMovedMm: 0, frameMs: [], longest: { what: null, ms: 0 }, timeline: [], startedAt: performance.now(), tookMs: 0,
    });
    clothMaterial.color.setRGB(...(ex.colour || [0.12, 0.23, 0.42]), THREE.LinearSRGBColorSpace);
    $('tryon-go').disabled = true;
    $('tryon-fit').hidden = true;
    $('tryon-poses').hidden = true;
    gap = null;
    showMap();
    $('tryon-progress').hidden = false;
    if (ex.fabric) req.fabric = ex.fabric;
    worker.postMessage({ kind: 'start', request: req, garment: ex.garment, avatars });
  }

  function onMessage(m) {
    if (m.kind === 'choices') {
      choices = m.choices;
      fillChoices();
      $('tryon-go').disabled = false;
      say('选好衣服与身形，按“试穿” · Choose a cardigan and an avatar, then press Try it on.');
    } else if (m.kind === 'progress') {
      if (state.stage && state.stage !== m.stage) state.stages.push(state.stage);
      if (state.stage !== m.stage) state.timeline.push([m.stage, Math.round(performance.now() - state.startedAt)]);
      state.stage = m.stage;
      const bar = $('tryon-progress');
      bar.max = m.total || 1;
      bar.value = m.done;
      const kb = m.stage.startsWith('fetching') ? ` ${Math.round(m.done / 1024)} / ${Math.round(m.total / 1024)} KB` : '';
      say(`${stageWords(m.stage)}…${kb}`);
    } else if (m.kind === 'avatar') {
      avatar = meshOf(m.mesh, avatarMaterial);
      avatarRest = m.mesh.positions.slice();
    } else if (m.kind === 'garment') {
      if (m.mesh) {
        garment = meshOf(m.mesh, clothMaterial);
        state.garmentVertices = m.mesh.positions.length / 3;
      } else {
        setShape(garment, m);
      }
    } else if (m.kind === 'done') {
      if (state.stage) state.stages.push(state.stage);
      if (garment) {
        scene.remove(garment);
        garment.geometry.dispose();
      }
      garment = meshOf(m.mesh, clothMaterial);
      garmentRest = m.mesh.positions.slice();
      gap = m.gap;
      Object.assign(state, { busy: false, dressed: true, stage: null, report: m.report, tookMs: performance.now() - state.startedAt });
      $('tryon-go').disabled = false;
      $('tryon-progress').hidden = true;
      showFit(m.report);
      showMap();
    } else if (m.kind === 'posed') {
      setShape(avatar, m.avatar);
      setShape(garment, m.garment);
      const moved = m.garment.positions;
      state.posedT = m.t;
      if (m.t >= 1) {
        // How far the cardigan moved with the avatar: its farthest vertex from where it was dressed.
        let most = 0;
        for (let i = 0; i < moved.length; i += 3) {
          most = Math.max(most, Math.hypot(moved[i] - garmentRest[i], moved[i + 1] - garmentRest[i + 1], moved[i + 2] - garmentRest[i + 2]));
        }
        state.cuffMovedMm = most * 1000;
        state.shownPose = m.name;
      }
    } else if (m.kind === 'hung') {
      if (m.gap) {
        gap = m.gap;
        showMap();
      }
      state.pose = m.hung.pose;
      state.posedInside = m.hung.vertices_inside;
      // Back in the A-pose the cloth is the dressing again, and so is its count.
      showInside(m.hung.pose === 'a-pose' ? state.report.vertices_inside : m.hung.vertices_inside, m.hung.pose);
      state.busy = false;
      $('tryon-progress').hidden = true;
      say(`${poseLabel(m.hung.pose)} ✓`);
    } else if (m.kind === 'error') {
      Object.assign(state, { busy: false, error: m.words });
      $('tryon-go').disabled = false;
      $('tryon-progress').hidden = true;
      say(`试穿未能完成 · The try-on could not finish: ${m.words}`, true);
    }
  }

  // The fit map: the cloth coloured by its gap to the skin, in the booths' bands, with the
  // share of the cardigan in each.
  const mapMaterial = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.9, side: THREE.DoubleSide });
  function showMap() {
    const on = $('tryon-map').checked && gap && garment && gap.length * 3 === garment.geometry.attributes.position.array.length;
    $('tryon-map-switch').hidden = !gap;
    $('tryon-legend').hidden = !on;
    if (!garment) return;
    if (!on) {
      garment.material = clothMaterial;
      changed();
      return;
    }
    // The last band has no upper limit (null in JSON): what no band below holds is in it.
    const bands = choices.gap_bands;
    const colours = new Float32Array(gap.length * 3);
    const counts = bands.map(() => 0);
    for (let i = 0; i < gap.length; i += 1) {
      let b = bands.findIndex((x) => gap[i] < x.below_m);
      if (b < 0) b = bands.length - 1;
      counts[b] += 1;
      colours.set(bands[b].colour.slice(0, 3), 3 * i);
    }
    garment.geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    garment.material = mapMaterial;
    state.mapShares = counts.map((c) => c / gap.length);
    $('tryon-legend').replaceChildren(...bands.map((b, i) => {
      const li = document.createElement('li');
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.background = `#${new THREE.Color().setRGB(b.colour[0], b.colour[1], b.colour[2], THREE.LinearSRGBColorSpace).getHexString()}`;
      li.append(sw, `${b.label} · ${Math.round(100 * state.mapShares[i])} %`);
      return li;
    }));
    changed();
  }
  $('tryon-map').addEventListener('change', showMap);

  const poseLabel = (name) => (choices.poses.find((p) => p.name === name) || { label: name }).label;

  function showFit(r) {
    const fit = $('tryon-fit');
    const [zh, en] = r.verdict_words;
    const lines = [
      `<strong>${zh} · ${en}</strong>`,
      `肩宽余量 shoulder ease ${r.shoulder_ease_cm.toFixed(1)} cm · 围度余量 girth ease ${r.girth_ease_cm.toFixed(1)} cm`,
    ];
    fit.innerHTML = lines.map((l) => `<p>${l}</p>`).join('');
    const inside = document.createElement('p');
    inside.id = 'tryon-inside';
    fit.appendChild(inside);
    showInside(r.vertices_inside, null);
    fit.hidden = false;
    say(`试穿完成 · Dressed, in ${(state.tookMs / 1000).toFixed(1)} s`);
    const poses = $('tryon-poses');
    poses.replaceChildren(...(r.posable ? [] : choices.poses.map((p) => {
      const b = document.createElement('button');
      b.textContent = p.label;
      b.title = p.what;
      b.dataset.pose = p.name;
      b.addEventListener('click', () => poseTo(p.name));
      return b;
    })));
    poses.hidden = !!r.posable;
  }

  // Whether the cloth lies clear of the avatar: as dressed (`pose` null or the A-pose), or as
  // it hung in a pose; `count` null while it is still moving there.
  function showInside(count, pose) {
    const line = $('tryon-inside');
    if (!line) return;
    const inPose = pose && pose !== 'a-pose' ? `${poseLabel(pose)}：` : '';
    if (count === null) {
      line.textContent = `${inPose}衣服还在垂落… · the cloth is still settling…`;
    } else if (count === 0) {
      line.textContent = `${inPose}衣服无处穿入身体 · no part of it is inside the avatar`;
    } else {
      line.textContent = `${inPose}${count} 个点在身体里 · ${count} points inside the avatar`;
    }
  }

  function poseTo(name) {
    if (!state.dressed || !avatar) return;
    state.pose = null;
    say(`${poseLabel(name)}…`);
    showInside(null, name);
    $('tryon-progress').hidden = false;
    worker.postMessage({ kind: 'pose', from: state.shownPose, to: name, avatarVertices: avatarRest.length / 3 });
  }

  // The panel.
  function open(slot) {
    ensureWorker();
    state.open = true;
    changed();
    $('tryon').hidden = false;
    document.body.classList.add('trying-on');
    if (slot !== undefined && slot >= 0) $('tryon-garment').value = String(slot);
    $('tryon-garment').focus();
  }
  function close() {
    state.open = false;
    $('tryon').hidden = true;
    document.body.classList.remove('trying-on');
  }
  $('tryon-close').addEventListener('click', close);
  $('tryon-go').addEventListener('click', start);
  $('tryon-own').addEventListener('change', () => {
    $('tryon-measures').hidden = !$('tryon-own').checked;
  });
  $('tryon-sex').addEventListener('change', prefill);
  $('tryon-size').addEventListener('change', prefill);
  $('tryon').addEventListener('keydown', (ev) => {
    // Keys typed in the panel are the panel's, not the hall's walk.
    ev.stopPropagation();
    if (ev.key === 'Escape') close();
  });

  // Dragging the booth turns the avatar round (a finger on a phone too).
  let drag = null;
  canvas.addEventListener('pointerdown', (ev) => {
    if (state.open) drag = { x: ev.clientX, y: ev.clientY };
  });
  canvas.addEventListener('pointermove', (ev) => {
    if (!state.open || !drag) return;
    orbit.yaw -= (ev.clientX - drag.x) * 0.008;
    orbit.pitch = Math.max(-0.4, Math.min(0.9, orbit.pitch + (ev.clientY - drag.y) * 0.005));
    drag = { x: ev.clientX, y: ev.clientY };
    changed();
  });
  window.addEventListener('pointerup', () => {
    drag = null;
  });
  canvas.addEventListener('wheel', (ev) => {
    if (!state.open) return;
    orbit.dist = Math.max(1.5, Math.min(6, orbit.dist * (1 + Math.sign(ev.deltaY) * 0.1)));
    changed();
  }, { passive: true });

  // The longest the page's thread spent on one thing of the try-on's, and on what.
  function note(what, ms) {
    if (state.busy && ms > state.longest.ms) state.longest = { what, ms };
  }

  function render(dtMs) {
    if (state.busy) state.frameMs.push(Math.round(dtMs));
    if (!dirty) return;
    dirty = false;
    state.frames += 1;
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    camera.aspect = w / h;
    // On a narrow screen the panel is below: the avatar stands in the upper part.
    camera.setViewOffset(w, h, w > 700 ? w * 0.17 : 0, w > 700 ? 0 : h * 0.2, w, h);
    camera.updateProjectionMatrix();
    const c = Math.cos(orbit.pitch);
    camera.position.set(
      Math.sin(orbit.yaw) * c * orbit.dist,
      orbit.height + Math.sin(orbit.pitch) * orbit.dist,
      Math.cos(orbit.yaw) * c * orbit.dist,
    );
    camera.lookAt(0, orbit.height, 0);
    const t0 = performance.now();
    renderer.render(scene, camera);
    note('drawing the booth', performance.now() - t0);
  }

  // For the tests: the booth drawn again at the next frame.
  hall.redrawBooth = changed;

  return {
    active: () => state.open,
    render,
    open,
    close,
    // The hall's exhibits and the avatar data's URL, once its plan is read: the cardigans the
    // panel offers, and whether MakeHuman's bodies are there.
    setExhibits(list, avatarData) {
      exhibits = list;
      avatars = avatarData || null;
      const body = $('tryon-body');
      body.replaceChildren(
        ...(avatars ? [new Option('真人体型 MakeHuman body', 'makehuman')] : []),
        new Option('人台 mannequin', 'mannequin'),
      );
      const sel = $('tryon-garment');
      sel.replaceChildren(...list.map((e, i) => {
        const o = new Option(`${e.title.zh} ${e.title.en}`, String(i));
        o.disabled = !e.garment;
        return o;
      }));
    },
  };
}
