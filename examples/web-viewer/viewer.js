// pelt web viewer: loads a (Draco-compressed) glTF 2.0 binary with three.js,
// groups its nodes by pelt's naming convention and lets a person toggle them.
//
//   skin*                       the grown skin
//   lips*                       the lips grown along the mouth boundary
//   fur.shell.NN, fur.*         shell fur layers (NN from 00, innermost first) and fins
//   bone.* muscle.* organ.* marker.*   the anatomy (written by --include-anatomy)
//
// Fur sliders: the layer count shows the innermost N shells; the length slider
// moves every shell along its vertex normals to factor x its height above the
// skin. The height comes from the shell's extras ({"pelt_fur": {"layer", "height"}}),
// or, failing that, from the scene's extras ({"pelt": {"fur": {"length", "layers"}}}).
//
// Expressions (expression.js): sliders for the action units, an age slider and
// the named expressions drive pelt's wrinkle runtime in WebAssembly (set up
// from the scene extras {"pelt": {"wrinkles": ...}}) and the AU<n> morph targets.
//
// Tests read `window.peltViewer`: {ready, loading, error, triangles, vertices,
// meshes: [{name, group, triangles, vertices}], groups: {skin: n, ...}} and call
// its methods (load, setView, setVisible, setFurLayers, setFurLength, canvasStats);
// `window.peltViewer.expression` is the expression panel (expression.js).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { createExpressionPanel } from './expression.js';

const params = new URLSearchParams(window.location.search);
const background = new THREE.Color(params.get('background') || '#20242a');
const groupNames = ['skin', 'lips', 'fur', 'anatomy', 'other'];

const state = {
  ready: false,      // a model is loaded and a frame of it has been drawn
  loading: false,
  error: null,       // last error message, or null
  file: null,
  triangles: 0,      // triangles of every mesh in the file (after Draco decode)
  vertices: 0,
  meshes: [],
  groups: Object.fromEntries(groupNames.map((g) => [g, 0])),  // triangles per group
  furLayers: 0,
  furHeights: false,
  extras: {},
};
window.peltViewer = state;

// ---------------------------------------------------------------- renderer

const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: params.get('aa') !== '0', preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
renderer.setClearColor(background, 1);
renderer.outputColorSpace = THREE.SRGBColorSpace;

const scene = new THREE.Scene();
scene.background = background;
const camera = new THREE.PerspectiveCamera(35, 1, 0.001, 100);
camera.position.set(0, 0, 3);
scene.add(camera);
scene.add(new THREE.HemisphereLight(0xf2f0ff, 0x3a3026, 1.6));
const key = new THREE.DirectionalLight(0xffffff, 2.2);
key.position.set(0.6, 0.8, 1.0);
camera.add(key);  // the key light follows the camera so every view is lit
const rim = new THREE.DirectionalLight(0xc8d8ff, 0.8);
rim.position.set(-1.0, 0.4, -0.8);
camera.add(rim);

const expression = createExpressionPanel({ renderer, requestRender });
state.expression = expression;

const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
controls.addEventListener('change', requestRender);

let model = null;            // THREE.Object3D of the loaded scene
let parts = [];              // {object, name, group, layer}
let furShells = [];          // {object, layer, height, base: Float32Array, normal}
let framing = { center: new THREE.Vector3(), radius: 1, front: new THREE.Vector3(0, 0, 1), up: new THREE.Vector3(0, 1, 0) };
let renderPending = false;
let dirty = false;

function resize() {
  const w = canvas.clientWidth || window.innerWidth;
  const h = canvas.clientHeight || window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

function requestRender() {
  dirty = true;
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    if (!dirty) return;  // canvasStats() drew this state already
    dirty = false;
    renderer.render(scene, camera);
  });
}

// ---------------------------------------------------------------- status

const statusEl = document.getElementById('status');
const errorEl = document.getElementById('error');

function setStatus(text) {
  statusEl.textContent = text;
}

function fail(message) {
  state.error = message;
  state.loading = false;
  errorEl.hidden = false;
  errorEl.textContent = message;
  setStatus('failed');
  console.error('pelt viewer: ' + message);
}

window.addEventListener('error', (e) => fail(e.message || String(e)));
window.addEventListener('unhandledrejection', (e) => fail((e.reason && e.reason.message) || String(e.reason)));

// ---------------------------------------------------------------- loading

const draco = new DRACOLoader();
draco.setDecoderPath('./three/examples/jsm/libs/draco/');
const loader = new GLTFLoader();
loader.setDRACOLoader(draco);

function classify(name) {
  if (name.startsWith('skin')) return 'skin';
  if (name.startsWith('lips')) return 'lips';
  if (name.startsWith('fur')) return 'fur';
  if (/^(bone|muscle|organ|marker)\./.test(name)) return 'anatomy';
  return 'other';
}

// The name glTF gave the node (GLTFLoader keeps the original, unsanitized
// name in userData.name; three.js names drop the dots).
function originalName(object) {
  for (let o = object; o; o = o.parent) {
    if (o.userData && typeof o.userData.name === 'string') return o.userData.name;
    if (o === model) break;
  }
  return object.name || '';
}

function extrasOf(object, key) {
  for (let o = object; o; o = o.parent) {
    if (o.userData && o.userData[key] !== undefined) return o.userData[key];
    if (o === model) break;
  }
  return undefined;
}

function disposeModel() {
  expression.detach();
  if (!model) return;
  scene.remove(model);
  model.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) {
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
        for (const v of Object.values(m)) if (v && v.isTexture) v.dispose();
        m.dispose();
      }
    }
  });
  model = null;
  parts = [];
  furShells = [];
}

function resetCounts() {
  state.ready = false;
  state.error = null;
  state.triangles = 0;
  state.vertices = 0;
  state.meshes = [];
  state.groups = Object.fromEntries(groupNames.map((g) => [g, 0]));
  state.furLayers = 0;
  state.furHeights = false;
  state.extras = {};
  errorEl.hidden = true;
  errorEl.textContent = '';
}

function onLoaded(gltf, label) {
  disposeModel();
  model = gltf.scene || (gltf.scenes && gltf.scenes[0]);
  if (!model) {
    fail(label + ': the file has no scene');
    return;
  }
  state.extras = (gltf.scene && gltf.scene.userData) || {};
  const assetExtras = (gltf.asset && gltf.asset.extras) || {};
  const peltExtras = state.extras.pelt || assetExtras.pelt || {};
  scene.add(model);

  model.traverse((o) => {
    if (!o.isMesh) return;
    const name = originalName(o);
    const group = classify(name);
    const geom = o.geometry;
    const pos = geom.getAttribute('position');
    const vertices = pos ? pos.count : 0;
    const triangles = geom.index ? geom.index.count / 3 : vertices / 3;
    state.triangles += triangles;
    state.vertices += vertices;
    state.groups[group] += triangles;
    state.meshes.push({ name, group, triangles, vertices });
    const hidden = extrasOf(o, 'hidden') === true || extrasOf(o, 'pelt_hidden') === true;
    const part = { object: o, name, group, layer: -1, hidden };
    const m = /^fur\.shell\.(\d+)/.exec(name);
    if (m) {
      part.layer = Number(m[1]);
      o.renderOrder = 10 + part.layer;  // inner shells first so blending stacks outward
      const furExtras = extrasOf(o, 'pelt_fur') || {};
      // height: meters, or a fraction of "length" when the extras give one (pelt's fur writer)
      const len = Number(furExtras.length);
      const height = len > 0 ? Number(furExtras.height) * len : Number(furExtras.height);
      part.shell = { object: o, layer: part.layer, rank: 0, height, extras: furExtras };
      furShells.push(part.shell);
    } else if (group === 'fur') {
      o.renderOrder = 1000;
    }
    parts.push(part);
  });

  // A group whose every part the file marks hidden starts switched off.
  for (const g of groupNames) {
    const members = parts.filter((p) => p.group === g);
    toggles[g].checked = !(members.length && members.every((p) => p.hidden));
  }
  setupFur(peltExtras.fur || {});
  frame(peltExtras);
  applyToggles();
  updateCounts();
  state.loading = false;
  state.file = label;
  document.getElementById('file-name').textContent = label;
  setStatus(describe());
  // ready once the expression panel is set up and a frame of the new model has been drawn
  const current = model;
  const skins = parts.filter((p) => p.group === 'skin').map((p) => p.object);
  expression.attach(model, skins, peltExtras, gltf.parser).catch((e) => console.warn('pelt viewer: expressions: ' + e.message)).then(() => {
    if (model !== current) return;
    requestAnimationFrame(() => {
      renderer.render(scene, camera);
      requestAnimationFrame(() => {
        state.ready = state.error === null;
      });
    });
  });
}

function describe() {
  const lines = [`${state.triangles.toLocaleString('en-US')} triangles, ${state.vertices.toLocaleString('en-US')} vertices, ${state.meshes.length} meshes`];
  for (const g of groupNames) if (state.groups[g]) lines.push(`${g}: ${state.groups[g].toLocaleString('en-US')} triangles`);
  return lines.join('\n');
}

function errorText(err) {
  if (err instanceof Error) return err.message;
  if (err && typeof err.message === 'string') return err.message;
  if (err && err.target && err.target.status) return `HTTP ${err.target.status}`;
  if (err && err.type) return err.type;
  return String(err);
}

function load(url) {
  resetCounts();
  state.loading = true;
  setStatus('loading ' + url);
  return new Promise((resolve) => {
    loader.load(url, (gltf) => {
      onLoaded(gltf, decodeURIComponent(url.split('/').pop()));
      resolve(state);
    }, undefined, (err) => {
      fail(`could not load ${url}: ${errorText(err)}`);
      resolve(state);
    });
  });
}

function loadBuffer(buffer, label) {
  resetCounts();
  state.loading = true;
  setStatus('loading ' + label);
  return new Promise((resolve) => {
    loader.parse(buffer, '', (gltf) => {
      onLoaded(gltf, label);
      resolve(state);
    }, (err) => {
      fail(`could not read ${label}: ${errorText(err)}`);
      resolve(state);
    });
  });
}

// ---------------------------------------------------------------- fur

const furLayersEl = document.getElementById('fur-layers');
const furLayersOut = document.getElementById('fur-layers-out');
const furLengthEl = document.getElementById('fur-length');
const furLengthOut = document.getElementById('fur-length-out');
const furNote = document.getElementById('fur-note');

function setupFur(furExtras) {
  furShells.sort((a, b) => a.layer - b.layer);
  furShells.forEach((s, i) => { s.rank = i; });
  const n = furShells.length;
  state.furLayers = n;
  const fieldset = document.getElementById('fur-controls');
  fieldset.disabled = n === 0;
  furLayersEl.max = String(n);
  furLayersEl.value = String(n);
  furLayersOut.textContent = String(n);
  furLengthEl.value = '1';
  furLengthOut.textContent = '1.00x';
  if (n === 0) {
    furNote.textContent = 'no fur shells in this file';
    return;
  }
  // Heights: per shell extras, else evenly spaced up to the scene's fur length.
  const length = Number(furExtras.length);
  const layers = Number(furExtras.layers) || n;
  let haveHeights = true;
  for (const s of furShells) {
    if (!(s.height >= 0)) {
      if (length > 0) s.height = (length * (s.layer + 1)) / layers;
      else haveHeights = false;
    }
  }
  state.furHeights = haveHeights;
  furLengthEl.disabled = !haveHeights;
  for (const s of furShells) {
    const g = s.object.geometry;
    const p = g.getAttribute('position');
    const nrm = g.getAttribute('normal');
    if (!haveHeights || !p || !nrm) continue;
    s.base = Float32Array.from(p.array);
    s.normal = nrm;
  }
  furNote.textContent = haveHeights
    ? `${n} shells${length > 0 ? `, fur length ${length}` : ''}`
    : `${n} shells (the file carries no shell heights: length slider off)`;
}

function setFurLayers(count) {
  const n = Math.max(0, Math.min(furShells.length, Math.round(count)));
  furLayersEl.value = String(n);
  furLayersOut.textContent = String(n);
  applyToggles();
  return n;
}

function setFurLength(factor) {
  const f = Math.max(0, Number(factor));
  furLengthEl.value = String(f);
  furLengthOut.textContent = f.toFixed(2) + 'x';
  for (const s of furShells) {
    if (!s.base || !s.normal) continue;
    const attr = s.object.geometry.getAttribute('position');
    const a = attr.array, b = s.base, nrm = s.normal;
    const d = s.height * (f - 1);
    for (let i = 0; i < attr.count; i++) {
      a[3 * i] = b[3 * i] + nrm.getX(i) * d;
      a[3 * i + 1] = b[3 * i + 1] + nrm.getY(i) * d;
      a[3 * i + 2] = b[3 * i + 2] + nrm.getZ(i) * d;
    }
    attr.needsUpdate = true;
    s.object.geometry.computeBoundingSphere();
  }
  requestRender();
  return f;
}

furLayersEl.addEventListener('input', () => setFurLayers(Number(furLayersEl.value)));
furLengthEl.addEventListener('input', () => setFurLength(Number(furLengthEl.value)));

// ---------------------------------------------------------------- toggles

const toggles = Object.fromEntries(groupNames.map((g) => [g, document.getElementById('show-' + g)]));
const xray = document.getElementById('xray');
const wireframe = document.getElementById('wireframe');

function applyToggles() {
  const furCount = Number(furLayersEl.value);
  for (const p of parts) {
    let visible = toggles[p.group].checked;
    if (p.shell) visible = visible && p.shell.rank < furCount;
    p.object.visible = visible;
    for (const m of Array.isArray(p.object.material) ? p.object.material : [p.object.material]) {
      if (!m) continue;
      m.wireframe = wireframe.checked;
      if (p.group === 'skin') {
        if (m.userData.peltOpacity === undefined) {
          m.userData.peltOpacity = m.opacity;
          m.userData.peltTransparent = m.transparent;
          m.userData.peltDepthWrite = m.depthWrite;
        }
        m.transparent = xray.checked || m.userData.peltTransparent;
        m.opacity = xray.checked ? 0.3 : m.userData.peltOpacity;
        m.depthWrite = xray.checked ? false : m.userData.peltDepthWrite;
        m.needsUpdate = true;
      }
    }
  }
  requestRender();
}

function setVisible(group, on) {
  if (!toggles[group]) throw new Error('unknown group ' + group + ' (one of ' + groupNames.join(', ') + ')');
  toggles[group].checked = !!on;
  applyToggles();
}

for (const el of [...Object.values(toggles), xray, wireframe]) el.addEventListener('change', applyToggles);

function updateCounts() {
  for (const g of groupNames) {
    const n = state.meshes.filter((m) => m.group === g).length;
    document.getElementById('count-' + g).textContent = n ? `(${n})` : '';
    toggles[g].disabled = n === 0;
  }
}

// ---------------------------------------------------------------- views

function vec(a, fallback) {
  return Array.isArray(a) && a.length === 3 && a.every(Number.isFinite) ? new THREE.Vector3(...a).normalize() : fallback;
}

function frame(peltExtras) {
  const box = new THREE.Box3();
  model.updateMatrixWorld(true);
  model.traverse((o) => {
    if (o.isMesh && o.visible) box.expandByObject(o);
  });
  if (box.isEmpty()) box.setFromObject(model);
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  framing = {
    box,
    center: sphere.center,
    radius: Math.max(sphere.radius, 1e-6),
    front: vec(peltExtras.front, new THREE.Vector3(0, 0, 1)),
    up: vec(peltExtras.up, new THREE.Vector3(0, 1, 0)),
  };
  camera.near = framing.radius / 100;
  camera.far = framing.radius * 100;
  camera.updateProjectionMatrix();
  camera.up.copy(framing.up);
  collectFramePoints();
  setView(params.get('view') || 'three-quarter');
}

// Views turn the front direction about the up axis (azimuth, degrees) and
// raise the camera (elevation, degrees).
const views = { front: [0, 5], 'three-quarter': [40, 18], side: [90, 5], back: [180, 10], top: [0, 80] };
// Fraction of the frame's width or height the silhouette's bounding rectangle
// fills (the rest is margin, so nothing touches the border).
const frameFill = Math.min(0.98, Math.max(0.2, Number(params.get('fill')) || 0.92));

// World positions of (a sample of) the vertices of every mesh shown at load:
// the views are framed on what is drawn, not on a loose bounding sphere.
let framePoints = new Float32Array(0);

function collectFramePoints() {
  const pts = [];
  const v = new THREE.Vector3();
  model.updateMatrixWorld(true);
  for (const p of parts) {
    if (p.hidden) continue;
    const pos = p.object.geometry && p.object.geometry.getAttribute('position');
    if (!pos) continue;
    const step = Math.max(1, Math.floor(pos.count / 6000));
    for (let i = 0; i < pos.count; i += step) {
      v.fromBufferAttribute(pos, i).applyMatrix4(p.object.matrixWorld);
      pts.push(v.x, v.y, v.z);
    }
  }
  framePoints = new Float32Array(pts);
}

// The rectangle (NDC) that the frame points cover from the current camera.
function projectedRect() {
  const v = new THREE.Vector3();
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity, behind = false;
  for (let i = 0; i < framePoints.length; i += 3) {
    v.set(framePoints[i], framePoints[i + 1], framePoints[i + 2]).project(camera);
    if (v.z > 1 || v.z < -1) { behind = true; continue; }
    x0 = Math.min(x0, v.x); x1 = Math.max(x1, v.x);
    y0 = Math.min(y0, v.y); y1 = Math.max(y1, v.y);
  }
  return { x0, y0, x1, y1, behind, empty: !(x1 >= x0) };
}

function setView(name) {
  const v = views[name];
  if (!v) throw new Error('unknown view ' + name + ' (one of ' + Object.keys(views).join(', ') + ')');
  const [az, el] = v.map((d) => (d * Math.PI) / 180);
  const dir = framing.front.clone().applyAxisAngle(framing.up, az);
  const side = new THREE.Vector3().crossVectors(dir, framing.up).normalize();
  if (side.lengthSq() > 0) dir.applyAxisAngle(side, el);
  const fov = (camera.fov * Math.PI) / 180;
  const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * camera.aspect));
  let dist = framing.radius / Math.sin(fit / 2);
  const target = framing.center.clone();
  const right = new THREE.Vector3(), up = new THREE.Vector3();
  // Centre the drawn points' rectangle and scale it to frameFill of the
  // frame: apparent size goes as 1 / distance, so a few passes converge.
  for (let pass = 0; pass < 6 && framePoints.length; pass++) {
    camera.position.copy(target).addScaledVector(dir, dist);
    camera.lookAt(target);
    camera.updateMatrixWorld(true);
    const r = projectedRect();
    if (r.empty) break;
    if (r.behind) { dist *= 1.5; continue; }
    const extent = Math.max(r.x1 - r.x0, r.y1 - r.y0) / 2;
    if (!(extent > 0)) break;
    const halfH = dist * Math.tan(fov / 2);
    right.setFromMatrixColumn(camera.matrixWorld, 0);
    up.setFromMatrixColumn(camera.matrixWorld, 1);
    target.addScaledVector(right, 0.5 * (r.x0 + r.x1) * halfH * camera.aspect)
          .addScaledVector(up, 0.5 * (r.y0 + r.y1) * halfH);
    dist = Math.max(dist * extent / frameFill, framing.radius * 0.05);
  }
  camera.position.copy(target).addScaledVector(dir, dist);
  controls.target.copy(target);
  camera.lookAt(target);
  controls.update();
  requestRender();
  return name;
}

for (const name of ['front', 'three-quarter', 'side']) {
  document.getElementById('view-' + name).addEventListener('click', () => setView(name));
}

// ---------------------------------------------------------------- pixels

// Draws a frame now and measures it: the mean and standard deviation of
// luminance, and the fraction of pixels that differ from the background.
function canvasStats() {
  renderer.render(scene, camera);
  dirty = false;
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const bg = background.clone().convertLinearToSRGB();
  const br = Math.round(bg.r * 255), bgG = Math.round(bg.g * 255), bb = Math.round(bg.b * 255);
  let sum = 0, sum2 = 0, covered = 0, border = 0;
  const n = w * h;
  for (let i = 0; i < n; i++) {
    const r = px[4 * i], g = px[4 * i + 1], b = px[4 * i + 2];
    const y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    sum += y;
    sum2 += y * y;
    if (Math.abs(r - br) + Math.abs(g - bgG) + Math.abs(b - bb) > 12) {
      covered++;
      const x = i % w, row = (i - x) / w;
      if (x === 0 || row === 0 || x === w - 1 || row === h - 1) border++;
    }
  }
  const mean = sum / n;
  // border: silhouette pixels on the frame's outermost rows and columns (a cut-off creature)
  return { width: w, height: h, mean, stddev: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), coverage: covered / n, border };
}

// Tests: the screen rectangle of a group's bounding box ({x0, y0, x1, y1} in
// canvas pixels, y down) and the canvas pixels of a fresh frame.
function screenBox(group) {
  const box = new THREE.Box3();
  for (const p of parts) if (p.group === group && p.object.visible) box.expandByObject(p.object);
  if (box.isEmpty()) return null;
  const w = renderer.getContext().drawingBufferWidth, h = renderer.getContext().drawingBufferHeight;
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < 8; i++) {
    const c = new THREE.Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z);
    c.project(camera);
    const x = (c.x * 0.5 + 0.5) * w, y = (0.5 - c.y * 0.5) * h;
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  return { x0, y0, x1, y1, width: w, height: h };
}

function readCanvas() {
  renderer.render(scene, camera);
  dirty = false;
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return { width: w, height: h, data: px };  // rows bottom first (GL)
}

// ---------------------------------------------------------------- drag and drop

const fileInput = document.getElementById('file');
fileInput.addEventListener('change', () => {
  if (fileInput.files.length) openFile(fileInput.files[0]);
});

function openFile(file) {
  return file.arrayBuffer().then((buffer) => loadBuffer(buffer, file.name));
}

window.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', (e) => {
  if (e.relatedTarget === null) document.body.classList.remove('dragging');
});
window.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const file = [...(e.dataTransfer?.files || [])].find((f) => /\.(glb|gltf)$/i.test(f.name)) || e.dataTransfer?.files?.[0];
  if (file) openFile(file);
});

// ---------------------------------------------------------------- start

// ---------------------------------------------------------------- classification

// Draws the current view with skin, fur and everything else in three flat
// colors (fur alpha-tested exactly as its material says, on the same texture)
// and counts the pixels of each. Materials are restored afterwards.
const classColors = { skin: new THREE.Color(1, 0, 0), fur: new THREE.Color(0, 1, 0), other: new THREE.Color(0, 0, 1) };
const classVertex = 'varying vec2 vUv;\nvoid main() { vUv = uv; gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0); }';
const classFragment = 'uniform sampler2D map; uniform float useMap; uniform float cutoff; uniform vec3 color; varying vec2 vUv;\n' +
  'void main() { if (useMap > 0.5 && texture2D(map, vUv).a < cutoff) discard; gl_FragColor = vec4(color, 1.0); }';

function classifyPixels(lipsAs = 'skin') {
  const saved = [];
  for (const p of parts) {
    if (!p.object.visible) continue;
    const m = p.object.material;
    const cls = p.group === 'fur' ? 'fur' : (p.group === 'skin' || (p.group === 'lips' && lipsAs === 'skin')) ? 'skin' : 'other';
    const masked = m && m.alphaTest > 0 && m.map;
    const mat = new THREE.ShaderMaterial({
      uniforms: { map: { value: masked ? m.map : null }, useMap: { value: masked ? 1 : 0 },
                  cutoff: { value: masked ? m.alphaTest / Math.max(m.opacity ?? 1, 1e-6) : 0 }, color: { value: classColors[cls] } },
      vertexShader: classVertex, fragmentShader: classFragment, side: m ? m.side : THREE.FrontSide,
    });
    saved.push([p.object, m, mat]);
    p.object.material = mat;
  }
  const bg = scene.background;
  scene.background = new THREE.Color(0, 0, 0);
  renderer.setClearColor(0x000000, 1);
  renderer.render(scene, camera);
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const counts = { skin: 0, fur: 0, other: 0, background: 0 };
  for (let i = 0; i < w * h; i++) {
    const r = px[4 * i], g = px[4 * i + 1], b = px[4 * i + 2];
    const mx = Math.max(r, g, b);
    if (mx < 128) counts.background++;
    else if (r === mx) counts.skin++;
    else if (g === mx) counts.fur++;
    else counts.other++;
  }
  for (const [o, m, mat] of saved) { o.material = m; mat.dispose(); }
  scene.background = bg;
  renderer.setClearColor(background, 1);
  dirty = true;
  requestRender();
  return { width: w, height: h, ...counts, bare: counts.skin / Math.max(1, counts.skin + counts.fur) };
}

Object.assign(state, { load, loadBuffer, setView, setVisible, setFurLayers, setFurLength, canvasStats, classify: classifyPixels, screenBox, readCanvas,
                       three: THREE, scene: () => model, camera: () => camera, parts: () => parts });
if (params.get('ui') === '0') document.body.classList.add('hide-ui');
resize();
const modelUrl = params.get('model');
if (modelUrl) {
  load(modelUrl);
} else {
  setStatus('no model: open or drop a .glb');
}
