// A small static server for the Strata browser demo. Node's standard library only.
//
//   node decoder/examples/web/server.mjs [--port 8080] [--host 127.0.0.1] [--throttle BYTES_PER_S]
//        [--wasm PATH] [--stream PATH]
//
// It serves the page (index.html, strata.js, demo.js), three.js from node_modules (after
// `npm ci` here), the wasm32 decoder (/strata_wasm.wasm) and the stream (/mesh.strata). The
// stream is sent in chunks; `/mesh.strata?throttle=N` (or --throttle N, the default for every
// request) paces them at N bytes per second to show the levels arriving. The page passes its
// own `?throttle=` on: http://127.0.0.1:8080/?throttle=4000. Defaults for the paths are what
// `bash .ci/browser` builds: build-cross/wasm32/.../strata_wasm.wasm and build-web/mesh.strata.
// --port 0 picks a free port; the first line printed is "listening on http://HOST:PORT/".
import http from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { fileURLToPath, pathToFileURL } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../../..');
export const defaults = {
  port: 8080,
  host: '127.0.0.1',
  throttle: 0,
  wasm: path.join(root, 'build-cross/wasm32/decoder/examples/wasm/strata_wasm.wasm'),
  stream: path.join(root, 'build-web/mesh.strata'),
};

const types = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.strata': 'application/octet-stream',
};
const pageFiles = new Set(['index.html', 'strata.js', 'demo.js']);
const threeDir = path.join(here, 'node_modules/three');

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// no-cache, not no-store: with no-store, Chromium reports a streamed fetch that reached its end
// as failed (net::ERR_ABORTED; microsoft/playwright#42742), and the test counts failed requests.
async function sendFile(res, file, head = false) {
  let body;
  try {
    body = await readFile(file);
  } catch {
    return notFound(res, `${path.relative(root, file)} is missing`);
  }
  res.writeHead(200, {
    'Content-Type': types[path.extname(file)] || 'application/octet-stream',
    'Content-Length': body.length,
    'Cache-Control': 'no-cache',
  });
  res.end(head ? undefined : body);
}

function notFound(res, why = 'not found') {
  res.writeHead(404, { 'Content-Type': 'text/plain; charset=utf-8' });
  res.end(why + '\n');
}

// The stream, in chunks: unthrottled, 4 KiB at a time; throttled to rate bytes per second,
// a chunk every 50 ms (at least 64 bytes).
async function sendStream(res, file, rate) {
  let body;
  try {
    body = await readFile(file);
  } catch {
    return notFound(res, `${path.relative(root, file)} is missing (bash .ci/browser makes it)`);
  }
  res.writeHead(200, {
    'Content-Type': types['.strata'],
    'Content-Length': body.length,
    'Cache-Control': 'no-cache',
  });
  const chunk = rate > 0 ? Math.max(64, Math.round(rate / 20)) : 4096;
  let closed = false;
  res.on('close', () => { closed = true; });
  for (let off = 0; off < body.length && !closed; off += chunk) {
    const piece = body.subarray(off, off + chunk);
    if (!res.write(piece)) await new Promise((r) => res.once('drain', r));
    if (rate > 0) await sleep((1000 * piece.length) / rate);
  }
  res.end();
}

export function startServer(options = {}) {
  const o = { ...defaults, ...options };
  const server = http.createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    const p = decodeURIComponent(url.pathname);
    const head = req.method === 'HEAD';
    if (req.method !== 'GET' && !head) { res.writeHead(405); return res.end(); }
    if (p === '/' || p === '/index.html') return sendFile(res, path.join(here, 'index.html'), head);
    if (pageFiles.has(p.slice(1))) return sendFile(res, path.join(here, p.slice(1)), head);
    if (p === '/strata_wasm.wasm') return sendFile(res, o.wasm, head);
    if (p === '/mesh.strata') {
      const t = url.searchParams.get('throttle');
      const rate = t === null || t === '' ? o.throttle : Number(t);
      if (!Number.isFinite(rate) || rate < 0) { res.writeHead(400); return res.end('bad throttle\n'); }
      return head ? sendFile(res, o.stream, true) : sendStream(res, o.stream, rate);
    }
    if (p.startsWith('/three/')) {
      const file = path.resolve(threeDir, '.' + p.slice('/three'.length));
      if (!file.startsWith(threeDir + path.sep)) return notFound(res);
      return sendFile(res, file, head);
    }
    return notFound(res);
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(o.port, o.host, () => {
      const { port } = server.address();
      resolve({ server, url: `http://${o.host}:${port}/`, close: () => new Promise((r) => server.close(r)) });
    });
  });
}

function parseArgs(argv) {
  const o = {};
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const val = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--port') o.port = Number(val());
    else if (a === '--host') o.host = val();
    else if (a === '--throttle') o.throttle = Number(val());
    else if (a === '--wasm') o.wasm = path.resolve(val());
    else if (a === '--stream') o.stream = path.resolve(val());
    else if (a === '-h' || a === '--help') {
      console.log('usage: node server.mjs [--port N] [--host H] [--throttle BYTES_PER_S] [--wasm PATH] [--stream PATH]');
      process.exit(0);
    } else throw new Error(`unknown argument ${a}`);
  }
  return o;
}

if (import.meta.url === pathToFileURL(process.argv[1] || '').href) {
  let o;
  try {
    o = { ...defaults, ...parseArgs(process.argv.slice(2)) };
  } catch (e) {
    console.error(e.message);
    process.exit(2);
  }
  for (const [what, file] of [['wasm', o.wasm], ['stream', o.stream]]) {
    try { await stat(file); } catch { console.error(`warning: the ${what} ${file} is missing (bash .ci/browser builds it)`); }
  }
  const { url } = await startServer(o);
  console.log(`listening on ${url}`);
  console.log(`serving ${path.relative(process.cwd(), o.stream) || o.stream}, throttle ${o.throttle || 'off'}` +
    `${o.throttle ? ' bytes/s' : ''}; try ${url}?throttle=4000`);
}
