#!/usr/bin/env node
// Test of the wrinkle maps in a pelt-creature .glb (scene extras
// {"pelt": {"wrinkles": {"maps": ...}}}) and of the reference fragment shader
// examples/web-viewer/wrinkle_maps.frag, in headless Chromium (WebGL 2):
// the shader, fed only the file's textures (decoded by the browser, as an
// engine's page would) and the weights the extras describe, draws the colour
// map pelt's own wrinkle runtime (WebAssembly, the file's set-up) draws for the
// same action units and age, within the 8-bit rounding of the height maps; it
// reproduces what an expression changes; its second output, the normal of the
// combined height, is the runtime's tangent-space normal map within rounding
// (and closer to it than per-unit normal maps added up would be); and the
// masks cover every texel an action unit changes.
//
//   node tools/wrinkle_maps_test.mjs --glb FILE.glb --runtime pelt_runtime.js
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { startServer } from './serve.mjs';

const require = createRequire(import.meta.url);

function args(argv) {
  const o = { glb: null, runtime: null };
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--glb') o.glb = argv[++i];
    else if (argv[i] === '--runtime') o.runtime = argv[++i];
    else throw new Error('unknown argument ' + argv[i]);
  }
  if (!o.glb || !o.runtime) throw new Error('usage: wrinkle_maps_test.mjs --glb FILE.glb --runtime pelt_runtime.js');
  return o;
}

const failures = [];
// The normal's largest difference from the runtime's, in 8-bit levels (the heights are 8-bit per
// channel; measured on the default creature: 1).
const NORMAL_MAX = 2;
function check(cond, what) {
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${what}`);
  if (!cond) failures.push(what);
}

// In the page: everything from the served file.
async function inPage(cases) {
  const bytes = new Uint8Array(await (await fetch('/model.glb')).arrayBuffer());
  const dv = new DataView(bytes.buffer);
  const jsonLength = dv.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binStart = 20 + jsonLength + 8;
  const d = json.scenes[json.scene || 0].extras.pelt.wrinkles;
  const maps = d.maps;
  const png = (texture) => {
    const view = json.bufferViews[json.images[json.textures[texture].source].bufferView];
    return bytes.slice(binStart + (view.byteOffset || 0), binStart + (view.byteOffset || 0) + view.byteLength);
  };
  const { createWrinkles } = await import('/wrinkles.js');
  const factory = (await import('/pelt_runtime.js')).default;
  const size = d.size;

  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = size;
  const gl = canvas.getContext('webgl2');
  if (!gl) return { error: 'no WebGL 2' };
  const upload = async (texture) => {
    const bitmap = await createImageBitmap(new Blob([png(texture)], { type: 'image/png' }),
      { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
    const t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    return t;
  };
  const base = await upload(d.base_texture);
  const heights = [];
  for (const t of maps.heights) heights.push(await upload(t));
  const masks = await upload(maps.masks);

  let source = await (await fetch('/wrinkle_maps.frag')).text();
  source = source.replace('#version 300 es', `#version 300 es\n#define PELT_HEIGHT_TEXTURES ${heights.length}`);
  const compile = (type, text) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, text);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  };
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl.VERTEX_SHADER,
    '#version 300 es\nvoid main() { vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0); gl_Position = vec4(p, 0.0, 1.0); }'));
  gl.attachShader(program, compile(gl.FRAGMENT_SHADER, source));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) return { error: gl.getProgramInfoLog(program) };
  gl.useProgram(program);
  const unit = (name, t, i) => {
    gl.activeTexture(gl.TEXTURE0 + i);
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.uniform1i(gl.getUniformLocation(program, name), i);
  };
  unit('pelt_base', base, 0);
  unit('pelt_masks', masks, 1);
  heights.forEach((t, k) => unit(`pelt_heights[${k}]`, t, 2 + k));
  gl.uniform2f(gl.getUniformLocation(program, 'pelt_light'), maps.light[0], maps.light[1]);
  gl.uniform1f(gl.getUniformLocation(program, 'pelt_emboss'), maps.emboss);
  gl.uniform1f(gl.getUniformLocation(program, 'pelt_occlusion'), maps.occlusion);
  if (!Number.isFinite(maps.normal_scale) || typeof maps.normal !== 'string') {
    return { error: 'the extras do not say how to derive the normal (maps.normal_scale, maps.normal)' };
  }
  gl.uniform1f(gl.getUniformLocation(program, 'pelt_normal_scale'), maps.normal_scale);
  const fb = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
  for (let a = 0; a < 2; a++) {
    const target = gl.createTexture();
    gl.activeTexture(gl.TEXTURE0 + 2 + heights.length + a);
    gl.bindTexture(gl.TEXTURE_2D, target);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, size, size);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + a, gl.TEXTURE_2D, target, 0);
  }
  gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
  gl.viewport(0, 0, size, size);
  let lastNormal = null;

  // The shader's colour map for intensities {AU<n>: v} and an age in [0, 1].
  const draw = (units, age) => {
    const w = new Float32Array(4 * heights.length);
    let active = 0;
    maps.channels.forEach((name, k) => {
      const v = name === 'rest' ? 1 : name === 'age' ? age : (units[name] || 0);
      w[k] = v * maps.scales[k] * 255 / 127;
      if (k >= 2 && v !== 0) active |= 1 << (k - 2);
    });
    gl.uniform4fv(gl.getUniformLocation(program, 'pelt_weights'), w);
    gl.uniform1ui(gl.getUniformLocation(program, 'pelt_active'), active >>> 0);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const px = new Uint8Array(size * size * 4);
    gl.readBuffer(gl.COLOR_ATTACHMENT0);
    gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, px);
    lastNormal = new Uint8Array(size * size * 4);
    gl.readBuffer(gl.COLOR_ATTACHMENT1);
    gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, lastNormal);
    gl.readBuffer(gl.COLOR_ATTACHMENT0);
    return px;
  };
  // pelt's runtime for the same state (no plastic depth: update(0)).
  // One runtime for every state: update(0) adds no plastic depth, and an
  // incremental update equals a full redraw bit for bit.
  const reference = await createWrinkles(d, { base: png(d.base_texture), stamps: png(d.stamp_texture) }, factory,
    { normalMap: true });
  let refNormal = null;
  const runtime = async (units, age) => {
    for (const au of reference.actionUnits) reference.setActionUnit(au, units['AU' + au] || 0);
    reference.setAge(age);
    reference.update(0);
    refNormal = Uint8Array.from(reference.normal());
    return Uint8Array.from(reference.color());
  };
  const compare = (a, b) => {
    let sum = 0, max = 0, n = 0;
    for (let i = 0; i < a.length; i++) {
      if ((i & 3) === 3) continue;
      const e = Math.abs(a[i] - b[i]);
      sum += e; max = Math.max(max, e); n++;
    }
    return { mean: sum / n, max };
  };
  const out = { channels: maps.channels.length, textures: heights.length, cases: [] };
  const restRuntime = await runtime({}, 0);
  const restNormal = refNormal;
  // Per-unit normal maps (each unit alone at full intensity, and age 1), as a
  // file of baked normal maps would hold them, to show what adding them gives.
  const unitNormal = {};
  for (const name of maps.channels.slice(1)) {
    await runtime(name === 'age' ? {} : { [name]: 1 }, name === 'age' ? 1 : 0);
    unitNormal[name] = refNormal;
  }
  // Over every texel (max) and over the texels the state changes from rest (mean; every texel at rest).
  const normalError = (a, b) => {
    let sum = 0, max = 0, changed = 0, sumAll = 0;
    for (let i = 0; i < a.length; i += 4) {
      let e = 0, dr = 0;
      for (let k = 0; k < 3; k++) { e = Math.max(e, Math.abs(a[i + k] - b[i + k])); dr = Math.max(dr, Math.abs(b[i + k] - restNormal[i + k])); }
      max = Math.max(max, e);
      sumAll += e;
      if (dr !== 0) { sum += e; changed++; }
    }
    return { mean: changed ? sum / changed : sumAll / (a.length / 4), max, changed: changed || a.length / 4 };
  };
  for (const c of cases) {
    const units = c.expression ? d.expressions[c.expression] : (c.units || {});
    const age = c.age || 0;
    const ref = await runtime(units, age);
    const runtimeNormal = refNormal;
    const shader = draw(units, age);
    const normal = { ...normalError(lastNormal, runtimeNormal) };
    // rest + sum of weight * (unit's normal - rest), each component clamped to a byte.
    const added = new Uint8Array(runtimeNormal.length);
    for (let i = 0; i < added.length; i++) {
      if ((i & 3) === 3) { added[i] = 255; continue; }
      let v = restNormal[i] + age * (unitNormal.age[i] - restNormal[i]);
      for (const [name, w] of Object.entries(units)) if (unitNormal[name]) v += w * (unitNormal[name][i] - restNormal[i]);
      added[i] = Math.min(255, Math.max(0, Math.round(v)));
    }
    const add = normalError(added, runtimeNormal);
    normal.addedMean = add.mean;
    normal.addedMax = add.max;
    // Texels the state changes in the runtime, and how many of them the shader changes the same way (within 2).
    let changed = 0, followed = 0;
    for (let i = 0; i < ref.length; i += 4) {
      let dr = 0, ds = 0;
      for (let k = 0; k < 3; k++) { dr = Math.max(dr, Math.abs(ref[i + k] - restRuntime[i + k])); ds = Math.max(ds, Math.abs(shader[i + k] - ref[i + k])); }
      if (dr > 4) { changed++; if (ds <= 2) followed++; }
    }
    out.cases.push({ name: c.name, ...compare(shader, ref), changed, followed, normal });
  }
  // Masks: every texel an action unit changes at full intensity has its bit.
  const maskPx = draw({}, 0) && (() => {
    const fbm = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbm);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, masks, 0);
    const px = new Uint8Array(size * size * 4);
    gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, px);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    return px;
  })();
  let missing = 0, covered = 0;
  for (let k = 2; k < maps.channels.length; k++) {
    const name = maps.channels[k];
    const ref = await runtime({ [name]: 1 }, 0);
    for (let i = 0; i < ref.length; i += 4) {
      if (Math.max(Math.abs(ref[i] - restRuntime[i]), Math.abs(ref[i + 1] - restRuntime[i + 1]), Math.abs(ref[i + 2] - restRuntime[i + 2])) === 0) continue;
      const b = k - 2;
      if (maskPx[i + (b >> 3)] & (1 << (b & 7))) covered++; else missing++;
    }
  }
  out.masks = { covered, missing };
  reference.dispose();
  return out;
}

async function main() {
  const o = args(process.argv.slice(2));
  const executablePath = process.env.PELT_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(executablePath)) {
    console.log(`skip: ${executablePath} not found`);
    return 0;
  }
  const { chromium } = require('playwright-core');
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-chromium-'));
  const { server, url } = await startServer({ glb: o.glb, port: 0, runtime: o.runtime });
  const errors = [];
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath, headless: true, viewport: { width: 320, height: 240 },
    args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url.replace(/\?.*$/, '') + 'index.html', { waitUntil: 'load' });
    const cases = [
      { name: 'rest' }, { name: 'smile', expression: 'smile' }, { name: 'surprise', expression: 'surprise' },
      { name: 'age70', age: 50 / 70 }, { name: 'anger at 45', expression: 'anger', age: 25 / 70 },
    ];
    const r = await page.evaluate(inPage, cases);
    if (r.error) {
      check(false, `the shader runs: ${r.error}`);
    } else {
      console.log(`${r.channels} height channels in ${r.textures} textures`);
      for (const c of r.cases) {
        check(c.mean <= 0.5 && c.max <= 3,
          `${c.name}: the shader's colour map is the runtime's within rounding (mean ${c.mean.toFixed(4)}, max ${c.max} of 255)`);
        if (c.name !== 'rest') {
          check(c.changed > 100 && c.followed >= 0.98 * c.changed,
            `${c.name}: of the ${c.changed} texels the runtime changes, the shader draws ${c.followed} within 2`);
        }
        const n = c.normal;
        check(n.changed > 100 && n.mean <= 1 && n.max <= NORMAL_MAX,
          `${c.name}: the shader's normal of the combined height is the runtime's normal map within rounding ` +
          `(${n.changed} texels differ from rest; mean ${n.mean.toFixed(3)}, max ${n.max} of 255)` +
          (c.name === 'rest' ? '' : `; per-unit normal maps added: mean ${n.addedMean.toFixed(3)}, max ${n.addedMax}`));
        // Why the file stores heights and not normals: per-unit normal maps added up miss the normal of the sum.
        if (c.name !== 'rest') {
          check(n.addedMax > n.max,
            `${c.name}: per-unit normal maps added are off by up to ${n.addedMax} levels, the normal of the combined height by ${n.max}`);
        }
      }
      check(r.masks.covered > 0 && r.masks.missing === 0,
        `the masks mark every texel an action unit changes (${r.masks.covered} marked, ${r.masks.missing} missing)`);
    }
    check(errors.length === 0, `no console errors (${errors.join(' | ')})`);
  } finally {
    await context.close().catch(() => {});
    server.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  console.log(failures.length ? `wrinkle maps test: ${failures.length} failed` : 'wrinkle maps test: all passed');
  return failures.length ? 1 : 0;
}

main().then((c) => process.exit(c), (e) => { console.error(e); process.exit(1); });
