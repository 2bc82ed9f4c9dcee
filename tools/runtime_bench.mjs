#!/usr/bin/env node
// CPU time of pelt's wrinkle runtime in WebAssembly, per frame, in node's V8
// (the engine Chromium runs it with): the benchmark sequence of
// benchmarks/web_runtime and tools/runtime_test.mjs --bench (the named
// expressions in turn, each eased in and out over 60 frames of 1/60 s), set up
// from a pelt-creature .glb through examples/web-viewer/wrinkles.js. The page's
// performance.now() gives wall time, which on a shared machine counts whatever
// else ran meanwhile; process.cpuUsage() counts the process's own CPU time, as
// the native benchmark's CPU column does. Two warm-up passes, then PASSES timed
// passes, each on a fresh runtime; prints the minimum and median of the passes
// (CPU and wall) and the colour map's hash after the last frame.
//
//   node tools/runtime_bench.mjs --glb out/creature.glb --runtime build/web-viewer/pelt_runtime.js [--frames 600] [--passes 7]
import fs from 'node:fs';
import { createWrinkles } from '../examples/web-viewer/wrinkles.js';

function args(argv) {
  const o = { glb: null, runtime: null, frames: 600, passes: 7 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--glb') o.glb = argv[++i];
    else if (a === '--runtime') o.runtime = argv[++i];
    else if (a === '--frames') o.frames = Number(argv[++i]);
    else if (a === '--passes') o.passes = Number(argv[++i]);
    else throw new Error(`unknown argument ${a}`);
  }
  if (!o.glb || !o.runtime || !(o.frames > 0) || !(o.passes > 0)) {
    throw new Error('usage: runtime_bench.mjs --glb FILE.glb --runtime pelt_runtime.js [--frames N] [--passes N]');
  }
  return o;
}

// The scene extras' wrinkle set-up and its two PNG textures from a .glb.
function readGlb(file) {
  const buf = fs.readFileSync(file);
  if (buf.length < 28 || buf.readUInt32LE(0) !== 0x46546c67) throw new Error(`${file} is not a .glb`);
  const jsonLength = buf.readUInt32LE(12);
  const json = JSON.parse(buf.subarray(20, 20 + jsonLength).toString('utf8'));
  const binStart = 20 + jsonLength + 8;
  const d = json.scenes?.[json.scene || 0]?.extras?.pelt?.wrinkles;
  if (!d) throw new Error(`${file} has no pelt.wrinkles extras`);
  const png = (texture) => {
    const view = json.bufferViews[json.images[json.textures[texture].source].bufferView];
    return new Uint8Array(buf.subarray(binStart + (view.byteOffset || 0), binStart + (view.byteOffset || 0) + view.byteLength));
  };
  return { d, pngs: { base: png(d.base_texture), stamps: png(d.stamp_texture) } };
}

const o = args(process.argv.slice(2));
const { d, pngs } = readGlb(o.glb);
// pelt_runtime.js is an ES module with a .js name: import it from its text.
const source = fs.readFileSync(o.runtime, 'utf8');
const { default: createPeltRuntime } = await import('data:text/javascript;base64,' + Buffer.from(source).toString('base64'));

const names = Object.keys(d.expressions || {});
if (names.length === 0) throw new Error('the set-up names no expressions');
const cpu = [], wall = [];
let hash = null, texels = 0;
for (let pass = 0; pass < o.passes + 2; pass++) {
  const w = await createWrinkles(d, pngs, createPeltRuntime);
  texels = 0;
  const c0 = process.cpuUsage(), t0 = performance.now();
  for (let k = 0; k < o.frames; k++) {
    const name = names[Math.floor(k / 60) % names.length];
    const weight = Math.fround(0.5 - 0.5 * Math.cos((2 * Math.PI * (k % 60)) / 60));
    const units = {};
    for (const au of w.actionUnits) units[au] = 0;
    for (const [u, v] of Object.entries(w.expressions[name])) units[Number(u.slice(2))] = Math.fround(v * weight);
    for (const au of w.actionUnits) w.setActionUnit(au, units[au] || 0);
    texels += w.update(1 / 60).texels;
  }
  const ms = (performance.now() - t0) / o.frames;
  const c = process.cpuUsage(c0);
  if (pass >= 2) {
    wall.push(ms);
    cpu.push((c.user + c.system) / 1000 / o.frames);
  }
  hash = w.hash();
  w.dispose();
}
const stats = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return { min: Number(s[0].toFixed(4)), median: Number(s[s.length >> 1].toFixed(4)) };
};
console.log(JSON.stringify({ frames: o.frames, passes: o.passes, cpuMs: stats(cpu), wallMs: stats(wall),
  texelsPerFrame: texels / o.frames, hash }));
