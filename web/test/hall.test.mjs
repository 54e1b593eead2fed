// The web build in a real browser: `hakka-museum web --serve` writes and serves the hall, and
// Debian's Chromium (headless, WebGL 2 on SwiftShader) opens it. Checks that the hall draws
// (not blank, the cloth's colour in view), that walking keeps inside the wall, that clicking an
// exhibit and the Next button show the right card, that an unreadable exhibit is named and the
// rest shown, and that a broken building file is said in words. Then the try-on: a blue
// cardigan dressed on an M woman by the core in the page's worker (none of it inside the avatar,
// the verdict `hakka-museum dress` gives, the picture changed, the page's own thread never held
// up long), posed (the cuffs move, the cloth hangs clear), a MakeHuman avatar of a visitor's
// own measurements (within 1 cm of them), and the panel on a phone.
//
//   node web/test/hall.test.mjs            (HAKKA_BIN: the binary; default: the debug build)

import { chromium } from 'playwright-core';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import assert from 'node:assert/strict';

const root = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const targetDir = process.env.CARGO_TARGET_DIR || path.join(root, 'target');
const bin = process.env.HAKKA_BIN || path.join(targetDir, 'debug/hakka-museum');
const browserPath = process.env.CHROMIUM || '/usr/bin/chromium';
for (const [what, p] of [['the museum binary', bin], ['Chromium', browserPath]]) {
  if (!fs.existsSync(p)) {
    console.error(`FAIL: ${what} is not at ${p} (build it / run scripts/install-deps.sh)`);
    process.exit(1);
  }
}
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'hakka-web-'));
const shots = process.env.HAKKA_WEB_SHOTS || work;

// Writes the site of `collection` and serves it; resolves with its address once it answers.
function serve(collection, name, port) {
  const out = path.join(work, name);
  const child = spawn(bin, ['web', '--out', out, '--serve', String(port), '--collection', collection], {
    stdio: ['ignore', 'inherit', 'pipe'],
  });
  return new Promise((resolve, reject) => {
    let said = '';
    const timer = setTimeout(() => reject(new Error(`the server did not start: ${said}`)), 120000);
    child.stderr.on('data', (d) => {
      said += d;
      process.stderr.write(d);
      if (said.includes('the hall is at')) {
        clearTimeout(timer);
        resolve({ url: `http://localhost:${port}/`, out, child });
      }
    });
    child.on('exit', (code) => reject(new Error(`hakka-museum web exited (${code}): ${said}`)));
  });
}

const browser = await chromium.launch({
  executablePath: browserPath,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const children = [];
let failed = false;
async function check(name, body) {
  try {
    await body();
    console.log(`ok: ${name}`);
  } catch (e) {
    failed = true;
    console.error(`FAIL: ${name}\n${e.stack || e}`);
  }
}

async function openHall(url) {
  const page = await browser.newPage({ viewport: { width: 960, height: 600 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.hall && (window.hall.ready || window.hall.error), null, { timeout: 90000 });
  return { page, errors };
}

// Focuses exhibit `i` and waits until the visitor stands in front of it.
async function walkUpTo(page, i) {
  await page.evaluate((i) => window.hall.focus(i), i);
  await page.waitForFunction(() => !window.hall.walking(), null, { timeout: 60000 });
  await afterFrames(page, 2);
}
// Holds `keys` down together for `ms`.
async function hold(page, keys, ms) {
  for (const k of keys) await page.keyboard.down(k);
  await page.waitForTimeout(ms);
  for (const k of [...keys].reverse()) await page.keyboard.up(k);
}
const sample = (page) => page.evaluate(() => window.hall.sample());
const afterFrames = (page, n) => page.evaluate((n) => new Promise((done) => {
  const start = window.hall.frames;
  const wait = () => (window.hall.frames >= start + n ? done() : requestAnimationFrame(wait));
  wait();
}), n);

// The same avatar and cardigan dressed by the CLI (`dress`: its verdict) and tried on by it
// (`try-on`: its report, with the time the work took).
function dressNatively(garment) {
  const body = path.join(work, 'm.obj');
  const run = (args) => {
    const r = spawnSync(bin, args, { encoding: 'utf8' });
    if (r.status !== 0) throw new Error(`hakka-museum ${args.join(' ')}: ${r.stderr}`);
  };
  run(['generate', 'body', '--sex', 'female', '--size', 'M', '--out', body]);
  const report = path.join(work, 'dress.json');
  run(['dress', '--body', body, '--garment', garment, '--out', path.join(work, 'dressed.glb'), '--report', report]);
  // The whole try-on as the page runs it (avatar, dressing, drape), natively.
  const tried = path.join(work, 'try-on.json');
  run(['try-on', '--garment', garment, '--sex', 'female', '--size', 'M', '--body', 'mannequin', '--out', path.join(work, 'try-on.glb'), '--report', tried]);
  return { verdict: JSON.parse(fs.readFileSync(report, 'utf8')).fit.verdict, tryOn: JSON.parse(fs.readFileSync(tried, 'utf8')) };
}

// The page's frame intervals (ms) as median, 95th percentile and slowest.
function frameSpread(ms) {
  const v = [...ms].sort((a, b) => a - b);
  const q = (f) => v[Math.min(v.length - 1, Math.round((v.length - 1) * f))];
  return v.length ? `median ${q(0.5)} ms, p95 ${q(0.95)} ms, slowest ${v[v.length - 1]} ms (${v.length} frames)` : 'none drawn';
}

async function tryOnChecks(page, site, plan) {
  const blue = plan.exhibits.findIndex((e) => e.id.startsWith('blue'));
  const ex = plan.exhibits[blue];
  let report = null;
  await check('the try-on dresses a cardigan on an M avatar in the page, off its thread', async () => {
    assert.ok(ex.garment, 'the site has the try-on (scripts/build-wasm.sh builds its module)');
    // From the exhibit's card.
    await walkUpTo(page, blue);
    await page.click('#card-try');
    await page.waitForFunction(() => !document.getElementById('tryon-go').disabled, null, { timeout: 60000 });
    await afterFrames(page, 3);
    const before = await sample(page);
    await page.selectOption('#tryon-sex', 'female');
    await page.selectOption('#tryon-size', 'M');
    // The parametric mannequin, which `generate body` makes for the CLI's `dress` too.
    await page.selectOption('#tryon-body', 'mannequin');
    // The page's own thread: every task over 50 ms while the try-on runs, and the frames.
    await page.evaluate(() => {
      window.longTasks = [];
      new PerformanceObserver((l) => { for (const e of l.getEntries()) window.longTasks.push(e.duration); })
        .observe({ type: 'longtask' });
    });
    await page.click('#tryon-go');
    await page.waitForFunction(() => window.hall.tryon.dressed || window.hall.tryon.error, null, { timeout: 300000 });
    const t = await page.evaluate(() => ({ ...window.hall.tryon, longTasks: window.longTasks }));
    assert.equal(t.error, null);
    report = t.report;
    const native = dressNatively(path.join(site.out, ex.garment));
    const n = native.tryOn;
    console.log(`  try-on in the page: ${(t.tookMs / 1000).toFixed(1)} s as the visitor waits; its work ${Math.round(report.total_ms)} ms `
      + `(the dressing ${Math.round(report.dressing_ms)} ms, the drape ${report.drape.frames} frames of ${Math.round(report.drape.ms_per_frame)} ms); `
      + `the CLI's try-on ${Math.round(n.total_ms)} ms (${Math.round(n.dressing_ms)} ms, ${Math.round(n.drape.ms_per_frame)} ms a frame); `
      + `the page's longest task ${Math.round(Math.max(0, ...t.longTasks))} ms, its frames ${frameSpread(t.frameMs)}; the longest on its thread ${JSON.stringify(t.longest)}; the worker ${JSON.stringify(report.worker)}; the stages began at ${JSON.stringify(t.timeline)} `
      + '(software WebGL on the same cores as the worker)');
    // What one frame of the booth costs to draw with nothing else running (the dressed avatar
    // turned a little every frame): software WebGL's own pace, which bounds the frames above.
    const drawing = await page.evaluate(() => new Promise((done) => {
      const t = [];
      const f = (now) => {
        t.push(now);
        window.hall.redrawBooth();
        if (t.length < 20) requestAnimationFrame(f);
        else done((t[t.length - 1] - t[1]) / (t.length - 2));
      };
      requestAnimationFrame(f);
    }));
    console.log(`  the booth drawn every frame with the worker idle: ${Math.round(drawing)} ms a frame`);
    assert.equal(report.vertices_inside, 0, 'cardigan vertices inside the avatar');
    assert.equal(report.verdict, native.verdict);
    assert.equal(report.vertices, n.vertices);
    assert.ok(report.total_ms <= 3 * n.total_ms, `the page's try-on took ${report.total_ms} ms, the CLI's ${n.total_ms} ms`);
    // The page is not held up by the try-on: no piece of its work on the page's thread (a
    // message from the worker, a drawing of the booth) took 50 ms. (The Long Tasks API's list,
    // printed above, also holds the browser's own work: on this shared two-core machine a
    // click's handling took 51-113 ms in three runs of nine, the try-on's longest 10-24 ms.)
    assert.ok(t.longest.ms < 50, `the page was held up ${t.longest.ms} ms by ${t.longest.what}`);
    for (const s of ['making the avatar', 'sizing', 'sewing', 'draping']) assert.ok(t.stages.includes(s), `${s}: ${t.stages}`);
    await afterFrames(page, 3);
    const after = await sample(page);
    assert.ok(after.blue_share > before.blue_share + 0.01, `no blue cardigan in the booth: ${JSON.stringify({ before, after })}`);
    await page.screenshot({ path: path.join(shots, 'web-try-on.png') });
    const fit = await page.evaluate(() => document.getElementById('tryon-fit').textContent);
    assert.ok(fit.includes(report.verdict_words[1]), fit);
    // The fit map: the cloth in the gap bands' colours, every vertex in one of them.
    await page.check('#tryon-map');
    await afterFrames(page, 3);
    const shares = await page.evaluate(() => window.hall.tryon.mapShares);
    assert.ok(Math.abs(shares.reduce((a, b) => a + b, 0) - 1) < 1e-9 && shares.length === 5, JSON.stringify(shares));
    const mapped = await sample(page);
    assert.ok(mapped.blue_share < after.blue_share, `the fit map did not colour the cloth: ${JSON.stringify({ after, mapped })}`);
    await page.screenshot({ path: path.join(shots, 'web-try-on-map.png') });
    await page.uncheck('#tryon-map');
  });

  await check('the dressed avatar waves, its cuff moves with it and the cloth hangs clear', async () => {
    assert.ok(report, 'dressed above');
    await page.click('#tryon-poses button[data-pose="wave"]');
    await page.waitForFunction(() => window.hall.tryon.pose === 'wave' || window.hall.tryon.error, null, { timeout: 120000 });
    const t = await page.evaluate(() => window.hall.tryon);
    assert.equal(t.error, null);
    assert.ok(t.cuffMovedMm > 300, `the cuff moved ${t.cuffMovedMm} mm`);
    assert.equal(t.posedInside, 0);
    // The panel says so of the pose, not of the A-pose's dressing.
    const line = await page.textContent('#tryon-inside');
    assert.ok(line.includes('wave') && line.includes('no part of it is inside'), line);
    await page.screenshot({ path: path.join(shots, 'web-try-on-wave.png') });
  });

  await check("a MakeHuman avatar of a visitor's own measurements is within 1 cm of them", async () => {
    assert.ok(plan.avatars, 'the site has the avatar data');
    const own = { stature_cm: 158, chest_cm: 90, waist_cm: 74, hip_cm: 99 };
    await page.selectOption('#tryon-body', 'makehuman');
    await page.check('#tryon-own');
    for (const [k, v] of Object.entries(own)) await page.fill(`#tryon-${k}`, String(v));
    // By the keyboard: the button focused, Enter presses it.
    await page.focus('#tryon-go');
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => window.hall.tryon.busy, null, { timeout: 10000 });
    await page.waitForFunction(() => window.hall.tryon.dressed || window.hall.tryon.error, null, { timeout: 300000 });
    const t = await page.evaluate(() => window.hall.tryon);
    assert.equal(t.error, null);
    assert.equal(t.report.avatar_body, 'makehuman');
    assert.ok(t.stages.includes('fetching the avatar data'), t.stages);
    assert.equal(t.report.vertices_inside, 0);
    console.log(`  the MakeHuman try-on: ${(t.tookMs / 1000).toFixed(1)} s, the avatar data fetched once`);
    await page.screenshot({ path: path.join(shots, 'web-try-on-makehuman.png') });
    for (const [k, v] of Object.entries(own)) {
      const got = t.report.avatar_cm[k];
      assert.ok(Math.abs(got - v) < 1, `${k}: asked ${v} cm, the avatar measures ${got} cm`);
    }
    // A measurement out of range is refused in words, nothing started.
    await page.fill('#tryon-stature_cm', '20');
    await page.click('#tryon-go');
    const said = await page.evaluate(() => ({ words: document.getElementById('tryon-stage').textContent, busy: window.hall.tryon.busy }));
    assert.ok(said.words.includes('give 120 to 210 cm') && !said.busy, JSON.stringify(said));
    await page.keyboard.press('Escape');
    assert.equal(await page.evaluate(() => document.getElementById('tryon').hidden), true);
  });
}

try {
  const builtin = path.join(root, 'assets/collection');
  const site = await serve(builtin, 'site', 18765);
  children.push(site.child);
  const plan = JSON.parse(fs.readFileSync(path.join(site.out, 'hall.json'), 'utf8'));
  const { page, errors } = await openHall(site.url);

  await check('the hall opens with every exhibit of the collection', async () => {
    const h = await page.evaluate(() => ({ error: window.hall.error, exhibits: window.hall.exhibits, skipped: window.hall.skipped }));
    assert.equal(h.error, null);
    const ids = fs.readdirSync(builtin).filter((d) => fs.existsSync(path.join(builtin, d, 'exhibit.ron')));
    assert.equal(h.exhibits.length, ids.length);
    assert.deepEqual(h.skipped, []);
    assert.deepEqual(errors, []);
  });

  await check('the hall is drawn, and walking up to a blue cardigan shows its cloth', async () => {
    await afterFrames(page, 3);
    const first = await sample(page);
    assert.ok(first.luminance_std > 8, `blank: ${JSON.stringify(first)}`);
    await page.screenshot({ path: path.join(shots, 'web-hall.png') });
    const blue = plan.exhibits.findIndex((e) => e.id.startsWith('blue'));
    assert.ok(blue >= 0, 'the built-in collection has a blue cardigan');
    await walkUpTo(page, blue);
    const near = await sample(page);
    assert.ok(near.blue_share > 0.01, `too little blue cloth in view: ${JSON.stringify(near)}`);
    await page.screenshot({ path: path.join(shots, 'web-exhibit.png') });
    const card = await page.evaluate(() => ({ hidden: document.getElementById('card').hidden, zh: document.getElementById('card-zh').textContent, en: document.getElementById('card-en').textContent }));
    assert.equal(card.hidden, false);
    assert.equal(card.zh, plan.exhibits[blue].title.zh);
    assert.equal(card.en, plan.exhibits[blue].title.en);
  });

  // Debian's Chromium here has none of the Chinese fonts the page names first, so the card's
  // Chinese title (shown above) must have fetched the site's own font.
  await check("the Chinese labels are drawn in the site's own font where the machine has none", async () => {
    const f = await page.evaluate(async () => {
      await document.fonts.ready;
      const faces = [...document.fonts].filter((x) => x.family.replace(/"/g, '') === 'Hakka Museum Sans');
      const r = await fetch('fonts/NotoSansSC-Subset.otf', { method: 'HEAD' });
      return { status: faces.map((x) => x.status), type: r.headers.get('content-type') };
    });
    assert.deepEqual(f.status, ['loaded'], JSON.stringify(f));
    assert.equal(f.type, 'font/otf');
  });

  await check('clicking an exhibit walks up to it and shows its card; Next shows the next', async () => {
    await page.evaluate(() => window.hall.closeCard());
    // From the courtyard's middle, the exhibit straight ahead (the first), clicked on screen.
    await walkUpTo(page, 0);
    await page.evaluate(() => window.hall.closeCard());
    const at = await page.evaluate(() => window.hall.screenOf(0));
    assert.ok(at.inFront);
    await page.mouse.click(at.x, at.y);
    await page.waitForTimeout(200);
    let h = await page.evaluate(() => ({ focused: window.hall.focused, zh: document.getElementById('card-zh').textContent, hidden: document.getElementById('card').hidden }));
    assert.equal(h.focused, 0);
    assert.equal(h.hidden, false);
    assert.equal(h.zh, plan.exhibits[0].title.zh);
    await page.click('#next');
    await page.waitForTimeout(200);
    h = await page.evaluate(() => ({ focused: window.hall.focused, zh: document.getElementById('card-zh').textContent }));
    assert.equal(h.focused, 1);
    assert.equal(h.zh, plan.exhibits[1].title.zh);
    // Its measurements, as the app's card gives them.
    const size = await page.evaluate(() => document.getElementById('card-size').textContent);
    const m = plan.exhibits[1].measurements;
    assert.equal(size, `胸围 chest ${Math.round(100 * m.chest_girth_m)} cm · 衣长 length ${Math.round(100 * m.length_m)} cm · 袖口 cuff ${Math.round(100 * m.cuff_girth_m)} cm`);
    assert.ok(m.chest_girth_m > 0.5 && m.chest_girth_m < 2, JSON.stringify(m));
    // Tab steps on as Next does.
    await page.keyboard.press('Tab');
    await page.waitForTimeout(200);
    assert.equal(await page.evaluate(() => window.hall.focused), 2);
    await page.keyboard.press('Escape');
    assert.equal(await page.evaluate(() => document.getElementById('card').hidden), true);
  });

  await check('a click on the floor walks there', async () => {
    await walkUpTo(page, 0);
    await page.evaluate(() => window.hall.closeCard());
    // Looking at the first exhibit from in front of it: a click low on the screen, on the
    // floor between the visitor and the plinth, walks forwards but not into the plinth.
    const before = await page.evaluate(() => window.hall.where());
    await page.mouse.click(200, 470);
    await page.waitForFunction(() => !window.hall.walking(), null, { timeout: 60000 });
    const after = await page.evaluate(() => window.hall.where());
    const forward = -(after.x - before.x) * Math.sin(before.yaw) - (after.z - before.z) * Math.cos(before.yaw);
    assert.ok(forward > 0.2, `did not walk forwards: ${JSON.stringify({ before, after })}`);
    const e = plan.exhibits[0];
    assert.ok(Math.hypot(after.x - e.position[0], after.z - e.position[2]) >= plan.hall.plinth_clearance - 1e-6);
    assert.equal(await page.evaluate(() => window.hall.focused), -1);
  });

  await check('walking goes where the visitor looks and stops at the wall', async () => {
    const before = await page.evaluate(() => window.hall.where());
    await hold(page, ['ShiftLeft', 'KeyS'], 2500);
    const after = await page.evaluate(() => window.hall.where());
    const moved = Math.hypot(after.x - before.x, after.z - before.z);
    assert.ok(moved > 1, `did not walk: ${JSON.stringify({ before, after })}`);
    // Backwards: away from where it looks (forward is (−sin yaw, −cos yaw)).
    const back = (after.x - before.x) * Math.sin(before.yaw) + (after.z - before.z) * Math.cos(before.yaw);
    assert.ok(back > 0.9 * moved - 0.5, `walked sideways: ${JSON.stringify({ before, after })}`);
    // Long enough to reach the wall from anywhere: it stops inside it.
    await hold(page, ['ShiftLeft', 'KeyS'], 5000);
    const end = await page.evaluate(() => window.hall.where());
    const r = Math.hypot(end.x, end.z);
    assert.ok(r <= plan.hall.radius - plan.hall.wall_clearance + 1e-6, `through the wall: r = ${r}`);
    for (const e of plan.exhibits) {
      assert.ok(Math.hypot(end.x - e.position[0], end.z - e.position[2]) >= plan.hall.plinth_radius, 'inside a plinth');
    }
  });
  await tryOnChecks(page, site, plan);
  await page.close();

  await check('on a phone the try-on panel sits below the booth and answers taps', async () => {
    const ctx = await browser.newContext({ viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true });
    const phone = await ctx.newPage();
    const errors = [];
    phone.on('pageerror', (e) => errors.push(String(e)));
    await phone.goto(site.url);
    await phone.waitForFunction(() => window.hall && (window.hall.ready || window.hall.error), null, { timeout: 90000 });
    await phone.tap('#open-tryon');
    await phone.waitForFunction(() => !document.getElementById('tryon-go').disabled, null, { timeout: 60000 });
    const box = await phone.evaluate(() => {
      const r = document.getElementById('tryon').getBoundingClientRect();
      return { top: r.top, bottom: r.bottom, width: r.width };
    });
    assert.ok(box.top >= 844 * 0.5 && box.bottom <= 844 + 1 && box.width >= 380, JSON.stringify(box));
    await phone.tap('#tryon-own');
    assert.equal(await phone.evaluate(() => document.getElementById('tryon-measures').hidden), false);
    await phone.tap('#tryon-close');
    assert.equal(await phone.evaluate(() => document.getElementById('tryon').hidden), true);
    assert.deepEqual(errors, []);
    await ctx.close();
  });

  // A collection with one exhibit whose garment file is broken: the others shown, it named.
  const broken = path.join(work, 'broken');
  fs.cpSync(builtin, broken, { recursive: true });
  const victim = plan.exhibits[2].id;
  const glb = path.join(broken, victim, 'garment.glb');
  const bytes = fs.readFileSync(glb);
  fs.writeFileSync(glb, bytes.subarray(0, 200));
  const bad = await serve(broken, 'broken-site', 18766);
  children.push(bad.child);
  await check('an unreadable exhibit is named and the rest are shown', async () => {
    const { page, errors } = await openHall(bad.url);
    const h = await page.evaluate(() => ({ error: window.hall.error, exhibits: window.hall.exhibits.map((e) => e.id), skipped: window.hall.skipped, notice: document.getElementById('skipped').textContent, hidden: document.getElementById('skipped').hidden }));
    assert.equal(h.error, null);
    assert.equal(h.exhibits.length, plan.exhibits.length - 1);
    assert.ok(!h.exhibits.includes(victim));
    assert.equal(h.hidden, false);
    assert.ok(h.notice.includes(victim) && h.notice.includes('could not be shown'), h.notice);
    assert.deepEqual(errors, []);
    await page.close();
  });

  await check("a cardigan's broken file is said in words in the try-on, and the next try works", async () => {
    const bplan = JSON.parse(fs.readFileSync(path.join(bad.out, 'hall.json'), 'utf8'));
    const file = path.join(bad.out, bplan.exhibits[0].garment);
    const good = fs.readFileSync(file);
    fs.writeFileSync(file, good.subarray(0, 300));
    const { page } = await openHall(bad.url);
    await page.evaluate(() => window.hall.openTryOn(0));
    await page.waitForFunction(() => !document.getElementById('tryon-go').disabled, null, { timeout: 60000 });
    await page.selectOption('#tryon-body', 'mannequin');
    await page.click('#tryon-go');
    await page.waitForFunction(() => window.hall.tryon.error || window.hall.tryon.dressed, null, { timeout: 60000 });
    const t = await page.evaluate(() => ({ error: window.hall.tryon.error, words: document.getElementById('tryon-stage').textContent, busy: window.hall.tryon.busy }));
    assert.ok(t.error && t.error.includes("the cardigan's file could not be read"), JSON.stringify(t));
    assert.ok(t.words.includes('could not finish') && !t.busy, JSON.stringify(t));
    // Mended, the same page tries it on.
    fs.writeFileSync(file, good);
    await page.click('#tryon-go');
    await page.waitForFunction(() => window.hall.tryon.error || window.hall.tryon.dressed, null, { timeout: 300000 });
    assert.equal(await page.evaluate(() => window.hall.tryon.error), null);
    await page.close();
  });

  await check('a broken building file is said in words', async () => {
    fs.writeFileSync(path.join(bad.out, 'hall.glb'), 'not a glb');
    const { page } = await openHall(bad.url);
    const h = await page.evaluate(() => ({ error: window.hall.error, shown: document.getElementById('status').textContent }));
    assert.ok(h.error && h.error.includes("hall's building could not be loaded"), JSON.stringify(h));
    assert.equal(h.shown, h.error);
    await page.close();
  });
} catch (e) {
  failed = true;
  console.error(`FAIL: ${e.stack || e}`);
} finally {
  await browser.close();
  for (const c of children) c.kill();
  if (!process.env.HAKKA_WEB_SHOTS) fs.rmSync(work, { recursive: true, force: true });
}
if (failed) process.exit(1);
console.log('web: all checks passed');
