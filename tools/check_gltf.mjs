#!/usr/bin/env node
// Decode a glTF/GLB (Draco included) with glTF Transform + Google's draco3dgltf
// decoder and compare what it finds with what pelt says it wrote.
//   node tools/check_gltf.mjs FILE [--expect-triangles N] [--expect-vertices N]
//        [--expect-meshes N] [--expect-min x,y,z --expect-max x,y,z]
//        [--tolerance T] [--expect-json FILE.json]
// The JSON form holds the same keys: {"triangles", "vertices", "meshes",
// "min", "max", "tolerance"}. Bounds are over all primitives, in mesh space.
// Its optional "morph": {"mesh", "names", "positions", "probes": [[target,
// vertex, dx, dy, dz], ...]} checks a mesh's morph targets: the names in
// extras.targetNames, one POSITION delta per decoded vertex, the decoded
// vertex order equal to the source order (positions within the tolerance),
// and the probed deltas.
import fs from 'node:fs';
import { NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';

const args = process.argv.slice(2);
if (!args.length || args[0].startsWith('--')) {
  console.error('usage: check_gltf.mjs FILE [--expect-triangles N] [--expect-vertices N] [--expect-meshes N] ' +
                '[--expect-min x,y,z] [--expect-max x,y,z] [--tolerance T] [--expect-json FILE]');
  process.exit(2);
}
const file = args[0];
const expect = {};
for (let i = 1; i < args.length; i += 2) {
  const key = args[i], value = args[i + 1];
  if (value === undefined) { console.error(`missing value for ${key}`); process.exit(2); }
  switch (key) {
    case '--expect-triangles': expect.triangles = Number(value); break;
    case '--expect-vertices': expect.vertices = Number(value); break;
    case '--expect-meshes': expect.meshes = Number(value); break;
    case '--expect-min': expect.min = value.split(',').map(Number); break;
    case '--expect-max': expect.max = value.split(',').map(Number); break;
    case '--tolerance': expect.tolerance = Number(value); break;
    case '--expect-json': Object.assign(expect, JSON.parse(fs.readFileSync(value, 'utf8'))); break;
    default: console.error(`unknown option ${key}`); process.exit(2);
  }
}

const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
  'draco3d.decoder': await draco3d.createDecoderModule(),
});
const doc = await io.read(file);
let triangles = 0, vertices = 0, primitives = 0;
const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
const problems = [];
for (const mesh of doc.getRoot().listMeshes()) {
  for (const prim of mesh.listPrimitives()) {
    primitives++;
    if (prim.getMode() !== 4) problems.push(`${mesh.getName()}: mode ${prim.getMode()}`);
    const pos = prim.getAttribute('POSITION');
    const n = pos.getCount();
    vertices += n;
    const p = pos.getArray();
    for (let i = 0; i < n; i++)
      for (let k = 0; k < 3; k++) {
        const v = p[3 * i + k];
        if (!Number.isFinite(v)) problems.push(`${mesh.getName()}: vertex ${i} is not finite`);
        min[k] = Math.min(min[k], v);
        max[k] = Math.max(max[k], v);
      }
    for (const sem of prim.listSemantics())
      if (prim.getAttribute(sem).getCount() !== n)
        problems.push(`${mesh.getName()}: ${sem} has ${prim.getAttribute(sem).getCount()} elements, POSITION ${n}`);
    const idx = prim.getIndices();
    const ic = idx ? idx.getCount() : n;
    if (ic % 3) problems.push(`${mesh.getName()}: ${ic} indices`);
    if (idx) {
      const a = idx.getArray();
      for (let i = 0; i < ic; i++) if (a[i] >= n) { problems.push(`${mesh.getName()}: index ${a[i]} >= ${n}`); break; }
    }
    triangles += Math.floor(ic / 3);
  }
}
const tol = expect.tolerance ?? 0;
if (expect.morph) {
  const want = expect.morph;
  const mesh = doc.getRoot().listMeshes().find((m) => m.getName() === want.mesh);
  if (!mesh) problems.push(`morph: no mesh ${want.mesh}`);
  else {
    const names = (mesh.getExtras() || {}).targetNames;
    if (JSON.stringify(names) !== JSON.stringify(want.names)) problems.push(`morph: targetNames ${JSON.stringify(names)}, expected ${JSON.stringify(want.names)}`);
    const prim = mesh.listPrimitives()[0];
    const targets = prim.listTargets();
    if (targets.length !== want.names.length) problems.push(`morph: ${targets.length} targets, expected ${want.names.length}`);
    const p = prim.getAttribute('POSITION').getArray();
    const n = p.length / 3;
    if (n * 3 !== want.positions.length) problems.push(`morph: ${n} decoded vertices, the source has ${want.positions.length / 3}`);
    let misplaced = 0;
    for (let i = 0; i < Math.min(p.length, want.positions.length); i++) if (!(Math.abs(p[i] - want.positions[i]) <= tol + 1e-6)) misplaced++;
    if (misplaced) problems.push(`morph: ${misplaced} decoded coordinates are not at their source vertex (the order changed)`);
    for (const t of targets) {
      const d = t.getAttribute('POSITION');
      if (!d || d.getCount() !== n) problems.push(`morph: a target has ${d ? d.getCount() : 0} POSITION deltas for ${n} vertices`);
    }
    for (const [k, i, dx, dy, dz] of want.probes) {
      const d = targets[k] && targets[k].getAttribute('POSITION');
      const got = d ? d.getElement(i, []) : [NaN, NaN, NaN];
      if (got[0] !== Math.fround(dx) || got[1] !== Math.fround(dy) || got[2] !== Math.fround(dz))
        problems.push(`morph: target ${k} vertex ${i} delta ${got}, expected ${[dx, dy, dz]}`);
    }
  }
}
const check = (what, got, want) => {
  if (want !== undefined && got !== want) problems.push(`${what}: decoded ${got}, expected ${want}`);
};
check('triangles', triangles, expect.triangles);
check('vertices', vertices, expect.vertices);
check('meshes (primitives)', primitives, expect.meshes);
for (const [name, got, want] of [['min', min, expect.min], ['max', max, expect.max]])
  if (want)
    for (let k = 0; k < 3; k++)
      if (!(Math.abs(got[k] - Math.fround(want[k])) <= tol))
        problems.push(`${name}[${k}]: decoded ${got[k]}, expected ${want[k]} +- ${tol}`);
console.log(`${file}: ${primitives} primitives, ${vertices} vertices, ${triangles} triangles, ` +
            `bounds [${min.join(', ')}] .. [${max.join(', ')}]`);
for (const p of problems) console.log(`  FAIL ${p}`);
process.exit(problems.length ? 1 : 0);
