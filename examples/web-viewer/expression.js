// The viewer's expression panel: sliders for every action unit the file
// supports (the wrinkle runtime's bindings and the skin's morph targets named
// AU<n>), an age slider and buttons for the named expressions. Each frame it
// sets the action units on pelt's wrinkle runtime (WebAssembly, wrinkles.js),
// calls its update and uploads only the rectangles the update rewrote into the
// skin's color texture (gl.texSubImage2D with UNPACK_ROW_LENGTH / SKIP_*
// straight from WebAssembly memory); morph-target weights follow the same
// sliders. The panel shows the update's time and the texels uploaded.
import * as THREE from 'three';
import { createWrinkles, runtimeAge, boundActionUnits, checkDescription } from './wrinkles.js';

const facsNames = {
  1: 'Inner Brow Raiser', 2: 'Outer Brow Raiser', 4: 'Brow Lowerer', 5: 'Upper Lid Raiser', 6: 'Cheek Raiser',
  7: 'Lid Tightener', 9: 'Nose Wrinkler', 10: 'Upper Lip Raiser', 11: 'Nasolabial Deepener', 12: 'Lip Corner Puller',
  13: 'Cheek Puffer', 14: 'Dimpler', 15: 'Lip Corner Depressor', 16: 'Lower Lip Depressor', 17: 'Chin Raiser',
  18: 'Lip Puckerer', 20: 'Lip Stretcher', 22: 'Lip Funneler', 23: 'Lip Tightener', 24: 'Lip Pressor',
  25: 'Lips Part', 26: 'Jaw Drop', 27: 'Mouth Stretch', 28: 'Lip Suck', 43: 'Eyes Closed', 45: 'Blink', 46: 'Wink',
};

// The PNG bytes of a texture embedded in the file (the wrinkle set-up's base colour and stamps).
async function texturePng(parser, index) {
  const json = (parser && parser.json) || {};
  const t = (json.textures || [])[index];
  if (!t || !Number.isInteger(t.source)) throw new Error(`the file has no texture ${index}`);
  const img = (json.images || [])[t.source];
  if (!img || !Number.isInteger(img.bufferView)) throw new Error(`texture ${index}'s image is not embedded in the file`);
  return new Uint8Array(await parser.getDependency('bufferView', img.bufferView));
}

let runtimeFactory = null;  // the WebAssembly module's factory (null: not built), loaded once

async function loadRuntimeFactory() {
  if (runtimeFactory === null) {
    runtimeFactory = import('./pelt_runtime.js').then((m) => m.default || null, () => null);
  }
  return runtimeFactory;
}

export function createExpressionPanel({ renderer, requestRender }) {
  const fieldset = document.getElementById('expression-controls');
  const slidersEl = document.getElementById('au-sliders');
  const buttonsEl = document.getElementById('expression-buttons');
  const ageEl = document.getElementById('age');
  const ageOut = document.getElementById('age-out');
  const noteEl = document.getElementById('expression-note');
  const statsEl = document.getElementById('expression-stats');

  const api = {
    available: false,   // the wrinkle runtime runs for this file
    morphTargets: 0,    // meshes with AU morph targets
    actionUnits: [],
    expressions: {},
    values: {},         // AU number -> intensity
    ageYears: 0,
    note: '',
    stats: null,
  };
  function freshStats() {
    return { ms: 0, texels: 0, rects: 0, frames: 0, uploadedTexels: 0, fullUploads: 0, size: 0, lastChange: null,
      changedFrames: 0, changedMs: 0 };
  }
  api.stats = freshStats();
  let wrinkles = null;
  let description = null;
  let pngs = null;         // {base, stamps}: the set-up's textures as PNG bytes
  let texture = null;      // THREE.DataTexture on the skin
  let skinMaterials = [];
  let morphMeshes = [];
  let looping = false;
  let quietFrames = 0;
  let lastTime = 0;
  let generation = 0;      // bumps on every attach, so a stale async set-up gives up

  function setNote(text) {
    api.note = text;
    noteEl.textContent = text;
  }

  function showStats() {
    const s = api.stats;
    if (!api.available) {
      statsEl.textContent = '';
      return;
    }
    const full = s.size * s.size;
    const pct = (t) => (full ? ((100 * t) / full).toFixed(1) : '0');
    const c = s.lastChange;
    statsEl.textContent = `frame: update ${s.ms.toFixed(3)} ms, uploaded ${s.texels.toLocaleString('en-US')} texels\n` +
      (c ? `last redraw: ${c.ms.toFixed(3)} ms, ${c.texels.toLocaleString('en-US')} texels in ${c.rects} rect${c.rects === 1 ? '' : 's'}` +
        ` (${pct(c.texels)}% of ${s.size}²)\n` : '') +
      (s.changedFrames ? `mean of ${s.changedFrames} redraws: ${(s.changedMs / s.changedFrames).toFixed(3)} ms` : '');
  }

  // The sub-rectangles of the runtime's map into the texture, nothing else.
  function upload(rects) {
    const gl = renderer.getContext();
    const props = renderer.properties.get(texture);
    if (!props.__webglTexture) renderer.initTexture(texture);
    const tex = renderer.properties.get(texture).__webglTexture;
    if (!tex) return 0;
    const color = wrinkles.color();
    const size = wrinkles.size;
    renderer.state.activeTexture(gl.TEXTURE0);
    renderer.state.bindTexture(gl.TEXTURE_2D, tex);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.pixelStorei(gl.UNPACK_ROW_LENGTH, size);
    let texels = 0;
    for (let i = 0; i + 3 < rects.length; i += 4) {
      const x0 = rects[i], y0 = rects[i + 1], w = rects[i + 2] - x0, h = rects[i + 3] - y0;
      gl.pixelStorei(gl.UNPACK_SKIP_PIXELS, x0);
      gl.pixelStorei(gl.UNPACK_SKIP_ROWS, y0);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, x0, y0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, color);
      texels += w * h;
    }
    gl.pixelStorei(gl.UNPACK_ROW_LENGTH, 0);
    gl.pixelStorei(gl.UNPACK_SKIP_PIXELS, 0);
    gl.pixelStorei(gl.UNPACK_SKIP_ROWS, 0);
    return texels;
  }

  function applyMorphs() {
    for (const m of morphMeshes) {
      const dict = m.morphTargetDictionary;
      for (const [name, index] of Object.entries(dict)) {
        const au = /^AU(\d+)$/.exec(name);
        if (au) m.morphTargetInfluences[index] = api.values[Number(au[1])] || 0;
      }
    }
  }

  /// One frame: action units and age to the runtime, update(dt), upload the dirty rectangles.
  function step(dt) {
    applyMorphs();
    if (!wrinkles) {
      requestRender();
      return { ms: 0, texels: 0, rects: 0 };
    }
    for (const au of wrinkles.actionUnits) wrinkles.setActionUnit(au, api.values[au] || 0);
    wrinkles.setAge(runtimeAge(description, api.ageYears > 0 ? api.ageYears : -1));
    const r = wrinkles.update(dt);
    const texels = r.texels ? upload(r.rects) : 0;
    const s = api.stats;
    s.ms = r.ms;
    s.texels = texels;
    s.rects = r.rects.length / 4;
    s.frames++;
    s.uploadedTexels += texels;
    if (texels) {
      s.lastChange = { ms: r.ms, texels, rects: r.rects.length / 4 };
      s.changedFrames++;
      s.changedMs += r.ms;
    }
    showStats();
    requestRender();
    return { ms: r.ms, texels, rects: r.rects.length / 4 };
  }

  function loop(now) {
    if (!looping) return;
    const dt = lastTime ? Math.min(0.1, Math.max(0, (now - lastTime) / 1000)) : 1 / 60;
    lastTime = now;
    const r = step(dt);
    quietFrames = r.texels ? 0 : quietFrames + 1;
    if (quietFrames > 30) {
      looping = false;
      return;
    }
    requestAnimationFrame(loop);
  }

  function wake() {
    quietFrames = 0;
    if (looping || api.paused) return;
    looping = true;
    lastTime = 0;
    requestAnimationFrame(loop);
  }

  function setActionUnit(au, v) {
    const x = Math.max(0, Math.min(1, Number(v) || 0));
    api.values[au] = x;
    const el = document.getElementById('au-' + au);
    if (el) {
      el.value = String(x);
      el.nextElementSibling.textContent = x.toFixed(2);
    }
    wake();
  }

  function setAge(years) {
    api.ageYears = Math.max(0, Math.min(100, Number(years) || 0));
    ageEl.value = String(api.ageYears);
    ageOut.textContent = api.ageYears > 0 ? `${api.ageYears} years` : 'not aged';
    wake();
  }

  function applyExpression(name) {
    const units = name === 'rest' ? {} : api.expressions[name];
    if (!units) throw new Error(`unknown expression ${name} (one of rest, ${Object.keys(api.expressions).join(', ')})`);
    for (const au of api.actionUnits) setActionUnit(au, 0);
    for (const [k, v] of Object.entries(units)) setActionUnit(Number(k.slice(2)), v);
    return name;
  }

  function buildControls() {
    slidersEl.textContent = '';
    buttonsEl.textContent = '';
    for (const au of api.actionUnits) {
      const label = document.createElement('label');
      label.title = facsNames[au] || '';
      label.innerHTML = `<span class="au">AU${au}</span> <input type="range" id="au-${au}" min="0" max="1" step="0.01" value="0"> <output>0.00</output>`;
      slidersEl.appendChild(label);
      label.querySelector('input').addEventListener('input', (e) => setActionUnit(au, e.target.value));
    }
    for (const name of ['rest', ...Object.keys(api.expressions)]) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = name;
      b.id = 'expression-' + name;
      b.addEventListener('click', () => applyExpression(name));
      buttonsEl.appendChild(b);
    }
  }

  ageEl.addEventListener('input', () => setAge(ageEl.value));

  function detach() {
    generation++;
    looping = false;
    if (wrinkles) wrinkles.dispose();
    wrinkles = null;
    description = null;
    pngs = null;
    if (texture) texture.dispose();
    texture = null;
    skinMaterials = [];
    morphMeshes = [];
    Object.assign(api, { available: false, morphTargets: 0, actionUnits: [], expressions: {}, values: {}, ageYears: 0 });
    api.stats = freshStats();
    fieldset.disabled = true;
    slidersEl.textContent = '';
    buttonsEl.textContent = '';
    setNote('no action units in this file');
    showStats();
  }

  // A fresh runtime from the file's description, its map uploaded whole once.
  async function startRuntime(gen) {
    const factory = await loadRuntimeFactory();
    if (gen !== generation) return false;
    if (!factory) {
      setNote('pelt_runtime.js is not built: the color map is the one baked into the file');
      return false;
    }
    const w = await createWrinkles(description, pngs, factory);
    if (gen !== generation) {
      w.dispose();
      return false;
    }
    if (wrinkles) wrinkles.dispose();
    wrinkles = w;
    const size = w.size;
    const data = new Uint8Array(size * size * 4);
    data.set(w.color());
    if (texture) texture.dispose();
    texture = new THREE.DataTexture(data, size, size, THREE.RGBAFormat, THREE.UnsignedByteType);
    texture.colorSpace = THREE.SRGBColorSpace;
    texture.flipY = false;
    texture.generateMipmaps = false;
    texture.minFilter = THREE.LinearFilter;
    texture.magFilter = THREE.LinearFilter;
    texture.wrapS = texture.wrapT = THREE.ClampToEdgeWrapping;
    texture.needsUpdate = true;
    renderer.initTexture(texture);
    for (const m of skinMaterials) {
      if (m.map && m.map !== texture) m.map.dispose();
      m.map = texture;
      m.color.setRGB(1, 1, 1);
      m.needsUpdate = true;
    }
    api.stats.size = size;
    api.stats.fullUploads++;
    return true;
  }

  /// model: the loaded scene; skins: mesh objects of the skin; extras: the scene's pelt extras;
  /// parser: the GLTFLoader's parser (for the set-up's embedded textures).
  async function attach(model, skins, peltExtras, parser) {
    detach();
    const gen = generation;
    const aus = new Set();
    model.traverse((o) => {
      if (o.isMesh && o.morphTargetDictionary && o.morphTargetInfluences) {
        const names = Object.keys(o.morphTargetDictionary).filter((n) => /^AU\d+$/.test(n));
        if (names.length) {
          morphMeshes.push(o);
          for (const n of names) aus.add(Number(n.slice(2)));
        }
      }
    });
    api.morphTargets = morphMeshes.length;
    const d = peltExtras && peltExtras.wrinkles;
    let problem = null;
    if (d) {
      try {
        description = checkDescription(d);
        for (const au of boundActionUnits(d)) aus.add(au);
        pngs = { base: await texturePng(parser, d.base_texture), stamps: await texturePng(parser, d.stamp_texture) };
        if (gen !== generation) return api;
        skinMaterials = [];
        for (const s of skins) for (const m of Array.isArray(s.material) ? s.material : [s.material]) if (m) skinMaterials.push(m);
        api.available = await startRuntime(gen);
        if (gen !== generation) return api;
      } catch (e) {
        problem = e.message;
        description = null;
        api.available = false;
      }
    }
    api.actionUnits = [...aus].sort((a, b) => a - b);
    api.expressions = (d && d.expressions && typeof d.expressions === 'object') ? d.expressions : {};
    for (const au of api.actionUnits) api.values[au] = 0;
    buildControls();
    fieldset.disabled = api.actionUnits.length === 0;
    if (problem) {
      console.warn('pelt viewer: ' + problem);
      setNote(`the file's wrinkle set-up is unusable (${problem}): baked color map shown`);
    } else if (api.available) {
      setNote(`pelt's wrinkle runtime (WebAssembly): ${description.furrows.length} furrows, ${wrinkles.size}² map` +
        (morphMeshes.length ? `; morph targets on ${morphMeshes.length} meshes` : ''));
    } else if (!api.note || api.note === 'no action units in this file') {
      setNote(api.actionUnits.length ? `morph targets on ${morphMeshes.length} meshes (no wrinkle runtime set-up)` : 'no action units in this file');
    }
    showStats();
    requestRender();
    return api;
  }

  // Tests: the skin texture as the GPU holds it, compared byte for byte with the runtime's map.
  function gpuDifferences() {
    if (!wrinkles || !texture) return -1;
    const gl = renderer.getContext();
    const tex = renderer.properties.get(texture).__webglTexture;
    const fb = gl.createFramebuffer();
    const prev = gl.getParameter(gl.FRAMEBUFFER_BINDING);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    const size = wrinkles.size;
    const px = new Uint8Array(size * size * 4);
    gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, px);
    gl.bindFramebuffer(gl.FRAMEBUFFER, prev);
    gl.deleteFramebuffer(fb);
    const c = wrinkles.color();
    let diff = 0;
    for (let i = 0; i < px.length; i++) diff += px[i] !== c[i];
    return diff;
  }

  Object.assign(api, {
    attach, detach, step, setActionUnit, setAge, applyExpression, gpuDifferences,
    paused: false,
    pause(on = true) {
      api.paused = !!on;
      if (api.paused) looping = false;
    },
    // A fresh runtime (at rest, not aged) with the same description: for repeatable sequences.
    async reset() {
      if (!description) return false;
      for (const au of api.actionUnits) api.values[au] = 0;
      api.ageYears = 0;
      api.stats = freshStats();
      return startRuntime(generation);
    },
    hash: () => (wrinkles ? wrinkles.hash() : null),
    runtime: () => wrinkles,
    size: () => (wrinkles ? wrinkles.size : 0),
  });
  return api;
}
