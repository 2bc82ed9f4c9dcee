// pelt's wrinkle runtime in the browser (and in node): pelt::wrinkle_runtime
// compiled to WebAssembly (runtime/runtime_api.cpp -> pelt_runtime.js, built
// by CMake with Debian's emscripten), set up from the .glb's scene extras
// {"pelt": {"wrinkles": {...}}} that pelt-creature writes
// (examples/common/wrinkle_description.hpp) and two of the file's PNG
// textures (the rest base colour and the furrows' packed stamps), which the
// WebAssembly module decodes itself.
//
//   const w = await createWrinkles(description, { base, stamps }, createPeltRuntime);  // PNG bytes (Uint8Array)
//   w.setActionUnit(12, 1); w.setAge(0.7);
//   const { rects, texels, ms } = w.update(1 / 60);   // rects: [x0, y0, x1, y1] each
//   w.color();                                        // Uint8Array view of the RGBA8 map (rows top first)
//   w.hash();                                         // FNV-1a 64 of the map, 16 hex digits
//   createWrinkles(d, pngs, factory, { normalMap: true }).normal()   // the runtime's tangent-space normal map too
//   w.dispose();

function fail(what) {
  throw new Error('pelt wrinkles: ' + what);
}

function finiteNumber(v, what) {
  if (typeof v !== 'number' || !Number.isFinite(v)) fail(`${what} must be a finite number (got ${JSON.stringify(v)})`);
  return v;
}

// A decimal seed string as two unsigned 32-bit halves.
function seedHalves(v, what) {
  if (typeof v === 'number' && Number.isSafeInteger(v) && v >= 0) v = String(v);
  if (typeof v !== 'string' || !/^[0-9]{1,20}$/.test(v)) fail(`${what} must be a decimal string (got ${JSON.stringify(v)})`);
  const big = BigInt(v);
  if (big >= (1n << 64n)) fail(`${what} does not fit in 64 bits`);
  return [Number(big & 0xffffffffn), Number(big >> 32n)];
}

/// Checks a description and returns it; throws with a clear message.
export function checkDescription(d) {
  if (!d || typeof d !== 'object') fail('no description');
  if (d.format !== 'pelt.wrinkles.2') fail(`unknown format ${JSON.stringify(d.format)} (pelt.wrinkles.2 expected)`);
  const size = finiteNumber(d.size, 'size');
  if (!Number.isInteger(size) || size < 16 || size > 4096) fail(`size ${size} must be an integer in [16, 4096]`);
  const tile = finiteNumber(d.tile, 'tile');
  if (!Number.isInteger(tile) || tile < 4 || tile > 256) fail(`tile ${tile} must be an integer in [4, 256]`);
  for (const k of ['base_texture', 'stamp_texture']) {
    if (!Number.isInteger(d[k]) || d[k] < 0) fail(`${k} must be a texture index (got ${JSON.stringify(d[k])})`);
  }
  const micro = d.micro || {};
  finiteNumber(micro.edge, 'micro.edge');
  finiteNumber(micro.scale, 'micro.scale');
  seedHalves(micro.seed, 'micro.seed');
  if (!Array.isArray(d.furrows) || d.furrows.length > 65536) fail('furrows must be an array of at most 65536');
  d.furrows.forEach((f, i) => {
    if (!f || typeof f !== 'object') fail(`furrow ${i} is not an object`);
    for (const k of ['depth', 'rest']) finiteNumber(f[k], `furrow ${i} ${k}`);
    if (!Array.isArray(f.pieces)) fail(`furrow ${i}: pieces must be an array`);
    f.pieces.forEach((p, k) => {
      if (!Array.isArray(p) || p.length !== 6 || !p.every((v) => Number.isInteger(v) && v >= 0 && v <= 0xffffffff)) {
        fail(`furrow ${i} piece ${k} must be [x0, y0, x1, y1, ax, ay] (unsigned integers)`);
      }
    });
  });
  if (!Array.isArray(d.bindings)) fail('bindings must be an array');
  d.bindings.forEach((b, i) => {
    if (!Array.isArray(b) || b.length !== 3 || !Number.isInteger(b[0]) || !Number.isInteger(b[1]) || b[1] < 0) {
      fail(`binding ${i} must be [au, furrow, weight]`);
    }
    finiteNumber(b[2], `binding ${i} weight`);
  });
  return d;
}

/// The action units a description binds, ascending.
export function boundActionUnits(d) {
  return [...new Set(d.bindings.map((b) => b[0]))].sort((a, b) => a - b);
}

/// Years to the runtime's age in [0, 1] (as wrinkle_desc::runtime_age, in float).
export function runtimeAge(d, years) {
  if (!(years >= 0)) return 0;
  const zero = Math.fround((d.age && d.age.zero_years) ?? 20);
  const full = Math.fround((d.age && d.age.full_years) ?? 90);
  const span = Math.max(Math.fround(1e-6), Math.fround(full - zero));
  return Math.min(1, Math.max(0, Math.fround(Math.fround(Math.fround(years) - zero) / span)));
}

// One WebAssembly instance per factory: runtimes share it (each is a handle).
const instances = new WeakMap();

export async function createWrinkles(description, pngs, createPeltRuntime, options = {}) {
  const d = checkDescription(description);
  if (!pngs || !(pngs.base instanceof Uint8Array) || !(pngs.stamps instanceof Uint8Array)) {
    fail('the base colour and stamp textures are missing');
  }
  if (!instances.has(createPeltRuntime)) instances.set(createPeltRuntime, createPeltRuntime());
  const M = await instances.get(createPeltRuntime);
  const error = (h) => M.UTF8ToString(M._prt_error(h));
  const [mlo, mhi] = seedHalves(d.micro.seed, 'micro.seed');
  const h = M._prt_new(d.size, d.tile, d.micro.edge, mlo, mhi, d.micro.scale);
  if (!h) fail('out of memory');
  try {
    [pngs.base, pngs.stamps].forEach((bytes, which) => {
      const p = M._prt_alloc(bytes.length);
      if (!p) fail('out of memory');
      M.HEAPU8.set(bytes, p);
      const r = M._prt_set_png(h, which, p, bytes.length);
      M._prt_release(p);
      if (r !== 0) fail(error(h));
    });
    d.furrows.forEach((f, i) => {
      if (M._prt_add_furrow(h, f.depth, f.rest) !== 0) fail(`furrow ${i}: ${error(h)}`);
      for (const [x0, y0, x1, y1, ax, ay] of f.pieces) {
        if (M._prt_add_piece(h, x0, y0, x1, y1, ax, ay) !== 0) fail(`furrow ${i}: ${error(h)}`);
      }
    });
    for (const [au, furrow, weight] of d.bindings) M._prt_add_binding(h, au, furrow, weight);
    if (options.normalMap && M._prt_set_normal_map(h, 1) !== 0) fail(error(h));
    if (M._prt_create(h) !== 0) fail(error(h));
  } catch (e) {
    M._prt_free(h);
    throw e;
  }
  const size = M._prt_size(h);
  const aus = boundActionUnits(d);
  const rects = () => {
    const n = M._prt_dirty_count(h);
    return Array.from(new Uint32Array(M.HEAPU8.buffer, M._prt_dirty_rects(h), 4 * n));
  };
  return {
    size,
    actionUnits: aus,
    expressions: d.expressions || {},
    description: d,
    setActionUnit(au, v) {
      if (M._prt_set_action_unit(h, au, v) !== 0) fail(error(h));
    },
    setAge(age01) {
      if (M._prt_set_age(h, age01) !== 0) fail(error(h));
    },
    // One frame: returns the rectangles it rewrote and how long it took.
    update(dt) {
      const t0 = performance.now();
      const r = M._prt_update(h, dt);
      const ms = performance.now() - t0;
      if (r !== 0) fail(error(h));
      return { ms, rects: rects(), texels: M._prt_dirty_texels(h) };
    },
    rects,
    // A view into WebAssembly memory: valid until the next call that may grow it.
    color() {
      return new Uint8Array(M.HEAPU8.buffer, M._prt_color(h), size * size * 4);
    },
    // The tangent-space normal map (RGBA8, glTF convention), with { normalMap: true } only; null otherwise.
    normal() {
      const p = M._prt_normal(h);
      return p ? new Uint8Array(M.HEAPU8.buffer, p, size * size * 4) : null;
    },
    hash() {
      const lo = M._prt_color_hash_lo(h) >>> 0, hi = M._prt_color_hash_hi(h) >>> 0;
      return hi.toString(16).padStart(8, '0') + lo.toString(16).padStart(8, '0');
    },
    dispose() {
      M._prt_free(h);
    },
  };
}
