#!/usr/bin/env node
// Test of pelt's wrinkle runtime in the web viewer (WebAssembly, headless
// Chromium) on a pelt-creature .glb:
//   - the native check (runtime_check) reproduces the file's color map and
//     prints a hash per case of examples/web-viewer/runtime/cases.json;
//   - the viewer loads the file with the runtime, and for every case its map
//     has the native hash, the texture on the GPU equals the map byte for byte,
//     and only the dirty rectangles were uploaded (counted at gl.texSubImage2D);
//   - AU12 = 1 changes pixels in the lower face and none in the forehead;
//   - a .glb without pelt's extras loads as a plain model; broken wrinkle extras
//     and a broken file are reported; no console errors.
//
//   node tools/runtime_test.mjs --glb FILE.glb --runtime pelt_runtime.js --check runtime_check --cases cases.json
//        [--shots DIR]        also write viewer screenshots (rest, smile, surprise, age 70) and the
//                             frame-time readout after the benchmark sequence
//        [--bench FRAMES]     time FRAMES updates of the benchmark sequence (no other checks; the minimum
//                             and median of seven passes after four warm-ups)
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { startServer } from './serve.mjs';

const require = createRequire(import.meta.url);

function args(argv) {
  const o = { glb: null, runtime: null, check: null, cases: null, shots: null, bench: 0 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--glb') o.glb = argv[++i];
    else if (a === '--runtime') o.runtime = argv[++i];
    else if (a === '--check') o.check = argv[++i];
    else if (a === '--cases') o.cases = argv[++i];
    else if (a === '--shots') o.shots = argv[++i];
    else if (a === '--bench') o.bench = Number(argv[++i]);
    else throw new Error('unknown argument ' + a);
  }
  if (!o.glb || !o.runtime) throw new Error('usage: runtime_test.mjs --glb FILE --runtime pelt_runtime.js [--check EXE --cases FILE] [--shots DIR] [--bench N]');
  return o;
}

const failures = [];
const started = Date.now();
function check(cond, what) {
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${what} [${((Date.now() - started) / 1000).toFixed(1)} s]`);
  if (!cond) failures.push(what);
}

// The glb's JSON chunk, and the glb rebuilt with a changed JSON (same binary chunk).
function glbJson(buf) {
  const len = buf.readUInt32LE(12);
  return { json: JSON.parse(buf.subarray(20, 20 + len).toString('utf8')), rest: buf.subarray(20 + len) };
}
function glbWith(buf, mutate) {
  const { json, rest } = glbJson(buf);
  mutate(json);
  let text = Buffer.from(JSON.stringify(json), 'utf8');
  const pad = (4 - (text.length % 4)) % 4;
  text = Buffer.concat([text, Buffer.alloc(pad, 0x20)]);
  const head = Buffer.alloc(20);
  head.writeUInt32LE(0x46546c67, 0);
  head.writeUInt32LE(2, 4);
  head.writeUInt32LE(12 + 8 + text.length + rest.length, 8);
  head.writeUInt32LE(text.length, 12);
  head.writeUInt32LE(0x4e4f534a, 16);
  return Buffer.concat([head, text, rest]);
}

// In the page: count every texel the WebGL context receives, by call.
function installUploadCounter() {
  const gl = document.getElementById('view').getContext('webgl2');
  const counter = { sub: 0, subCalls: 0, full: 0, fullCalls: 0 };
  const sub = gl.texSubImage2D.bind(gl), img = gl.texImage2D.bind(gl), st = gl.texStorage2D.bind(gl);
  gl.texSubImage2D = (...a) => { counter.sub += a[4] * a[5]; counter.subCalls++; return sub(...a); };
  gl.texImage2D = (...a) => { counter.fullCalls++; if (a.length >= 8) counter.full += a[3] * a[4]; return img(...a); };
  gl.texStorage2D = (...a) => { counter.fullCalls++; return st(...a); };
  window.peltUploads = counter;
}

// In the page: runs one case on a fresh runtime; returns hash, texels uploaded (counted at the GL call),
// texels the runtime reported, GPU differences.
async function runCase(c) {
  const e = window.peltViewer.expression;
  e.pause(true);
  await e.reset();
  const counter = window.peltUploads;
  counter.sub = 0; counter.subCalls = 0; counter.full = 0; counter.fullCalls = 0;
  let reported = 0, maxFrame = 0, frames = 0;
  for (const s of c.steps) {
    for (const au of e.actionUnits) e.values[au] = 0;
    const units = s.expression ? e.expressions[s.expression] : (s.units || {});
    for (const [k, v] of Object.entries(units)) e.values[Number(k.slice(2))] = v;
    e.ageYears = typeof s.age === 'number' ? s.age : 0;
    for (const dt of s.frames) {
      const r = e.step(dt);
      reported += r.texels;
      maxFrame = Math.max(maxFrame, r.texels);
      frames++;
    }
  }
  return { hash: e.hash(), uploaded: counter.sub, fullUploads: counter.fullCalls, reported, maxFrame, frames,
    gpuDiff: e.gpuDifferences(), size: e.size() };
}

// In the page: the benchmark sequence (named expressions in turn, each eased in and out over 60
// frames; as benchmarks/web_runtime), timed as a whole (performance.now() is coarse in a page).
// Four warm-up passes (the engine runs WebAssembly in a baseline tier first and swaps in the
// optimized code once it is compiled in the background: the pass after two warm-ups still ran
// 3-4x slower at times on the loaded 2-core machine), then seven timed passes of the runtime's
// update alone and three with the viewer's uploads, each on a fresh runtime; the minimum and the
// median of the passes, so the number compares with the native benchmark's best repetition
// rather than with whatever else the machine ran meanwhile.
async function bench(frames) {
  const e = window.peltViewer.expression;
  e.pause(true);
  const names = Object.keys(e.expressions);
  const run = (frame) => {
    let texels = 0;
    for (let k = 0; k < frames; k++) {
      const name = names[Math.floor(k / 60) % names.length];
      const w = Math.fround(0.5 - 0.5 * Math.cos((2 * Math.PI * (k % 60)) / 60));
      const units = {};
      for (const au of e.actionUnits) units[au] = 0;
      for (const [u, v] of Object.entries(e.expressions[name])) units[Number(u.slice(2))] = Math.fround(v * w);
      texels += frame(units);
    }
    return texels;
  };
  const updateOnly = async () => {
    await e.reset();
    const w = e.runtime();
    const t0 = performance.now();
    const texels = run((units) => {
      for (const au of w.actionUnits) w.setActionUnit(au, units[au] || 0);
      return w.update(1 / 60).texels;
    });
    return { ms: (performance.now() - t0) / frames, texels };
  };
  const withUploads = async () => {
    await e.reset();
    const t0 = performance.now();
    run((units) => {
      Object.assign(e.values, units);
      return e.step(1 / 60).texels;
    });
    return (performance.now() - t0) / frames;
  };
  for (let pass = 0; pass < 4; pass++) await updateOnly();
  const update = [], upload = [];
  let texels = 0;
  for (let pass = 0; pass < 7; pass++) {
    const r = await updateOnly();
    update.push(r.ms);
    texels = r.texels;
  }
  for (let pass = 0; pass < 3; pass++) upload.push(await withUploads());
  const stats = (v) => {
    const s = [...v].sort((a, b) => a - b);
    return { min: s[0], median: s[s.length >> 1] };
  };
  const u = stats(update), up = stats(upload);
  return { frames, updateMinMs: u.min, updateMedianMs: u.median, withUploadMinMs: up.min, withUploadMedianMs: up.median,
    updatePassesMs: update.map((x) => Number(x.toFixed(4))), texelsPerFrame: texels / frames, size: e.size() };
}

// In the page: pixels of the front view that change between two states, split by rows of the skin's box.
function changedRows(before, after, box) {
  const w = before.width, h = before.height;
  let top = 0, lower = 0, total = 0;
  for (let y = 0; y < h; y++) {
    const yDown = h - 1 - y;  // GL rows are bottom first
    for (let x = 0; x < w; x++) {
      const i = 4 * (y * w + x);
      const d = Math.abs(before.data[i] - after.data[i]) + Math.abs(before.data[i + 1] - after.data[i + 1]) +
        Math.abs(before.data[i + 2] - after.data[i + 2]);
      if (d <= 3) continue;
      total++;
      const t = (yDown - box.y0) / (box.y1 - box.y0);
      if (t < 0.25) top++;
      if (t > 0.5) lower++;
    }
  }
  return { top, lower, total };
}

async function main() {
  const o = args(process.argv.slice(2));
  const executablePath = process.env.PELT_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(executablePath)) {
    console.log(`skip: ${executablePath} not found`);
    return 0;
  }
  const glbBytes = fs.readFileSync(o.glb);
  const cases = o.cases ? JSON.parse(fs.readFileSync(o.cases, 'utf8')).cases : [];
  let native = null;
  if (o.check && !o.bench) {
    native = JSON.parse(execFileSync(o.check, [o.glb, o.cases], { encoding: 'utf8' }));
    check(native.texture_matches === true, `native runtime rebuilds the file's ${native.size}² color map exactly`);
  }

  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-runtime-test-'));
  const plain = path.join(dir, 'plain.glb');
  fs.writeFileSync(plain, glbWith(glbBytes, (j) => { for (const s of j.scenes || []) delete s.extras; }));
  const badExtras = path.join(dir, 'bad-extras.glb');
  fs.writeFileSync(badExtras, glbWith(glbBytes, (j) => {
    const w = j.scenes[j.scene || 0].extras.pelt.wrinkles;
    w.furrows[0].pieces[0][0] = 'NaN';
  }));

  const { chromium } = require('playwright-core');
  // Extra Chromium switches for experiments, e.g. PELT_CHROMIUM_ARGS=--js-flags=--no-liftoff.
  const extraArgs = (process.env.PELT_CHROMIUM_ARGS || '').split(' ').filter(Boolean);
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-chromium-'));
  const { server, url } = await startServer({ glb: o.glb, port: 0, runtime: o.runtime });
  const consoleErrors = [];
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath, headless: true, viewport: { width: 1000, height: 720 },
    args: [...extraArgs, '--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(e.message));
    await page.goto(url + '&view=front', { waitUntil: 'load' });
    await page.waitForFunction(() => window.peltViewer && (window.peltViewer.ready || window.peltViewer.error), null, { timeout: 120000 });
    const s = await page.evaluate(() => ({ error: window.peltViewer.error, available: window.peltViewer.expression.available,
      note: window.peltViewer.expression.note, aus: window.peltViewer.expression.actionUnits }));
    check(s.error === null, `loads without error (${s.error})`);
    check(s.available === true, `runs pelt's wrinkle runtime in WebAssembly (${s.note})`);
    check(s.aus.length > 0, `sliders for the action units AU${s.aus.join(', AU')}`);
    const sliders = await page.evaluate(() => document.querySelectorAll('#au-sliders input[type=range]').length);
    check(sliders === s.aus.length, `one slider per action unit (${sliders})`);
    await page.evaluate(installUploadCounter);

    if (o.bench) {
      const b = await page.evaluate(bench, o.bench);
      console.log(JSON.stringify({ wasm: b }));
      return failures.length ? 1 : 0;
    }

    for (const c of cases) {
      const r = await page.evaluate(runCase, c);
      const n = native.cases[c.name];
      check(n && r.hash === n.hash, `${c.name}: WebAssembly color map hash ${r.hash} = native ${n && n.hash}`);
      check(r.gpuDiff === 0, `${c.name}: the texture on the GPU equals the runtime's map (${r.gpuDiff} bytes differ)`);
      check(r.uploaded === r.reported && r.fullUploads === 0,
        `${c.name}: uploads only the dirty rectangles (${r.uploaded} texels sent, ${r.reported} reported, ${r.fullUploads} whole-texture uploads)`);
      // A change of age redraws everything (the microstructure deepens); expressions alone redraw a part.
      if (c.steps.length && c.steps.every((st) => typeof st.age !== 'number')) {
        check(r.uploaded > 0 && r.maxFrame < r.size * r.size / 4,
          `${c.name}: partial uploads (largest frame ${r.maxFrame} of ${r.size * r.size} texels)`);
      }
    }

    // AU12 = 1: the lower face changes, the forehead does not.
    await page.evaluate(async () => {
      const e = window.peltViewer.expression;
      e.pause(true);
      await e.reset();
      window.peltViewer.setView('front');
      window.peltViewer.setVisible('fur', false);
      window.peltBefore = window.peltViewer.readCanvas();
      window.peltBox = window.peltViewer.screenBox('skin');
    });
    const rows = await page.evaluate((fn) => {
      const e = window.peltViewer.expression;
      e.values[12] = 1;
      e.step(1.0);
      const after = window.peltViewer.readCanvas();
      return (0, eval)('(' + fn + ')')(window.peltBefore, after, window.peltBox);
    }, changedRows.toString());
    check(rows.lower > 0 && rows.top === 0,
      `AU12 = 1 changes ${rows.lower} pixels in the lower face, ${rows.top} in the forehead (top quarter)`);
    await page.evaluate(() => window.peltViewer.setVisible('fur', true));

    if (o.shots) {
      fs.mkdirSync(o.shots, { recursive: true });
      const shots = [['rest', 'rest', 0], ['smile', 'smile', 0], ['surprise', 'surprise', 0], ['age70', 'rest', 70]];
      for (const [file, name, age] of shots) {
        await page.evaluate(async ([n, a]) => {
          const e = window.peltViewer.expression;
          e.pause(true);
          await e.reset();
          e.applyExpression(n);
          e.setAge(a);
          e.step(1.0);
          window.peltViewer.setVisible('fur', false);
          window.peltViewer.setView('front');
        }, [name, age]);
        await page.waitForTimeout(300);
        await page.screenshot({ path: path.join(o.shots, `viewer-${file}.png`) });
      }
      // The readout after the benchmark sequence played frame by frame (each named expression eased in
      // and out over 60 frames of 1/60 s), as a person sees it after pressing the buttons in turn.
      await page.evaluate(async () => {
        const e = window.peltViewer.expression;
        e.pause(true);
        await e.reset();
        const names = Object.keys(e.expressions);
        for (const n of names) {
          const units = e.expressions[n];
          for (let f = 0; f < 60; f++) {
            const w = Math.sin(Math.PI * (f + 1) / 61);
            for (const [k, v] of Object.entries(units)) e.values[Number(k.slice(2))] = v * w;
            e.step(1 / 60);
          }
        }
        for (const k of Object.keys(e.values)) e.values[k] = 0;
        e.step(1 / 60);
        window.peltViewer.setVisible('fur', true);
        window.peltViewer.setView('front');
      });
      await page.waitForTimeout(300);
      await page.locator('#expression-stats').screenshot({ path: path.join(o.shots, 'viewer-readout.png') });
      console.log(`screenshots in ${o.shots}`);
    }

    // A .glb without pelt's extras: a plain model, no expression panel.
    const loadFile = async (file, name) => {
      const b64 = fs.readFileSync(file).toString('base64');
      return page.evaluate(async ([b, n]) => {
        const bin = Uint8Array.from(atob(b), (ch) => ch.charCodeAt(0));
        await window.peltViewer.loadBuffer(bin.buffer, n);
        const t0 = performance.now();
        while (!window.peltViewer.ready && !window.peltViewer.error && performance.now() - t0 < 60000) {
          await new Promise((r) => setTimeout(r, 50));
        }
        return { ready: window.peltViewer.ready, error: window.peltViewer.error, available: window.peltViewer.expression.available,
          note: window.peltViewer.expression.note, triangles: window.peltViewer.triangles };
      }, [b64, name]);
    };
    const p = await loadFile(plain, 'plain.glb');
    check(p.ready && p.error === null && !p.available && p.triangles > 0, `a .glb without pelt's extras loads as a plain model (${p.triangles} triangles, ${p.note})`);
    const b = await loadFile(badExtras, 'bad-extras.glb');
    check(b.ready && !b.available && /unusable/.test(b.note), `broken wrinkle extras are reported, the model still shows (${b.note})`);
    const broken = path.join(dir, 'broken.glb');
    fs.writeFileSync(broken, glbBytes.subarray(0, 2000));
    const br = await loadFile(broken, 'broken.glb');
    check(!br.ready && typeof br.error === 'string' && br.error.includes('broken.glb'), `a broken .glb is reported (${br.error})`);
    const fatal = consoleErrors.filter((m) => !m.includes('broken.glb'));
    check(fatal.length === 0, `no console errors (${fatal.join(' | ')})`);
  } finally {
    await context.close().catch(() => {});
    server.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
    fs.rmSync(dir, { recursive: true, force: true });
  }
  console.log(failures.length ? `runtime test: ${failures.length} failed` : 'runtime test: all passed');
  return failures.length ? 1 : 0;
}

main().then((c) => process.exit(c), (e) => { console.error(e); process.exit(1); });
