#!/usr/bin/env node
// Third-party checks of a .glb written by pelt-creature, against the report it
// printed with --json:
//   * the Khronos glTF validator finds 0 errors and 0 warnings,
//   * glTF Transform + draco3dgltf decode every mesh, and the decoded triangle
//     and vertex counts equal what pelt-creature reported,
//   * node names follow the convention (skin, lips, eye.L/R, mouth.interior, teeth, tongue,
//     fur.shell.NN, fur.fins, anatomy parts), and the built-in creature has its eyes and mouth,
//   * the morph targets (one per action unit, the same names on every mesh) line up
//     with glTF Transform's decode, and the expression animations go rest -> expression -> rest,
//   * the previews the report lists exist and are PNGs.
//
//   node examples/pelt-creature/check_creature.mjs REPORT.json [FILE.glb]
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';

const here = path.dirname(fileURLToPath(import.meta.url));
const tools = path.resolve(here, '..', '..', 'tools');
const require = createRequire(path.join(tools, 'package.json'));

const failures = [];
function check(cond, what) {
  console.log(`${cond ? 'ok  ' : 'FAIL'} ${what}`);
  if (!cond) failures.push(what);
}

async function main() {
  const [reportPath, glbArg] = process.argv.slice(2);
  if (!reportPath) {
    console.error('usage: node check_creature.mjs REPORT.json [FILE.glb]');
    return 1;
  }
  const report = JSON.parse(fs.readFileSync(reportPath, 'utf8'));
  check(report.ok === true, 'the report says ok');
  const glb = glbArg || path.resolve(path.dirname(reportPath), report.out);
  check(fs.existsSync(glb), `${glb} exists`);
  const bytes = new Uint8Array(fs.readFileSync(glb));
  const out = report.summary.output || {};
  check(out.bytes === bytes.length, `file size ${bytes.length} matches the report (${out.bytes})`);

  // Khronos validator.
  const validator = require('gltf-validator');
  const v = await validator.validateBytes(bytes, { maxIssues: 100, writeTimestamp: false });
  const issues = v.issues || {};
  const msgs = (issues.messages || []).filter((m) => m.severity <= 1).map((m) => `${m.code} ${m.pointer || ''}: ${m.message}`);
  check(issues.numErrors === 0, `validator: ${issues.numErrors} errors${issues.numErrors ? '\n      ' + msgs.join('\n      ') : ''}`);
  check(issues.numWarnings === 0, `validator: ${issues.numWarnings} warnings${issues.numWarnings ? '\n      ' + msgs.join('\n      ') : ''}`);

  // Decode with glTF Transform + draco3dgltf.
  const { NodeIO } = await import(require.resolve('@gltf-transform/core'));
  const { ALL_EXTENSIONS } = await import(require.resolve('@gltf-transform/extensions'));
  const draco3d = (await import(require.resolve('draco3dgltf'))).default;
  const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
    'draco3d.decoder': await draco3d.createDecoderModule(),
  });
  const doc = await io.readBinary(bytes);
  let triangles = 0, vertices = 0;
  const names = [];
  for (const node of doc.getRoot().listNodes()) {
    const mesh = node.getMesh();
    if (!mesh) continue;
    names.push(node.getName());
    for (const prim of mesh.listPrimitives()) {
      const pos = prim.getAttribute('POSITION');
      const idx = prim.getIndices();
      vertices += pos ? pos.getCount() : 0;
      triangles += idx ? idx.getCount() / 3 : (pos ? pos.getCount() / 3 : 0);
      const bad = pos && Array.from(pos.getArray()).some((x) => !Number.isFinite(x));
      if (bad) check(false, `${node.getName()}: decoded positions are finite`);
      if (idx) {
        const arr = idx.getArray();
        let max = 0;
        for (let i = 0; i < arr.length; i++) if (arr[i] > max) max = arr[i];
        if (max >= pos.getCount()) check(false, `${node.getName()}: indices in range (${max} >= ${pos.getCount()})`);
      }
    }
  }
  check(triangles === out.triangles, `decoded triangles ${triangles} = reported ${out.triangles}`);
  check(vertices === out.vertices, `decoded vertices ${vertices} = reported ${out.vertices}`);
  check(names.includes('skin'), 'a node named skin');
  const lips = report.summary.lips;
  if (lips) check(names.includes('lips'), 'a node named lips');
  const fur = report.summary.fur;
  if (fur) {
    const shells = names.filter((n) => /^fur\.shell\.\d\d$/.test(n)).length;
    check(shells === fur.layers, `${fur.layers} fur.shell.NN nodes (found ${shells})`);
  }
  // The built-in creature has eyes and a mouth: its file must carry the eyeballs and the closed mouth.
  const source = String((report.summary.anatomy || {}).source || '');
  if (source.startsWith('built-in')) {
    for (const n of ['eye.L', 'eye.R', 'mouth.interior', 'teeth', 'tongue']) check(names.includes(n), `a node named ${n}`);
  }
  const unknown = names.filter((n) => !/^(skin|lips|eye\.[LR]|mouth\.interior|teeth|tongue|fur\.shell\.\d\d|fur\.fins|(bone|muscle|organ|marker)\..+)$/.test(n));
  check(unknown.length === 0, `every node name follows the convention (${unknown.join(', ')})`);
  // The file's skin is the one after the fit stage (the remeshed fit has triangles of its own;
  // without a fit it is the skin stage's).
  const skinTris = report.summary.skin && report.summary.skin.triangles;
  if (skinTris !== undefined) {
    const towel = report.summary.warm_towel;
    if (towel) check(Number.isInteger(towel.fitted_triangles), 'the report gives the skin triangles after the fit');
    const expected = towel ? towel.fitted_triangles : skinTris;
    const skinMesh = doc.getRoot().listNodes().find((n) => n.getName() === 'skin').getMesh();
    const t = skinMesh.listPrimitives().reduce((s, p) => s + p.getIndices().getCount() / 3, 0);
    check(t === expected, `skin triangles ${t} = reported after the fit ${expected} (skin stage ${skinTris})`);
  }
  // Morph targets: the same names (AU<n>, as the report lists them) on every mesh, one
  // delta per vertex; glTF Transform's Draco decode keeps the order the targets index
  // (every shell vertex lies within the fur length of the skin vertex it grows on); the
  // expression animations drive every mesh with targets, rest -> expression -> rest in 1 s.
  const morph = report.summary.morph;
  const meshNodes = doc.getRoot().listNodes().filter((n) => n.getMesh());
  if (morph) {
    const names = String(morph.names).split(',');
    check(names.length === morph.targets && names.every((n) => /^AU\d+$/.test(n)), `report lists ${morph.targets} target names AU<n>`);
    let carrying = 0;
    for (const node of meshNodes) {
      const mesh = node.getMesh();
      const tn = (mesh.getExtras() || {}).targetNames || [];
      const prim = mesh.listPrimitives()[0];
      const targets = prim.listTargets();
      carrying += targets.length > 0;
      const n = prim.getAttribute('POSITION').getCount();
      const ok = targets.length === names.length && JSON.stringify(tn) === JSON.stringify(names) &&
        targets.every((t) => t.getAttribute('POSITION') && t.getAttribute('POSITION').getCount() === n) &&
        mesh.getWeights().length === names.length;
      if (!ok) check(false, `${node.getName()}: ${names.length} targets named ${names.join(',')} with one delta per vertex`);
    }
    check(carrying === meshNodes.length, `every mesh carries the targets (${carrying} of ${meshNodes.length})`);
    const skinNode = meshNodes.find((n) => n.getName() === 'skin');
    const skinPos = skinNode.getMesh().listPrimitives()[0].getAttribute('POSITION');
    // (Fur length varies by region up to about twice the nominal; a reordered decode puts
    // shell vertices centimetres to decimetres from their skin vertex.)
    let worst = 0, sum = 0, count = 0;
    for (const node of meshNodes.filter((n) => /^fur\.shell\.\d\d$/.test(n.getName()))) {
      const p = node.getMesh().listPrimitives()[0].getAttribute('POSITION');
      if (p.getCount() !== skinPos.getCount()) { worst = Infinity; break; }
      const a = [0, 0, 0], b = [0, 0, 0];
      for (let i = 0; i < p.getCount(); i++) {
        p.getElement(i, a);
        skinPos.getElement(i, b);
        const d = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        worst = Math.max(worst, d);
        sum += d;
        count++;
      }
    }
    const furLength = (report.summary.fur || {}).length_m || 0.012;
    const mean = count ? sum / count : 0;
    check(worst <= 2.5 * furLength && mean <= furLength, `decoded shells line up with the decoded skin (mean ${(mean * 1000).toFixed(2)} mm, max ${(worst * 1000).toFixed(2)} mm, fur ${(furLength * 1000).toFixed(1)} mm)`);
    const anims = doc.getRoot().listAnimations();
    check(anims.length === morph.animations, `${morph.animations} expression animations (found ${anims.length}: ${anims.map((a) => a.getName()).join(', ')})`);
    for (const an of anims) {
      const channels = an.listChannels();
      const driven = new Set(channels.map((c) => c.getTargetNode()));
      let ok = driven.size === meshNodes.length && channels.every((c) => c.getTargetPath() === 'weights');
      let peak = 0;
      for (const c of channels) {
        const t = Array.from(c.getSampler().getInput().getArray());
        const w = Array.from(c.getSampler().getOutput().getArray());
        const k = names.length;
        ok = ok && t.length === 3 && t[0] === 0 && Math.abs(t[2] - 1) < 1e-6 && w.length === 3 * k &&
          w.slice(0, k).every((x) => x === 0) && w.slice(2 * k).every((x) => x === 0);
        peak = Math.max(peak, ...w.slice(k, 2 * k));
      }
      check(ok && peak > 0, `animation ${an.getName()}: weights on every mesh, 0 -> expression (max ${peak}) -> 0 over 1 s`);
    }
  } else {
    const any = meshNodes.some((n) => n.getMesh().listPrimitives()[0].listTargets().length > 0);
    check(!any && doc.getRoot().listAnimations().length === 0, 'no morph targets or animations (none reported)');
  }
  // pelt's own decode check (tools/check_gltf.mjs, shared with the glTF tests) agrees.
  const shared = path.join(tools, 'check_gltf.mjs');
  if (fs.existsSync(shared)) {
    const r = spawnSync(process.execPath, [shared, glb, '--expect-triangles', String(out.triangles),
      '--expect-vertices', String(out.vertices), '--expect-meshes', String(out.meshes)], { encoding: 'utf8' });
    check(r.status === 0, `tools/check_gltf.mjs agrees: ${(r.stdout + r.stderr).trim()}`);
  }
  // The skin's atlas, measured on the decoded file: coverage and texel density spread as issue 15 asks.
  const atlas = report.summary.atlas;
  if (atlas) {
    const r = spawnSync(process.execPath, [path.join(tools, 'check_uv_atlas.mjs'), glb, '--size', '512', '--padding', '4',
      '--min-coverage', '0.65', '--max-spread', '2'], { encoding: 'utf8' });
    check(r.status === 0, `skin UV atlas: ${(r.stdout + r.stderr).trim().split('\n').join('; ')}`);
  }
  const wrinkles = report.summary.wrinkles;
  if (wrinkles && wrinkles.furrows_dropped !== undefined)
    check(wrinkles.furrows_dropped === 0, `no furrow dropped (${wrinkles.furrows} drawn, ${wrinkles.furrows_dropped} dropped)`);
  for (const p of report.previews || []) {
    const file = path.resolve(path.dirname(reportPath), p);
    const ok = fs.existsSync(file) && fs.readFileSync(file).subarray(1, 4).toString() === 'PNG';
    check(ok, `preview ${p} is a PNG`);
  }
  console.log(failures.length ? `check_creature: ${failures.length} failed` : 'check_creature: all passed');
  return failures.length ? 1 : 0;
}

main().then((c) => process.exit(c), (e) => { console.error(`check_creature: ${e.stack || e}`); process.exit(1); });
