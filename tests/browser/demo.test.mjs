// The browser demo (decoder/examples/web/) end to end, in Debian's chromium through
// playwright-core: the page fetches the stream from the demo server, feeds the wasm32
// streaming decoder chunk by chunk and draws each level with three.js (WebGL on SwiftShader).
//
//   node tests/browser/demo.test.mjs --info INFO.json [--wasm PATH] [--stream PATH]
//        [--out DIR] [--throttle BYTES_PER_S] [--chromium PATH] [--screenshot PATH]
//
// INFO.json is `strata info MESH.strata --json` from the host tool: the reference for the
// level sequence and the triangle count. Needs `npm ci` in decoder/examples/web first.
// Plain node, no test framework: prints what it checked, exits 1 on a failure.
import { readFileSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const webDir = path.join(root, 'decoder/examples/web');
const { startServer, defaults } = await import(path.join(webDir, 'server.mjs'));
const { StrataStreamDecoder } = await import(path.join(webDir, 'strata.js'));

const opt = { wasm: defaults.wasm, stream: defaults.stream, info: null, out: path.join(root, 'build-web'),
  throttle: 8000, chromium: '/usr/bin/chromium', screenshot: null };
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i += 2) {
  const k = argv[i].replace(/^--/, '');
  if (!(k in opt) || i + 1 >= argv.length) { console.error(`bad argument ${argv[i]}`); process.exit(2); }
  opt[k] = k === 'throttle' ? Number(argv[i + 1]) : argv[i + 1];
}
if (!opt.info) { console.error('usage: node demo.test.mjs --info INFO.json [--wasm W] [--stream S] [--out DIR]'); process.exit(2); }
mkdirSync(opt.out, { recursive: true });
const shot = opt.screenshot || path.join(opt.out, 'demo.png');

const t0 = Date.now();
const elapsed = () => `${((Date.now() - t0) / 1000).toFixed(1)} s`;
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

const info = JSON.parse(readFileSync(opt.info, 'utf8'));
const stream = readFileSync(opt.stream);
const expected = info.levels.map((l, i) => ({ level: i, triangles: l.triangles, vertices: l.vertices, bytes: l.bytes }));
const last = expected.length - 1;
console.log(`stream ${path.relative(root, opt.stream)}: ${stream.length} bytes, ${info.triangles} triangles, ${expected.length} levels`);

// ---- 1. the same streaming wrapper in node: every chunking gives the host's levels ------
for (const chunk of [1, 13, 1000, stream.length]) {
  const dec = await StrataStreamDecoder.load(readFileSync(opt.wasm), 512);
  const got = [];
  for (let o = 0; o < stream.length; o += chunk)
    for (const lv of dec.push(stream.subarray(o, o + chunk)))
      got.push({ level: lv.level, triangles: lv.triangles, vertices: lv.vertices, bytes: lv.bytesConsumed });
  dec.finish();
  check(same(got, expected), `node, ${chunk}-byte chunks: levels, counts and byte offsets are strata info's`);
}
// A work budget per step (dec.budget): the levels are the same, and the large ones come in slices.
for (const budget of [1, 200, 20000]) {
  const dec = await StrataStreamDecoder.load(readFileSync(opt.wasm), 512);
  dec.budget = budget;
  const got = [];
  let slices = 0;
  for (let o = 0; o < stream.length; o += 1000)
    for (const lv of dec.push(stream.subarray(o, o + 1000))) {
      if (lv === null) { slices++; continue; }
      got.push({ level: lv.level, triangles: lv.triangles, vertices: lv.vertices, bytes: lv.bytesConsumed });
    }
  dec.finish();
  // (this stream is small: 20,000 units hold any of its packets, 200 do not, 1 makes thousands of slices)
  const least = budget === 1 ? 1000 : budget === 200 ? 1 : 0;
  check(same(got, expected) && slices >= least,
    `node, budget ${budget}: the same levels, decoded in ${slices} slices besides them (at least ${least})`);
}

// Geomorph parents (the level's `parents`): level 0's are its positions; on every later level
// each older vertex starts where the level before had it, and every start is finite.
{
  const dec = await StrataStreamDecoder.load(readFileSync(opt.wasm), 512);
  let prev = null, ok = true, moved = 0, born = 0, levels = 0;
  for (let o = 0; o < stream.length; o += 1000)
    for (const lv of dec.push(stream.subarray(o, o + 1000))) {
      const par = lv.parents, pos = lv.positions;
      levels++;
      if (!par.every(Number.isFinite)) ok = false;
      if (!prev) {
        if (!same(Array.from(par), Array.from(pos))) ok = false;
      } else {
        for (let i = 0; i < prev.length; i++) if (par[i] !== prev[i]) ok = false;
        for (let i = 0; i < prev.length; i++) if (pos[i] !== prev[i]) { moved++; break; }
        for (let i = prev.length; i < pos.length; i++) if (par[i] !== pos[i]) { born++; break; }
      }
      prev = Float32Array.from(pos);
    }
  dec.finish();
  check(ok && levels === expected.length && born > 0,
    `node: geomorph parents of ${levels} levels: level 0's are its positions, older vertices start where the level before had them, ` +
    `new ones away from their place on ${born} levels (old ones moved on ${moved})`);
}

// ---- 2. the page in chromium ------------------------------------------------------------
const require = createRequire(path.join(webDir, 'package.json'));
const { chromium } = require('playwright-core');
const server = await startServer({ port: 0, wasm: opt.wasm, stream: opt.stream });
const args = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'];
if (process.getuid && process.getuid() === 0) args.push('--no-sandbox');
const browser = await chromium.launch({ executablePath: opt.chromium, headless: true, args });
const problems = [];
try {
  const page = await browser.newPage({ viewport: { width: 800, height: 500 } });
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText} at ${elapsed()}`));
  // Records every value #level shows, with #triangles and #bytes at that moment.
  await page.addInitScript(() => {
    window.__shown = [];
    new MutationObserver(() => {
      const el = document.getElementById('level');
      if (!el || el.textContent === '-') return;
      const s = window.__shown, level = Number(el.textContent);
      if (s.length && s[s.length - 1].level === level) return;
      s.push({ level, triangles: Number(document.getElementById('triangles').textContent),
        bytes: Number(document.getElementById('bytes').textContent) });
    }).observe(document, { subtree: true, childList: true, characterData: true });
  });
  const url = `${server.url}?throttle=${opt.throttle}&budget=500`;  // a budget small enough to slice this stream's levels
  await page.goto(url);
  // A picture mid-stream (not checked: the level it catches depends on timing).
  const midShot = shot.replace(/\.png$/, '') + '-mid.png';
  const mid = Math.floor(last / 2);
  await page.waitForFunction((m) => Number(document.getElementById('level')?.textContent) >= m, mid, { timeout: 60000 });
  await page.screenshot({ path: midShot });
  console.log(`mid-stream screenshot, taken once #level reached ${mid}: ${path.relative(process.cwd(), midShot)}`);
  await page.waitForFunction(() => {
    const s = document.getElementById('status')?.textContent || '';
    return s === 'finest' || s.startsWith('error');
  }, null, { timeout: 60000 });
  await page.waitForFunction(() => window.strataDemo && (window.strataDemo.done || window.strataDemo.error), null, { timeout: 10000 });
  const ui = await page.evaluate(() => ({
    status: document.getElementById('status').textContent,
    level: document.getElementById('level').textContent,
    levelCount: document.getElementById('level-count').textContent,
    triangles: document.getElementById('triangles').textContent,
    bytes: document.getElementById('bytes').textContent,
    shown: window.__shown,
    demo: window.strataDemo,
  }));
  console.log(`page ${url}: finished at ${elapsed()}`);
  console.log(`#level sequence: ${ui.shown.map((s) => s.level).join(' ')}`);
  console.log(`#bytes when each level was shown: ${ui.shown.map((s) => s.bytes).join(' ')}`);
  check(ui.status === 'finest', `#status says "finest" (it says "${ui.status}")`);
  check(Number(ui.triangles) === info.triangles, `#triangles ${ui.triangles} is the stream's ${info.triangles}`);
  check(Number(ui.level) === last && Number(ui.levelCount) === expected.length,
    `#level ${ui.level} of ${ui.levelCount} is the last level, ${last} of ${expected.length}`);
  check(Number(ui.bytes) === stream.length, `#bytes ${ui.bytes} is the stream's size, ${stream.length}`);
  check(same(ui.shown.map((s) => s.level), expected.map((l) => l.level)),
    `every level was shown, in order (${ui.shown.length} of ${expected.length})`);
  check(ui.shown.length >= 3 && ui.shown.slice(1, -1).every((s) => s.triangles > 0 && s.triangles < info.triangles),
    'intermediate levels were shown, with fewer triangles than the finest');
  check(same(ui.shown.map((s) => s.triangles), expected.map((l) => l.triangles)),
    "#triangles of each level shown is strata info's");
  const early = ui.shown.filter((s) => s.bytes < stream.length);
  check(early.length >= 2 && ui.shown[0].bytes < stream.length / 2,
    `levels were shown while the stream was still arriving (${early.length} before the last byte; level 0 at ${ui.shown[0].bytes} bytes)`);
  check(ui.shown.every((s, i) => s.bytes >= expected[i].bytes),
    'no level was shown before the bytes it needs had arrived');
  check(same(ui.demo.levels.map((l) => l.bytesConsumed), expected.map((l) => l.bytes)),
    "the decoder reached each level at strata info's byte offset");
  check(ui.demo.slices > 0, `the page decoded the large levels in slices, a frame each (${ui.demo.slices} slices)`);
  check(ui.demo.morphs === last && ui.demo.morphFrames > last,
    `every level after the first grew out of the one before in a geomorph (${ui.demo.morphs} geomorphs, ${ui.demo.morphFrames} frames)`);
  check(ui.demo.finalDeviation === 0, `the last geomorph ended on the finest level's positions (largest difference ${ui.demo.finalDeviation})`);

  // Is the mesh drawn? Count the canvas pixels that are not the background.
  const px = await page.evaluate(() => {
    const gl = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = gl.width; c.height = gl.height;
    const g = c.getContext('2d');
    g.drawImage(gl, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let fg = 0, colors = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0x20) + Math.abs(d[i + 1] - 0x24) + Math.abs(d[i + 2] - 0x2b) > 24) fg++;
      if (i % 64 === 0) colors.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
    }
    const w = document.createElement('canvas').getContext('webgl2');
    const ext = w && w.getExtension('WEBGL_debug_renderer_info');
    const r = w ? w.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : w.RENDERER) : 'no WebGL 2';
    return { fg, total: d.length / 4, colors: colors.size, renderer: String(r) };
  });
  console.log(`WebGL renderer: ${px.renderer}`);
  check(px.fg > 0.05 * px.total && px.colors > 20,
    `the mesh is drawn: ${(100 * px.fg / px.total).toFixed(1)}% of the canvas is not background, ${px.colors} shades`);
  await page.screenshot({ path: shot });
  console.log(`screenshot: ${path.relative(process.cwd(), shot)}`);
} finally {
  await browser.close();
  await server.close();
}
for (const p of problems) console.log(`FAIL ${p}`);
failures += problems.length;
console.log(failures ? `${failures} check(s) failed (${elapsed()})` : `browser demo: all checks passed (${elapsed()})`);
process.exit(failures ? 1 : 0);
