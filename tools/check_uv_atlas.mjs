#!/usr/bin/env node
// Decode a .glb (Draco included) with glTF Transform + draco3dgltf and measure
// the texture layout of one mesh (default: the node named "skin"):
//   * every TEXCOORD_0 is finite and inside [0, 1]^2;
//   * coverage: the fraction of texels of an N x N grid whose centre lies in
//     some triangle's UV image;
//   * overlaps: texel centres inside two or more triangles' UV images (counted
//     strictly inside, so triangles sharing an edge do not count);
//   * texel density per triangle, sqrt(UV area / surface area), and the ratio
//     of its 95th to its 5th percentile over the triangles (density spread;
//     its square is the area spread);
//   * padding: charts are the UV-connected triangle groups; a texel of one
//     chart closer than P texels (Chebyshev) to a texel of another is a
//     padding violation.
//   node tools/check_uv_atlas.mjs FILE.glb [--mesh skin] [--size 1024] [--padding P]
//        [--min-coverage 0.65] [--max-spread R] [--max-area-spread R] [--json]
// Exits 1 when a limit given is not met, when a UV is out of range or not
// finite, or when texels overlap.
import { NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';

const args = process.argv.slice(2);
if (!args.length || args[0].startsWith('--')) {
  console.error('usage: check_uv_atlas.mjs FILE.glb [--mesh NAME] [--size N] [--padding P] [--min-coverage F] ' +
                '[--max-spread R] [--json]');
  process.exit(2);
}
const file = args[0];
const opt = { mesh: 'skin', size: 1024, padding: 0, minCoverage: undefined, maxSpread: undefined, maxAreaSpread: undefined, json: false };
for (let i = 1; i < args.length; i++) {
  const k = args[i];
  const v = () => {
    if (args[i + 1] === undefined) { console.error(`missing value for ${k}`); process.exit(2); }
    return args[++i];
  };
  switch (k) {
    case '--mesh': opt.mesh = v(); break;
    case '--size': opt.size = Number(v()); break;
    case '--padding': opt.padding = Number(v()); break;
    case '--min-coverage': opt.minCoverage = Number(v()); break;
    case '--max-spread': opt.maxSpread = Number(v()); break;
    case '--max-area-spread': opt.maxAreaSpread = Number(v()); break;
    case '--json': opt.json = true; break;
    default: console.error(`unknown option ${k}`); process.exit(2);
  }
}
if (!(opt.size >= 16 && opt.size <= 8192)) { console.error('--size must be in [16, 8192]'); process.exit(2); }

const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
  'draco3d.decoder': await draco3d.createDecoderModule(),
});
const doc = await io.read(file);
const node = doc.getRoot().listNodes().find((n) => n.getName() === opt.mesh && n.getMesh());
if (!node) { console.error(`${file}: no node named ${opt.mesh} with a mesh`); process.exit(1); }
const prim = node.getMesh().listPrimitives()[0];
const posA = prim.getAttribute('POSITION'), uvA = prim.getAttribute('TEXCOORD_0'), idxA = prim.getIndices();
if (!uvA) { console.error(`${file}: ${opt.mesh} has no TEXCOORD_0`); process.exit(1); }
const P = posA.getArray(), T = uvA.getArray(), I = idxA.getArray();
const nv = posA.getCount(), nt = I.length / 3;
const problems = [];

let badUV = 0;
for (let i = 0; i < nv; i++) {
  const u = T[2 * i], v = T[2 * i + 1];
  if (!(Number.isFinite(u) && Number.isFinite(v) && u >= 0 && u <= 1 && v >= 0 && v <= 1)) badUV++;
}
if (badUV) problems.push(`${badUV} UVs are not finite or outside [0, 1]`);

// Charts: union of triangles sharing a vertex index (the exporter splits seams).
const parent = new Int32Array(nv).map((_, i) => i);
const find = (a) => { while (parent[a] !== a) a = parent[a] = parent[parent[a]]; return a; };
for (let t = 0; t < nt; t++) {
  const a = find(I[3 * t]), b = find(I[3 * t + 1]), c = find(I[3 * t + 2]);
  parent[b] = a; parent[find(c)] = a;
}
const chartOf = new Int32Array(nt);
const chartIds = new Map();
for (let t = 0; t < nt; t++) {
  const r = find(I[3 * t]);
  if (!chartIds.has(r)) chartIds.set(r, chartIds.size);
  chartOf[t] = chartIds.get(r);
}

// Rasterize texel centres; owner = chart + 1, -1 when two triangles cover it.
const N = opt.size;
const owner = new Int32Array(N * N);
const hits = new Uint8Array(N * N);
const density = [];
for (let t = 0; t < nt; t++) {
  const ia = I[3 * t], ib = I[3 * t + 1], ic = I[3 * t + 2];
  const ax = T[2 * ia] * N, ay = T[2 * ia + 1] * N, bx = T[2 * ib] * N, by = T[2 * ib + 1] * N;
  const cx = T[2 * ic] * N, cy = T[2 * ic + 1] * N;
  const area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  const e1 = [P[3 * ib] - P[3 * ia], P[3 * ib + 1] - P[3 * ia + 1], P[3 * ib + 2] - P[3 * ia + 2]];
  const e2 = [P[3 * ic] - P[3 * ia], P[3 * ic + 1] - P[3 * ia + 1], P[3 * ic + 2] - P[3 * ia + 2]];
  const cr = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
  const a3 = Math.hypot(cr[0], cr[1], cr[2]);
  if (a3 > 0) density.push(Math.sqrt(Math.abs(area2) / (N * N) / a3));
  if (!(Math.abs(area2) > 1e-12)) continue;
  const x0 = Math.max(0, Math.ceil(Math.min(ax, bx, cx) - 0.5)), x1 = Math.min(N - 1, Math.floor(Math.max(ax, bx, cx) - 0.5));
  const y0 = Math.max(0, Math.ceil(Math.min(ay, by, cy) - 0.5)), y1 = Math.min(N - 1, Math.floor(Math.max(ay, by, cy) - 0.5));
  const s = Math.sign(area2);
  for (let y = y0; y <= y1; y++)
    for (let x = x0; x <= x1; x++) {
      const px = x + 0.5, py = y + 0.5;
      const w0 = s * ((bx - px) * (cy - py) - (by - py) * (cx - px));
      const w1 = s * ((cx - px) * (ay - py) - (cy - py) * (ax - px));
      const w2 = s * ((ax - px) * (by - py) - (ay - py) * (bx - px));
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      const k = y * N + x;
      const strict = w0 > 1e-9 * Math.abs(area2) && w1 > 1e-9 * Math.abs(area2) && w2 > 1e-9 * Math.abs(area2);
      if (hits[k] && strict && owner[k] !== 0) owner[k] = -1;
      else if (!hits[k]) owner[k] = chartOf[t] + 1;
      hits[k] = 1;
    }
}
let covered = 0, overlapped = 0;
for (let k = 0; k < N * N; k++) {
  if (hits[k]) covered++;
  if (owner[k] === -1) overlapped++;
}
if (overlapped) problems.push(`${overlapped} texels are covered by two triangles (overlapping UVs)`);

density.sort((a, b) => a - b);
const pct = (q) => density[Math.min(density.length - 1, Math.max(0, Math.round(q * (density.length - 1))))];
const spread = pct(0.95) / pct(0.05);

// Padding: distance (Chebyshev, texels) between texels of different charts.
let minGap = Infinity;
{
  const R = Math.max(1, opt.padding || 4);
  for (let y = 0; y < N; y++)
    for (let x = 0; x < N; x++) {
      const a = owner[y * N + x];
      if (a <= 0) continue;
      for (let dy = -R; dy <= R; dy++) {
        const yy = y + dy;
        if (yy < 0 || yy >= N) continue;
        for (let dx = -R; dx <= R; dx++) {
          const xx = x + dx;
          if (xx < 0 || xx >= N) continue;
          const b = owner[yy * N + xx];
          if (b > 0 && b !== a) minGap = Math.min(minGap, Math.max(Math.abs(dx), Math.abs(dy)) - 1);
        }
      }
    }
}
let umin = Infinity, umax = -Infinity, vmin = Infinity, vmax = -Infinity;
for (let i = 0; i < nv; i++) {
  umin = Math.min(umin, T[2 * i]); umax = Math.max(umax, T[2 * i]);
  vmin = Math.min(vmin, T[2 * i + 1]); vmax = Math.max(vmax, T[2 * i + 1]);
}
const result = {
  file, mesh: opt.mesh, vertices: nv, triangles: nt, charts: chartIds.size, size: N,
  coverage: covered / (N * N), overlapped_texels: overlapped, bad_uvs: badUV,
  density_p05: pct(0.05), density_p95: pct(0.95), density_spread: spread, area_spread: spread * spread,
  min_chart_gap_texels: Number.isFinite(minGap) ? minGap : null,
  u_range: [umin, umax], v_range: [vmin, vmax],
};
if (opt.minCoverage !== undefined && !(result.coverage >= opt.minCoverage))
  problems.push(`coverage ${result.coverage.toFixed(4)} < ${opt.minCoverage}`);
if (opt.maxSpread !== undefined && !(spread <= opt.maxSpread))
  problems.push(`density spread ${spread.toFixed(3)} > ${opt.maxSpread}`);
if (opt.maxAreaSpread !== undefined && !(spread * spread <= opt.maxAreaSpread))
  problems.push(`area spread ${(spread * spread).toFixed(3)} > ${opt.maxAreaSpread}`);
if (opt.padding > 0 && Number.isFinite(minGap) && minGap < opt.padding)
  problems.push(`charts ${minGap} texels apart, padding ${opt.padding} asked`);
result.problems = problems;
if (opt.json) console.log(JSON.stringify(result));
else {
  console.log(`${file} ${opt.mesh}: ${nv} vertices, ${nt} triangles, ${result.charts} charts; coverage ` +
              `${(100 * result.coverage).toFixed(1)}% of ${N}x${N}; density spread p95/p5 ${spread.toFixed(2)}x (area ${(spread * spread).toFixed(2)}x); ` +
              `overlapping texels ${overlapped}; closest charts ${result.min_chart_gap_texels ?? '-'} texels apart; ` +
              `u ${umin.toFixed(3)}..${umax.toFixed(3)}, v ${vmin.toFixed(3)}..${vmax.toFixed(3)}`);
  for (const p of problems) console.log(`  FAIL ${p}`);
}
process.exit(problems.length ? 1 : 0);
