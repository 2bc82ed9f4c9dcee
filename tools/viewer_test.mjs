#!/usr/bin/env node
// Test of pelt's web viewer in headless Chromium, on a synthetic Draco .glb
// that follows pelt's node naming (skin, lips, fur.shell.NN with pelt_fur
// extras, bone.*): triangle counts, grouping by name, the toggles, the fur
// layer and length sliders, drag and drop, and a clear error on a broken file.
//
//   node tools/viewer_test.mjs [--keep DIR]      exit 0 when every check passes
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { Document, NodeIO } from '@gltf-transform/core';
import { KHRDracoMeshCompression } from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';
import { startServer } from './serve.mjs';

const require = createRequire(import.meta.url);

// A UV sphere: positions, normals, indices.
function sphere(radius, center, rows, cols) {
  const pos = [], nrm = [], idx = [];
  for (let r = 0; r <= rows; r++) {
    const phi = Math.PI * r / rows;
    for (let c = 0; c <= cols; c++) {
      const th = 2 * Math.PI * c / cols;
      const n = [Math.sin(phi) * Math.cos(th), Math.cos(phi), Math.sin(phi) * Math.sin(th)];
      nrm.push(...n);
      pos.push(center[0] + radius * n[0], center[1] + radius * n[1], center[2] + radius * n[2]);
    }
  }
  for (let r = 0; r < rows; r++) {
    for (let c = 0; c < cols; c++) {
      const a = r * (cols + 1) + c, b = a + cols + 1;
      if (r > 0) idx.push(a, a + 1, b);
      if (r < rows - 1) idx.push(a + 1, b + 1, b);
    }
  }
  return { pos: new Float32Array(pos), nrm: new Float32Array(nrm), idx: new Uint32Array(idx), triangles: idx.length / 3 };
}

async function makeGlb(file) {
  const doc = new Document();
  const buffer = doc.createBuffer();
  const scene = doc.createScene('pelt').setExtras({ pelt: { front: [0, 0, 1], up: [0, 1, 0], fur: { layers: 4, length: 0.04 } } });
  const expected = { triangles: 0, groups: { skin: 0, lips: 0, fur: 0, anatomy: 0, other: 0 } };
  const add = (name, geo, color, group, extras, alpha) => {
    const prim = doc.createPrimitive()
      .setAttribute('POSITION', doc.createAccessor().setType('VEC3').setArray(geo.pos).setBuffer(buffer))
      .setAttribute('NORMAL', doc.createAccessor().setType('VEC3').setArray(geo.nrm).setBuffer(buffer))
      .setIndices(doc.createAccessor().setType('SCALAR').setArray(geo.idx).setBuffer(buffer));
    const mat = doc.createMaterial(name).setBaseColorFactor(color).setRoughnessFactor(0.8);
    if (alpha) mat.setAlphaMode('MASK').setAlphaCutoff(0.5).setDoubleSided(true);
    prim.setMaterial(mat);
    const mesh = doc.createMesh(name).addPrimitive(prim);
    const node = doc.createNode(name).setMesh(mesh);
    if (extras) node.setExtras(extras);
    scene.addChild(node);
    expected.triangles += geo.triangles;
    expected.groups[group] += geo.triangles;
  };
  add('skin', sphere(0.1, [0, 0, 0], 24, 32), [0.8, 0.6, 0.5, 1], 'skin');
  add('lips', sphere(0.02, [0, -0.03, 0.1], 8, 12), [0.3, 0.1, 0.1, 1], 'lips');
  for (let i = 0; i < 4; i++) {
    const h = 0.01 * (i + 1);
    add(`fur.shell.${String(i).padStart(2, '0')}`, sphere(0.1 + h, [0, 0, 0], 24, 32), [0.5, 0.35, 0.2, 1], 'fur',
      { pelt_fur: { layer: i, height: h } }, false);
  }
  add('bone.skull', sphere(0.06, [0, 0.01, 0], 10, 14), [0.9, 0.85, 0.75, 1], 'anatomy');
  doc.createExtension(KHRDracoMeshCompression).setRequired(true)
    .setEncoderOptions({ method: KHRDracoMeshCompression.EncoderMethod.EDGEBREAKER });
  const io = new NodeIO().registerExtensions([KHRDracoMeshCompression]).registerDependencies({
    'draco3d.encoder': await draco3d.createEncoderModule(),
    'draco3d.decoder': await draco3d.createDecoderModule(),
  });
  await io.write(file, doc);
  return expected;
}

const failures = [];
function check(cond, what) {
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${what}`);
  if (!cond) failures.push(what);
}

async function main() {
  const keep = process.argv.indexOf('--keep') >= 0 ? process.argv[process.argv.indexOf('--keep') + 1] : null;
  const dir = keep || fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-viewer-test-'));
  fs.mkdirSync(dir, { recursive: true });
  const glb = path.join(dir, 'synthetic.glb');
  const expected = await makeGlb(glb);
  const broken = path.join(dir, 'broken.glb');
  fs.writeFileSync(broken, fs.readFileSync(glb).subarray(0, 900));

  const executablePath = process.env.PELT_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(executablePath)) {
    console.log(`skip: ${executablePath} not found`);
    return 0;
  }
  const { chromium } = require('playwright-core');
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-chromium-'));
  const { server, url } = await startServer({ glb, port: 0 });
  const consoleErrors = [];
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath, headless: true, viewport: { width: 640, height: 480 },
    args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(e.message));
    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.peltViewer && (window.peltViewer.ready || window.peltViewer.error), null, { timeout: 60000 });
    const s = await page.evaluate(() => ({ ...window.peltViewer, meshes: window.peltViewer.meshes }));
    check(s.error === null, `loads without error (${s.error})`);
    check(s.triangles === expected.triangles, `decodes ${expected.triangles} triangles (got ${s.triangles})`);
    for (const g of Object.keys(expected.groups)) {
      check(s.groups[g] === expected.groups[g], `group ${g}: ${expected.groups[g]} triangles (got ${s.groups[g]})`);
    }
    check(s.meshes.some((m) => m.name === 'fur.shell.03'), 'keeps dotted node names (fur.shell.03)');
    check(s.furLayers === 4 && s.furHeights === true, `finds 4 fur shells with heights (got ${s.furLayers}, ${s.furHeights})`);

    const full = await page.evaluate(() => window.peltViewer.canvasStats());
    check(full.coverage > 0.05 && full.stddev > 2, `draws the model (coverage ${full.coverage.toFixed(3)})`);

    // Toggles change what is drawn.
    await page.evaluate(() => { for (const g of ['skin', 'lips', 'fur', 'anatomy']) window.peltViewer.setVisible(g, false); });
    const none = await page.evaluate(() => window.peltViewer.canvasStats());
    check(none.coverage < 0.001, `hiding every group leaves the background (coverage ${none.coverage.toFixed(4)})`);
    await page.evaluate(() => window.peltViewer.setVisible('anatomy', true));
    const bone = await page.evaluate(() => window.peltViewer.canvasStats());
    check(bone.coverage > 0.01 && bone.coverage < full.coverage, `anatomy alone is smaller than everything (${bone.coverage.toFixed(3)} < ${full.coverage.toFixed(3)})`);
    await page.evaluate(() => { for (const g of ['skin', 'lips', 'fur']) window.peltViewer.setVisible(g, true); });

    // Fur layer slider: 1 layer draws less than 4 (outer shells are larger).
    await page.evaluate(() => window.peltViewer.setFurLayers(1));
    const oneLayer = await page.evaluate(() => window.peltViewer.canvasStats());
    await page.evaluate(() => window.peltViewer.setFurLayers(4));
    const fourLayers = await page.evaluate(() => window.peltViewer.canvasStats());
    check(oneLayer.coverage < fourLayers.coverage, `1 fur layer covers less than 4 (${oneLayer.coverage.toFixed(3)} < ${fourLayers.coverage.toFixed(3)})`);

    // Fur length slider: factor 3 makes the outer shell larger.
    await page.evaluate(() => window.peltViewer.setFurLength(3));
    const long = await page.evaluate(() => window.peltViewer.canvasStats());
    check(long.coverage > fourLayers.coverage, `fur length x3 covers more (${long.coverage.toFixed(3)} > ${fourLayers.coverage.toFixed(3)})`);
    await page.evaluate(() => window.peltViewer.setFurLength(1));
    const back = await page.evaluate(() => window.peltViewer.canvasStats());
    check(Math.abs(back.coverage - fourLayers.coverage) < 0.002, 'fur length x1 restores the shells');

    // Views: the three-quarter view differs from the front view.
    await page.evaluate(() => { window.peltViewer.setVisible('fur', false); window.peltViewer.setView('front'); });
    const front = await page.evaluate(() => window.peltViewer.canvasStats());
    await page.evaluate(() => window.peltViewer.setView('side'));
    const side = await page.evaluate(() => window.peltViewer.canvasStats());
    check(Math.abs(front.mean - side.mean) > 0.01, 'front and side views differ');

    // Drag and drop of a .glb.
    await page.evaluate(async () => {
      const blob = await (await fetch('model.glb')).blob();
      const dt = new DataTransfer();
      dt.items.add(new File([blob], 'dropped.glb', { type: 'model/gltf-binary' }));
      window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await page.waitForFunction(() => window.peltViewer.file === 'dropped.glb' && window.peltViewer.ready, null, { timeout: 60000 });
    const dropped = await page.evaluate(() => window.peltViewer.triangles);
    check(dropped === expected.triangles, `a dropped .glb loads (${dropped} triangles)`);
    check(consoleErrors.length === 0, `no console errors (${consoleErrors.join(' | ')})`);

    // A broken file gives a readable error on the page.
    const bytes = fs.readFileSync(broken).toString('base64');
    await page.evaluate(async (b64) => {
      const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      await window.peltViewer.loadBuffer(bin.buffer, 'broken.glb');
    }, bytes);
    const err = await page.evaluate(() => ({ error: window.peltViewer.error, ready: window.peltViewer.ready,
      shown: document.getElementById('error').textContent }));
    check(typeof err.error === 'string' && err.error.includes('broken.glb') && !err.ready, `a broken file reports an error (${err.error})`);
    check(err.shown.includes('broken.glb'), 'the error is shown on the page');
  } finally {
    await context.close().catch(() => {});
    server.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
    if (!keep) fs.rmSync(dir, { recursive: true, force: true });
  }
  console.log(failures.length ? `viewer test: ${failures.length} failed` : 'viewer test: all passed');
  return failures.length ? 1 : 0;
}

main().then((c) => process.exit(c), (e) => { console.error(e); process.exit(1); });
