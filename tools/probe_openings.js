// Runs inside pelt's web viewer page (window.peltViewer), for tools/screenshot.mjs
// --probe-openings: finds the skin's openings (boundary loops of the decoded
// skin, vertices welded by position), leaves out the neck (the loop farthest
// back), and casts rays from the front through a grid of points inside each
// opening's outline as seen from the front. A ray that reaches nothing but
// the background (the skin is single sided, so through a bare opening a ray
// leaves through the inside of the head) counts as a miss. Fur is left out:
// its shells are alpha tested, which a ray cast does not see.
// eslint-disable-next-line no-unused-vars
function peltProbeOpenings(grid) {
  const v = window.peltViewer;
  const THREE = v.three;
  const parts = v.parts().filter((p) => p.object.visible);
  const extras = (v.extras && v.extras.pelt) || {};
  const front = new THREE.Vector3(...(Array.isArray(extras.front) ? extras.front : [0, 0, 1])).normalize();
  const up = new THREE.Vector3(...(Array.isArray(extras.up) ? extras.up : [0, 1, 0])).normalize();
  const right = new THREE.Vector3().crossVectors(up, front).normalize();
  const skins = parts.filter((p) => p.group === 'skin');
  if (!skins.length) return { error: 'no visible skin mesh' };
  // Weld skin vertices by position (UV seams duplicate them), in world space.
  const key = new Map(), pts = [], tris = [];
  const w = new THREE.Vector3();
  let scale = 0;
  for (const p of skins) {
    p.object.updateMatrixWorld(true);
    const g = p.object.geometry, pos = g.getAttribute('position');
    g.computeBoundingSphere();
    scale = Math.max(scale, g.boundingSphere.radius);
  }
  const q = scale * 1e-5;
  for (const p of skins) {
    const g = p.object.geometry, pos = g.getAttribute('position');
    const remap = new Int32Array(pos.count);
    for (let i = 0; i < pos.count; i++) {
      w.fromBufferAttribute(pos, i).applyMatrix4(p.object.matrixWorld);
      const k = `${Math.round(w.x / q)},${Math.round(w.y / q)},${Math.round(w.z / q)}`;
      let id = key.get(k);
      if (id === undefined) { id = pts.length; key.set(k, id); pts.push(w.clone()); }
      remap[i] = id;
    }
    const idx = g.index ? g.index.array : null;
    const n = idx ? idx.length : pos.count;
    for (let t = 0; t < n; t += 3) tris.push(remap[idx ? idx[t] : t], remap[idx ? idx[t + 1] : t + 1], remap[idx ? idx[t + 2] : t + 2]);
  }
  // Directed boundary edges: (a, b) whose twin (b, a) no triangle has.
  const edges = new Set();
  for (let t = 0; t < tris.length; t += 3)
    for (let k = 0; k < 3; k++) edges.add(`${tris[t + k]},${tris[t + (k + 1) % 3]}`);
  const next = new Map();
  for (const e of edges) {
    const [a, b] = e.split(',').map(Number);
    if (!edges.has(`${b},${a}`)) next.set(a, b);
  }
  const loops = [], seen = new Set();
  for (const start of next.keys()) {
    if (seen.has(start)) continue;
    const loop = [];
    for (let a = start; a !== undefined && !seen.has(a); a = next.get(a)) { seen.add(a); loop.push(a); }
    if (loop.length >= 3) loops.push(loop);
  }
  if (loops.length < 2) return { error: `the skin has ${loops.length} openings` };
  const depth = (l) => l.reduce((s, i) => s + pts[i].dot(front), 0) / l.length;
  loops.sort((a, b) => depth(b) - depth(a));
  const neck = loops.pop();
  void neck;
  const targets = parts.filter((p) => p.group !== 'fur').map((p) => p.object);
  const ray = new THREE.Raycaster();
  let frontMost = -Infinity;
  for (const p of pts) frontMost = Math.max(frontMost, p.dot(front));
  const out = [];
  for (const loop of loops) {
    const poly = loop.map((i) => [pts[i].dot(right), pts[i].dot(up)]);
    const c3 = new THREE.Vector3();
    for (const i of loop) c3.add(pts[i]);
    c3.divideScalar(loop.length);
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const [x, y] of poly) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
    const inside = (x, y) => {
      let c = false;
      for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
        const [xi, yi] = poly[i], [xj, yj] = poly[j];
        if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) c = !c;
      }
      return c;
    };
    const samples = [];
    const cx = c3.dot(right), cy = c3.dot(up);
    if (inside(cx, cy)) samples.push([cx, cy, true]);
    for (let i = 1; i < grid; i++)
      for (let j = 1; j < grid; j++) {
        const x = x0 + ((x1 - x0) * i) / grid, y = y0 + ((y1 - y0) * j) / grid;
        if (inside(x, y)) samples.push([x, y, false]);
      }
    let hits = 0, centreHit = null;
    const names = new Map();
    for (const [x, y, centre] of samples) {
      const o = new THREE.Vector3().addScaledVector(right, x).addScaledVector(up, y).addScaledVector(front, frontMost + scale);
      ray.set(o, front.clone().negate());
      const h = ray.intersectObjects(targets, false)[0];
      const name = h ? (v.parts().find((p) => p.object === h.object) || {}).name || h.object.name : null;
      if (h) { hits++; names.set(name, (names.get(name) || 0) + 1); }
      if (centre) centreHit = name;
    }
    out.push({ centre: [c3.x, c3.y, c3.z], vertices: loop.length, rays: samples.length, hits,
               centre_hit: centreHit, hit_nodes: Object.fromEntries(names) });
  }
  return { openings: out };
}

// The pupils seen from the front: for each eyeball (nodes named eye.*), the
// vertices whose uv lies within `radius` of the texture's centre (the pupil:
// eye_uv maps the gaze pole to (0.5, 0.5)) are each the target of a ray from
// the front. A pupil vertex is seen when the first thing the ray meets is that
// eyeball, at that vertex. Unlike the openings probe, fur counts here: a hit
// on a shell is alpha tested as the viewer draws it (the texture's alpha at the
// hit's uv against alphaTest / opacity) and passed through where the shell is
// clear, so lids that close or fur that hangs over the eye both hide a pupil.
// eslint-disable-next-line no-unused-vars
function peltProbePupils(radius) {
  const v = window.peltViewer;
  const THREE = v.three;
  const parts = v.parts().filter((p) => p.object.visible);
  const extras = (v.extras && v.extras.pelt) || {};
  const front = new THREE.Vector3(...(Array.isArray(extras.front) ? extras.front : [0, 0, 1])).normalize();
  const eyes = parts.filter((p) => /^eye\./.test(p.name));
  if (!eyes.length) return { error: 'no eyeball node (eye.L, eye.R)' };
  const nameOf = (o) => (v.parts().find((p) => p.object === o) || {}).name || o.name;
  const alphas = new Map();  // texture -> { w, h, data }
  const alphaAt = (tex, uv) => {
    let a = alphas.get(tex);
    if (!a) {
      const img = tex.image;
      const c = document.createElement('canvas');
      c.width = img.width; c.height = img.height;
      const g = c.getContext('2d', { willReadFrequently: true });
      g.drawImage(img, 0, 0);
      a = { w: img.width, h: img.height, data: g.getImageData(0, 0, img.width, img.height).data };
      alphas.set(tex, a);
    }
    const u = uv.x - Math.floor(uv.x), t = uv.y - Math.floor(uv.y);
    const x = Math.min(a.w - 1, Math.floor(u * a.w));
    const y = Math.min(a.h - 1, Math.floor((tex.flipY ? 1 - t : t) * a.h));
    return a.data[4 * (y * a.w + x) + 3] / 255;
  };
  const opaqueAt = (h) => {
    const m = h.object.material;
    if (!(m && m.alphaTest > 0 && m.map && h.uv)) return true;
    return alphaAt(m.map, h.uv) >= m.alphaTest / Math.max(m.opacity ?? 1, 1e-6);
  };
  const targets = parts.map((p) => p.object);
  const ray = new THREE.Raycaster();
  const out = [];
  for (const e of eyes) {
    const o = e.object;
    o.updateMatrixWorld(true);
    const g = o.geometry, pos = g.getAttribute('position'), uv = g.getAttribute('uv');
    if (!uv) { out.push({ name: e.name, error: 'no uv' }); continue; }
    g.computeBoundingSphere();
    const r = g.boundingSphere.radius;
    let n = 0, seen = 0;
    const blockers = new Map();
    const w = new THREE.Vector3();
    for (let i = 0; i < pos.count; i++) {
      const du = uv.getX(i) - 0.5, dv = uv.getY(i) - 0.5;
      if (du * du + dv * dv > radius * radius) continue;
      w.fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld);
      n++;
      ray.set(w.clone().addScaledVector(front, 20 * r), front.clone().negate());
      const h = ray.intersectObjects(targets, false).find(opaqueAt);
      if (h && h.object === o && h.point.distanceTo(w) < 0.05 * r) seen++;
      else {
        const name = h ? nameOf(h.object) : 'nothing';
        blockers.set(name, (blockers.get(name) || 0) + 1);
      }
    }
    out.push({ name: e.name, vertices: n, seen, blocked_by: Object.fromEntries(blockers) });
  }
  return { pupils: out };
}
