// The try-on's worker: the museum's core compiled for the browser (hakka-web.wasm, the same
// Rust as the app's booths) run off the page's thread, a unit of work at a time, each stage's
// meshes sent to the page as they come, so the hall keeps its frame while a cardigan is dressed
// and settles. The module's calls are in wasm/src/lib.rs.
//
// Page → worker: {kind: 'start', request, garment, avatars} (the avatar asked for, the
// cardigan's URL, the avatar data's),
// {kind: 'pose', from, to, avatarVertices}. Worker → page: {kind: 'progress', stage, done, total, bytes?},
// {kind: 'avatar', mesh}, {kind: 'garment', mesh | positions and normals}, {kind: 'done', report, mesh, gap},
// {kind: 'posed', name, t, avatar, garment} (shapes: positions and normals), {kind: 'hung', hung, gap}, {kind: 'choices', choices}, {kind: 'error', words}.

let core = null;
let loading = null;
let avatarsLoaded = false;

function load() {
  if (!loading) {
    loading = (async () => {
      const imports = { env: { hakka_now_ms: () => performance.now() } };
      const res = await fetch('hakka-web.wasm');
      if (!res.ok) throw new Error(`hakka-web.wasm: the server answered ${res.status}`);
      const { instance } = await WebAssembly.instantiate(await res.arrayBuffer(), imports);
      core = instance.exports;
    })();
  }
  return loading;
}

const memory = () => new Uint8Array(core.memory.buffer);

// Copies `bytes` into the module's memory; [pointer, length], to be given back with free().
function put(bytes) {
  const p = core.hakka_alloc(bytes.length);
  if (p === 0) throw new Error('the try-on ran out of memory');
  memory().set(bytes, p);
  return [p, bytes.length];
}
const free = ([p, n]) => core.hakka_free(p, n);

// The module's last answer, copied out.
const answer = () => memory().slice(core.hakka_out_ptr(), core.hakka_out_ptr() + core.hakka_out_len());
const answerText = () => new TextDecoder().decode(answer());

// A mesh's words: vertex count, triangle count, positions and normals (f32), corners (u32).
function mesh(bytes) {
  const dv = new DataView(bytes.buffer);
  const n = dv.getUint32(0, true);
  const t = dv.getUint32(4, true);
  return {
    positions: new Float32Array(bytes.buffer.slice(8, 8 + 12 * n)),
    normals: new Float32Array(bytes.buffer.slice(8 + 12 * n, 8 + 24 * n)),
    index: new Uint32Array(bytes.buffer.slice(8 + 24 * n, 8 + 24 * n + 12 * t)),
  };
}

// A shape's words (positions, then normals) from byte `at`, for `n` vertices.
function shape(bytes, at, n) {
  return {
    positions: new Float32Array(bytes.buffer.slice(at, at + 12 * n)),
    normals: new Float32Array(bytes.buffer.slice(at + 12 * n, at + 24 * n)),
  };
}
const sendShape = (kind, s, extra = {}) => postMessage({ kind, ...extra, ...s }, [s.positions.buffer, s.normals.buffer]);

function call(f, ...args) {
  const r = f(...args);
  if (r === 1) throw new Error(answerText());
  return r;
}

// A file of the site, with its progress sent as it comes (as `stage`).
async function download(url, token, stage = 'fetching the cardigan') {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: the server answered ${res.status}`);
  const total = Number(res.headers.get('content-length')) || 0;
  const reader = res.body.getReader();
  const parts = [];
  let got = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    if (token !== run) return null;
    parts.push(value);
    got += value.length;
    postMessage({ kind: 'progress', stage, done: got, total: Math.max(total, got) });
  }
  const out = new Uint8Array(got);
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

let run = 0; // each start (or pose) takes the next number; older loops see it and stop
const yieldToMessages = () => new Promise((r) => setTimeout(r, 0));

async function tryOn(msg) {
  const token = ++run;
  postMessage({ kind: 'progress', stage: 'loading the core', done: 0, total: 1 });
  await load();
  // MakeHuman's avatar data, once, the first time a visitor asks for its body.
  if (msg.request.body === 'makehuman' && !avatarsLoaded) {
    const pack = await download(msg.avatars, token, 'fetching the avatar data');
    if (!pack || token !== run) return;
    const at = put(pack);
    try {
      call(core.tryon_load_avatars, at[0], at[1]);
      avatarsLoaded = true;
    } finally {
      free(at);
    }
  }
  const glb = await download(msg.garment, token);
  if (!glb || token !== run) return;
  const req = put(new TextEncoder().encode(JSON.stringify(msg.request)));
  const file = put(glb);
  try {
    call(core.tryon_start, req[0], req[1], file[0], file[1]);
  } finally {
    free(req);
    free(file);
  }
  call(core.tryon_garment);
  postMessage({ kind: 'garment', mesh: mesh(answer()) });
  postMessage({ kind: 'progress', stage: 'making the avatar', done: 0, total: 1 });
  let sentAvatar = false;
  let lastStage = '';
  let lastSent = performance.now();
  // Where the worker's time goes: in the core's steps, sending the shapes, the rest waiting.
  const began = performance.now();
  let stepping = 0;
  let sending = 0;
  for (;;) {
    const s0 = performance.now();
    const r = call(core.tryon_step, 1);
    stepping += performance.now() - s0;
    if (token !== run) return;
    if (r === 2) {
      const report = JSON.parse(answerText());
      report.worker = { stepping_ms: stepping, sending_ms: sending, wall_ms: performance.now() - began };
      call(core.tryon_garment);
      const dressed = mesh(answer());
      call(core.tryon_gap);
      const gap = new Float32Array(answer().buffer);
      postMessage({ kind: 'done', report, mesh: dressed, gap });
      return;
    }
    const p = JSON.parse(answerText());
    if (p.avatar && !sentAvatar) {
      call(core.tryon_avatar);
      postMessage({ kind: 'avatar', mesh: mesh(answer()) });
      sentAvatar = true;
    }
    const now = performance.now();
    if (p.stage !== lastStage || now - lastSent > 80) {
      call(core.tryon_garment_shape);
      const words = answer();
      sendShape('garment', shape(words, 0, words.length / 24));
      postMessage({ kind: 'progress', stage: p.stage, done: p.done, total: p.total });
      lastStage = p.stage;
      lastSent = now;
      sending += performance.now() - now;
    }
    await yieldToMessages();
  }
}

// The avatar moved from pose `from` into pose `to` over `POSE_FRAMES` frames, its cardigan
// skinned with it; then (but in the A-pose, which is the dressing itself) the cloth let hang on
// the posed avatar, its positions sent frame by frame.
const POSE_FRAMES = 14;
async function pose(msg) {
  const token = ++run;
  const from = put(new TextEncoder().encode(msg.from));
  const to = put(new TextEncoder().encode(msg.to));
  try {
    for (let i = 1; i <= POSE_FRAMES; i += 1) {
      const t = i / POSE_FRAMES;
      call(core.tryon_pose, from[0], from[1], to[0], to[1], t * t * (3 - 2 * t));
      const words = answer();
      const a = shape(words, 0, msg.avatarVertices);
      const g = shape(words, 24 * msg.avatarVertices, (words.length - 24 * msg.avatarVertices) / 24);
      postMessage({ kind: 'posed', name: msg.to, t, avatar: a, garment: g },
        [a.positions.buffer, a.normals.buffer, g.positions.buffer, g.normals.buffer]);
      await new Promise((r) => setTimeout(r, 30));
      if (token !== run) return;
    }
    if (msg.to === 'a-pose') {
      postMessage({ kind: 'hung', hung: { pose: msg.to, vertices_inside: null } });
      return;
    }
    call(core.tryon_hang, to[0], to[1]);
    let lastSent = 0;
    for (;;) {
      const r = call(core.tryon_step, 1);
      if (token !== run) return;
      const said = JSON.parse(answerText());
      const now = performance.now();
      if (r === 2 || now - lastSent > 80) {
        call(core.tryon_garment_shape);
        const words = answer();
        sendShape('garment', shape(words, 0, words.length / 24));
        lastSent = now;
      }
      if (r === 2) {
        call(core.tryon_gap);
        postMessage({ kind: 'hung', hung: said, gap: new Float32Array(answer().buffer) });
        return;
      }
      postMessage({ kind: 'progress', stage: said.stage, done: said.done, total: said.total });
      await yieldToMessages();
    }
  } finally {
    free(from);
    free(to);
  }
}

onmessage = async (ev) => {
  const msg = ev.data;
  try {
    if (msg.kind === 'choices') {
      await load();
      call(core.hakka_choices);
      postMessage({ kind: 'choices', choices: JSON.parse(answerText()) });
    } else if (msg.kind === 'start') {
      await tryOn(msg);
    } else if (msg.kind === 'pose') {
      await pose(msg);
    }
  } catch (e) {
    if (e instanceof WebAssembly.RuntimeError) {
      // The core stopped (a fault in it): the next try starts a fresh one.
      core = null;
      loading = null;
      avatarsLoaded = false;
      run += 1;
      postMessage({ kind: 'error', words: `试穿中断 · The try-on stopped with a fault in the core (${e.message}); try again.` });
      return;
    }
    postMessage({ kind: 'error', words: e.message || String(e) });
  }
};
