#!/usr/bin/env node
// Serves pelt's web viewer on 127.0.0.1 (never on other interfaces):
//   /                 examples/web-viewer/ (index.html, viewer.js, viewer.css)
//   /three/...        tools/node_modules/three/ (three.js, its loaders, the Draco decoder)
//   /model.glb        the .glb given on the command line (read afresh on every request)
//   /pelt_runtime.js  pelt's wrinkle runtime in WebAssembly, built by CMake into <build>/web-viewer/
//                     (--runtime FILE, else $PELT_RUNTIME_JS, else the newest build/*/web-viewer/pelt_runtime.js;
//                     without one the page gets a module exporting null and shows the baked color map)
//
//   node tools/serve.mjs [FILE.glb] [--port N] [--runtime FILE]   (default port 8080; 0 picks a free one)
//
// Also a module: `startServer({glb, port, runtime})` resolves to {server, port, url, runtime} (screenshot.mjs uses it).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..');
const viewerDir = path.join(repo, 'examples', 'web-viewer');
const threeDir = path.join(here, 'node_modules', 'three');

const types = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json',
  '.png': 'image/png',
  '.bin': 'application/octet-stream',
};

// The file under `root` that a URL path names, or null when it escapes root.
function inside(root, urlPath) {
  const file = path.resolve(root, '.' + path.posix.normalize('/' + urlPath));
  return file === root || file.startsWith(root + path.sep) ? file : null;
}

// Cross-origin isolation: every resource is same-origin, and isolated pages get a
// fine performance.now() (the viewer's frame-time readout; 100 us steps otherwise).
const isolation = { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' };

function send(res, code, text) {
  res.writeHead(code, { 'content-type': 'text/plain; charset=utf-8', 'cache-control': 'no-store', ...isolation });
  res.end(text + '\n');
}

function sendFile(res, file, method) {
  fs.stat(file, (err, st) => {
    if (err || !st.isFile()) return send(res, 404, 'not found');
    res.writeHead(200, {
      'content-type': types[path.extname(file).toLowerCase()] || 'application/octet-stream',
      'content-length': st.size,
      'cache-control': 'no-store',
      ...isolation,
    });
    if (method === 'HEAD') return res.end();
    fs.createReadStream(file).on('error', () => res.destroy()).pipe(res);
  });
}

// The WebAssembly runtime to serve: the one asked for, else the newest build's.
export function findRuntime(asked = null) {
  if (asked) return path.resolve(asked);
  if (process.env.PELT_RUNTIME_JS) return path.resolve(process.env.PELT_RUNTIME_JS);
  const builds = path.join(repo, 'build');
  let best = null, bestTime = -1;
  const consider = (file) => {
    try {
      const t = fs.statSync(file).mtimeMs;
      if (t > bestTime) { best = file; bestTime = t; }
    } catch { /* not built there */ }
  };
  try {
    for (const d of fs.readdirSync(builds)) consider(path.join(builds, d, 'web-viewer', 'pelt_runtime.js'));
  } catch { /* no build folder */ }
  return best;
}

export function startServer({ glb = null, port = 8080, runtime = null } = {}) {
  const model = glb ? path.resolve(glb) : null;
  const runtimeJs = findRuntime(runtime);
  const server = http.createServer((req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') return send(res, 405, 'only GET and HEAD');
    let urlPath;
    try {
      urlPath = decodeURIComponent(new URL(req.url, 'http://127.0.0.1').pathname);
    } catch {
      return send(res, 400, 'bad URL');
    }
    if (urlPath === '/' && model && !req.url.includes('?')) {
      res.writeHead(302, { location: '/?model=model.glb', ...isolation });
      return res.end();
    }
    if (urlPath === '/model.glb') {
      if (!model) return send(res, 404, 'no model: start the server with a .glb (node tools/serve.mjs FILE.glb)');
      return sendFile(res, model, req.method);
    }
    if (urlPath === '/pelt_runtime.js') {
      if (runtimeJs && fs.existsSync(runtimeJs)) return sendFile(res, runtimeJs, req.method);
      res.writeHead(200, { 'content-type': 'text/javascript; charset=utf-8', 'cache-control': 'no-store', ...isolation });
      return res.end('// pelt_runtime.js is not built (configure with emscripten installed)\nexport default null;\n');
    }
    if (urlPath === '/favicon.ico') {
      res.writeHead(204);
      return res.end();
    }
    let file;
    if (urlPath.startsWith('/three/')) file = inside(threeDir, urlPath.slice('/three'.length));
    else file = inside(viewerDir, urlPath === '/' ? '/index.html' : urlPath);
    if (!file) return send(res, 403, 'outside the viewer');
    sendFile(res, file, req.method);
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, '127.0.0.1', () => {
      const actual = server.address().port;
      resolve({ server, port: actual, runtime: runtimeJs, url: `http://127.0.0.1:${actual}/` + (model ? '?model=model.glb' : '') });
    });
  });
}

function usage() {
  return `usage: node tools/serve.mjs [FILE.glb] [--port N] [--runtime pelt_runtime.js]

Serves pelt's web viewer (examples/web-viewer) on 127.0.0.1 with three.js from
tools/node_modules (run tools/setup.sh or 'cd tools && npm ci' first).
FILE.glb is served as /model.glb and opened by the page; without it, open or
drop any .glb on the page. --port 0 picks a free port (default 8080).`;
}

async function main(argv) {
  let glb = null;
  let port = 8080;
  let runtime = null;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '-h' || a === '--help') {
      console.log(usage());
      return 0;
    } else if (a === '--port') {
      port = Number(argv[++i]);
      if (!Number.isInteger(port) || port < 0 || port > 65535) {
        console.error(`serve: --port needs a number from 0 to 65535\n\n${usage()}`);
        return 1;
      }
    } else if (a === '--runtime') {
      runtime = argv[++i];
      if (!runtime || !fs.existsSync(runtime)) {
        console.error(`serve: --runtime needs an existing pelt_runtime.js\n\n${usage()}`);
        return 1;
      }
    } else if (a.startsWith('-')) {
      console.error(`serve: unknown option ${a}\n\n${usage()}`);
      return 1;
    } else if (glb === null) {
      glb = a;
    } else {
      console.error(`serve: one .glb at most\n\n${usage()}`);
      return 1;
    }
  }
  if (glb && !fs.existsSync(glb)) {
    console.error(`serve: ${glb} does not exist`);
    return 1;
  }
  if (!fs.existsSync(path.join(threeDir, 'build', 'three.module.js'))) {
    console.error('serve: three.js is missing from tools/node_modules: run tools/setup.sh (or cd tools && npm ci)');
    return 1;
  }
  const { url, runtime: served } = await startServer({ glb, port, runtime });
  console.log(`pelt viewer: ${url}   (Ctrl+C to stop)`);
  console.log(served ? `wrinkle runtime: ${served}` : 'wrinkle runtime: not built (the page shows the baked color map)');
  return null;
}

if (import.meta.url === pathToFileURL(process.argv[1] || '').href) {
  main(process.argv.slice(2)).then(
    (code) => {
      if (code !== null) process.exit(code);
    },
    (err) => {
      console.error(`serve: ${err.message}`);
      process.exit(1);
    },
  );
}
