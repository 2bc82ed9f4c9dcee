#!/usr/bin/env node
// Renders a .glb in pelt's web viewer in headless Chromium and writes front and
// three-quarter screenshots; fails when the page does not render it properly.
//
//   node tools/screenshot.mjs FILE.glb [--out-prefix PREFIX] [--expect-triangles N]
//                             [--width W] [--height H] [--timeout SECONDS] [--json]
//                             [--min-coverage F] [--classify [--max-bare F]] [--probe-openings]
//                             [--morph NAME=W,...] [--expect-morph-targets N]
//
// Writes PREFIX.front.png and PREFIX.three-quarter.png (PREFIX defaults to FILE
// without .glb). Both views come from one browser start and one decode of the
// file; the checks below run in the same page. Exit codes: 0 ok; 1 bad usage; 2 the page failed (console
// error, load error, blank or uniform canvas, wrong triangle count); 3 Chromium
// or playwright-core missing or failed to start. On failure no PNG is left behind.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { startServer } from './serve.mjs';

const require = createRequire(import.meta.url);

const chromiumFlags = [
  '--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--no-first-run', '--disable-quic',
];

function usage() {
  return `usage: node tools/screenshot.mjs FILE.glb [options]

Loads FILE.glb in pelt's web viewer (headless Chromium, SwiftShader WebGL) and
writes PREFIX.front.png and PREFIX.three-quarter.png.

options:
  --out-prefix PREFIX     where the PNGs go (default: FILE without .glb)
  --expect-triangles N    fail unless the viewer decodes exactly N triangles
  --width W, --height H   image size in pixels (default 960 x 720)
  --timeout SECONDS       give up loading after this long (default 90)
  --chromium PATH         browser binary (default: $PELT_CHROMIUM, /usr/bin/chromium, chromium on PATH)
  --json                  print the result as JSON on stdout
  --min-coverage F        framing rule: fail unless the creature covers at least F (0..1) of
                          each view's pixels and no creature pixel touches the border
  --classify              also draw each view with skin, fur and the rest in flat colors
                          (fur alpha-tested as the file says) and count bare skin
  --max-bare F            with --classify: fail when bare skin is more than F of the
                          skin-and-fur pixels in a view (the lips mesh counted apart,
                          as the rest; the JSON also gives the count with lips as skin)
  --probe-openings        cast rays from the front through the skin's openings (eyes,
                          mouth; not the neck) and fail when one sees through the head,
                          and at each eyeball's pupil: fail when the lids or skin hide
                          more than half of it
  --morph NAME=W,...      set the morph target weights named (three.js morphTargetDictionary,
                          from the file's targetNames, e.g. AU12=1) on every mesh before drawing
  --expect-morph-targets N  fail unless every mesh with targets has the same N named targets
                          (and at least one has; 0: none may have any)
  -h, --help              this text

exit codes: 0 ok, 1 bad usage, 2 the page failed (console error, load error,
blank or uniform canvas, triangle count mismatch), 3 no browser could be started.`;
}

function parse(argv) {
  const o = { glb: null, prefix: null, expect: null, width: 960, height: 720, timeout: 90, json: false, chromium: null,
              minCoverage: null, classify: false, maxBare: null, probe: false, morph: [], expectTargets: null };
  const frac = (name, v) => {
    const n = Number(v);
    if (v === undefined || !(n >= 0 && n <= 1)) throw new Error(`${name} needs a number in [0, 1], got ${v}`);
    return n;
  };
  const num = (name, v, min) => {
    const n = Number(v);
    if (v === undefined || !Number.isInteger(n) || n < min) throw new Error(`${name} needs an integer >= ${min}, got ${v}`);
    return n;
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '-h' || a === '--help') o.help = true;
    else if (a === '--out-prefix') o.prefix = argv[++i];
    else if (a === '--expect-triangles') o.expect = num(a, argv[++i], 0);
    else if (a === '--width') o.width = num(a, argv[++i], 16);
    else if (a === '--height') o.height = num(a, argv[++i], 16);
    else if (a === '--timeout') o.timeout = num(a, argv[++i], 1);
    else if (a === '--chromium') o.chromium = argv[++i];
    else if (a === '--json') o.json = true;
    else if (a === '--min-coverage') o.minCoverage = frac(a, argv[++i]);
    else if (a === '--classify') o.classify = true;
    else if (a === '--max-bare') o.maxBare = frac(a, argv[++i]);
    else if (a === '--probe-openings') o.probe = true;
    else if (a === '--morph') {
      const v = argv[++i];
      if (!v) throw new Error('--morph needs NAME=W[,NAME=W...]');
      for (const item of v.split(',')) {
        const m = /^([^=]+)=(-?[0-9.]+)$/.exec(item);
        if (!m || !Number.isFinite(Number(m[2]))) throw new Error(`--morph ${item}: expected NAME=WEIGHT`);
        o.morph.push([m[1], Number(m[2])]);
      }
    } else if (a === '--expect-morph-targets') o.expectTargets = num(a, argv[++i], 0);
    else if (a.startsWith('-')) throw new Error(`unknown option ${a}`);
    else if (o.glb === null) o.glb = a;
    else throw new Error(`one .glb at a time (got ${o.glb} and ${a})`);
  }
  if (o.help) return o;
  if (!o.glb) throw new Error('no .glb given');
  if (o.prefix === undefined || o.prefix === '') throw new Error('--out-prefix needs a value');
  if (o.chromium === undefined) throw new Error('--chromium needs a path');
  if (o.maxBare !== null && !o.classify) throw new Error('--max-bare needs --classify');
  if (o.prefix === null) o.prefix = o.glb.replace(/\.glb$/i, '');
  return o;
}

function findChromium(explicit) {
  if (explicit) return fs.existsSync(explicit) ? explicit : null;
  const candidates = [process.env.PELT_CHROMIUM, '/usr/bin/chromium'];
  for (const dir of (process.env.PATH || '').split(path.delimiter)) {
    if (dir) candidates.push(path.join(dir, 'chromium'), path.join(dir, 'chromium-browser'));
  }
  for (const c of candidates) {
    if (c && fs.existsSync(c)) return c;
  }
  return null;
}

// Problems as lines: stack traces cut to their first line, repeats counted.
function summarize(problems) {
  const counts = new Map();
  for (const p of problems) {
    const line = p.split('\n')[0];
    counts.set(line, (counts.get(line) || 0) + 1);
  }
  const lines = [...counts].map(([line, n]) => (n > 1 ? `${line} (${n} times)` : line));
  const shown = lines.slice(0, 12);
  if (lines.length > shown.length) shown.push(`... and ${lines.length - shown.length} more`);
  return shown.join('\n  ');
}

class PageFailure extends Error {}
class BrowserFailure extends Error {}

async function run(o) {
  if (!fs.existsSync(o.glb)) throw new PageFailure(`${o.glb} does not exist`);
  const executablePath = findChromium(o.chromium);
  if (!executablePath) {
    throw new BrowserFailure(o.chromium ? `${o.chromium} does not exist`
                                        : 'chromium not found (install Debian\'s chromium, or pass --chromium PATH)');
  }
  let playwright;
  try {
    playwright = require('playwright-core');
  } catch {
    throw new BrowserFailure('playwright-core is missing from tools/node_modules: run tools/setup.sh (or cd tools && npm ci)');
  }

  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pelt-chromium-'));
  const { server, url } = await startServer({ glb: o.glb, port: 0 });
  const problems = [];
  const written = [];
  let context = null;
  try {
    try {
      context = await playwright.chromium.launchPersistentContext(userDataDir, {
        executablePath,
        headless: true,
        args: chromiumFlags,
        viewport: { width: o.width, height: o.height },
        deviceScaleFactor: 1,
        timeout: 60000,
      });
    } catch (err) {
      throw new BrowserFailure(`could not start ${executablePath}: ${err.message.split('\n')[0]}`);
    }
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (msg) => {
      if (msg.type() === 'error') problems.push(`console error: ${msg.text()}`);
    });
    page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
    // Chromium sometimes reports requests whose body three.js streamed to the
    // end as ERR_ABORTED; those answered 200 and loaded, so only other
    // failures count (a real load failure also shows as a console error).
    const answered = new Set();
    page.on('response', (res) => {
      if (res.status() >= 400) problems.push(`HTTP ${res.status()} for ${res.url()}`);
      else answered.add(res.url());
    });
    page.on('requestfailed', (req) => {
      const why = req.failure()?.errorText || 'failed';
      if (why.includes('ERR_ABORTED') && answered.has(req.url())) return;
      problems.push(`request failed: ${req.url()} (${why})`);
    });

    const t0 = Date.now();
    await page.goto(url + '&ui=0', { waitUntil: 'load', timeout: o.timeout * 1000 });
    try {
      await page.waitForFunction(() => window.peltViewer && (window.peltViewer.ready || window.peltViewer.error),
        null, { timeout: o.timeout * 1000, polling: 100 });
    } catch {
      throw new PageFailure(`the viewer did not finish loading ${o.glb} within ${o.timeout} s` +
        (problems.length ? `\n  ${summarize(problems)}` : ''));
    }
    const info = await page.evaluate(() => {
      const v = window.peltViewer;
      return { error: v.error, triangles: v.triangles, vertices: v.vertices, meshes: v.meshes, groups: v.groups,
               furLayers: v.furLayers };
    });
    const loadSeconds = (Date.now() - t0) / 1000;
    if (info.error) problems.push(`viewer error: ${info.error}`);
    if (o.expect !== null && info.triangles !== o.expect) {
      problems.push(`the viewer decoded ${info.triangles} triangles, expected ${o.expect}`);
    }

    if (info.error) throw new PageFailure(summarize(problems));
    // Morph targets as three.js reads them (targetNames -> morphTargetDictionary).
    const morph = await page.evaluate((set) => {
      const out = { meshes: 0, lists: [], missing: [] };
      const seen = new Set();
      window.peltViewer.scene().traverse((obj) => {
        if (!obj.isMesh || !obj.morphTargetDictionary) return;
        const dict = obj.morphTargetDictionary;
        const names = Object.keys(dict).sort((a, b) => dict[a] - dict[b]);
        if (!names.length) return;
        out.meshes++;
        const key = names.join(',');
        if (!seen.has(key)) { seen.add(key); out.lists.push(names); }
        for (const [name, w] of set) {
          if (name in dict) obj.morphTargetInfluences[dict[name]] = w;
          else out.missing.push(`${obj.name}: ${name}`);
        }
      });
      return out;
    }, o.morph);
    if (o.expectTargets !== null) {
      if (o.expectTargets === 0 && morph.meshes > 0) problems.push(`${morph.meshes} meshes have morph targets, none expected`);
      if (o.expectTargets > 0 && (morph.meshes === 0 || morph.lists.length !== 1 || morph.lists[0].length !== o.expectTargets)) {
        problems.push(`expected every mesh with targets to have the same ${o.expectTargets} named targets; ${morph.meshes} meshes have ` +
                      morph.lists.map((l) => `[${l.join(',')}]`).join(' or '));
      }
    }
    if (o.morph.length && (morph.meshes === 0 || morph.missing.length)) {
      problems.push(`--morph: ${morph.meshes ? 'no target ' + morph.missing.slice(0, 3).join('; ') : 'the file has no morph targets'}`);
    }
    const shots = [];
    for (const view of ['front', 'three-quarter']) {
      const stats = await page.evaluate((v) => { window.peltViewer.setView(v); return window.peltViewer.canvasStats(); }, view);
      // Blank: almost nothing but background. Uniform: one flat color everywhere.
      if (stats.coverage < 0.02) problems.push(`${view} view is blank (${(stats.coverage * 100).toFixed(2)}% of pixels differ from the background)`);
      if (stats.stddev < 2) problems.push(`${view} view is uniform (luminance stddev ${stats.stddev.toFixed(2)})`);
      if (o.minCoverage !== null) {
        if (stats.coverage < o.minCoverage) {
          problems.push(`${view} view: the creature covers ${(stats.coverage * 100).toFixed(1)}% of the frame, less than ${(o.minCoverage * 100).toFixed(1)}%`);
        }
        if (stats.border > 0) problems.push(`${view} view: ${stats.border} creature pixels touch the frame's border (cut off)`);
      }
      const file = `${o.prefix}.${view}.png`;
      const tmp = `${file}.tmp-${process.pid}.png`;
      await page.locator('#view').screenshot({ path: tmp, animations: 'disabled' });
      const shot = { view, file, tmp, stats };
      if (o.classify) {
        shot.classes_lips_apart = await page.evaluate(() => window.peltViewer.classify('other'));
        shot.classes = await page.evaluate(() => window.peltViewer.classify('skin'));
        if (o.maxBare !== null && shot.classes_lips_apart.bare > o.maxBare) {
          problems.push(`${view} view: bare skin is ${(shot.classes_lips_apart.bare * 100).toFixed(2)}% of the skin-and-fur pixels, more than ${(o.maxBare * 100).toFixed(2)}%`);
        }
      }
      shots.push(shot);
    }
    let openings = null, pupils = null;
    if (o.probe) {
      await page.addScriptTag({ path: new URL('./probe_openings.js', import.meta.url).pathname });
      openings = await page.evaluate(() => peltProbeOpenings(9));  // eslint-disable-line no-undef
      if (openings.error) problems.push(`openings: ${openings.error}`);
      for (const op of openings.openings || []) {
        const at = op.centre.map((c) => c.toFixed(3)).join(', ');
        if (op.rays === 0) problems.push(`opening at (${at}): no ray fits inside it`);
        else if (op.hits < op.rays) problems.push(`opening at (${at}): ${op.rays - op.hits} of ${op.rays} rays from the front see through the head`);
      }
      pupils = await page.evaluate(() => peltProbePupils(0.04));  // eslint-disable-line no-undef
      if (pupils.error) problems.push(`pupils: ${pupils.error}`);
      for (const p of pupils.pupils || []) {
        if (p.error) problems.push(`${p.name}: ${p.error}`);
        else if (p.vertices === 0) problems.push(`${p.name}: no vertex within the pupil`);
        else if (p.seen < 0.5 * p.vertices) {
          problems.push(`${p.name}: the pupil is hidden from the front (${p.seen} of ${p.vertices} pupil vertices seen; ` +
                        `blocked by ${JSON.stringify(p.blocked_by)})`);
        }
      }
    }
    if (problems.length) {
      for (const s of shots) fs.rmSync(s.tmp, { force: true });
      throw new PageFailure(summarize(problems));
    }
    for (const s of shots) {
      fs.renameSync(s.tmp, s.file);
      written.push(s.file);
    }
    return {
      ok: true, file: o.glb, triangles: info.triangles, vertices: info.vertices, meshes: info.meshes, groups: info.groups,
      load_seconds: loadSeconds,
      morph: { meshes: morph.meshes, names: morph.lists.length === 1 ? morph.lists[0] : morph.lists, weights: Object.fromEntries(o.morph) },
      images: shots.map((s) => ({ view: s.view, file: s.file, coverage: s.stats.coverage, border: s.stats.border,
                                  stddev: s.stats.stddev, classes: s.classes, classes_lips_apart: s.classes_lips_apart })),
      openings: openings && openings.openings,
      pupils: pupils && pupils.pupils,
    };
  } catch (err) {
    for (const f of written) fs.rmSync(f, { force: true });
    throw err;
  } finally {
    if (context) await context.close().catch(() => {});
    server.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
}

async function main() {
  let o;
  try {
    o = parse(process.argv.slice(2));
  } catch (err) {
    console.error(`screenshot: ${err.message}\n\n${usage()}`);
    return 1;
  }
  if (o.help) {
    console.log(usage());
    return 0;
  }
  try {
    const r = await run(o);
    if (o.json) console.log(JSON.stringify(r, null, 2));
    else {
      console.log(`screenshot: ${r.triangles} triangles in ${r.meshes.length} meshes, loaded in ${r.load_seconds.toFixed(1)} s`);
      for (const im of r.images) {
        const bare = im.classes ? `, bare skin ${(im.classes.bare * 100).toFixed(2)}% of skin and fur (lips as skin), ` +
          `${(im.classes_lips_apart.bare * 100).toFixed(2)}% (lips apart)` : '';
        console.log(`  ${im.file}  (${(im.coverage * 100).toFixed(1)}% covered, stddev ${im.stddev.toFixed(1)}${bare})`);
      }
      for (const op of r.openings || []) {
        console.log(`  opening at (${op.centre.map((c) => c.toFixed(3)).join(', ')}): ${op.hits} of ${op.rays} rays hit ${JSON.stringify(op.hit_nodes)}`);
      }
      for (const p of r.pupils || []) console.log(`  ${p.name}: ${p.seen} of ${p.vertices} pupil vertices seen from the front`);
    }
    return 0;
  } catch (err) {
    const code = err instanceof BrowserFailure ? 3 : 2;
    if (o.json) console.log(JSON.stringify({ ok: false, file: o.glb, error: err.message }));
    console.error(`screenshot: ${o.glb}: ${err.message}`);
    return code;
  }
}

main().then((code) => process.exit(code));
