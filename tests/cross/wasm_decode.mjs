// The wasm32 decoder (decoder/examples/wasm) against the host decoder, in node with the plain
// WebAssembly API. Every reference comes from the host tools at test time:
//   node tests/cross/wasm_decode.mjs strata_wasm.wasm MESH.strata INFO.json FULL.ply LEVEL0.ply
// INFO.json: `strata info MESH.strata --json`; FULL.ply, LEVEL0.ply: `strata decode MESH.strata`
// without and with --level 0 (binary PLY).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { readPly, digest } from './ply_reference.mjs';

const [wasmPath, streamPath, infoPath, fullPly, level0Ply] = process.argv.slice(2);
if (!level0Ply) {
  console.error('usage: node wasm_decode.mjs WASM STREAM INFO.json FULL.ply LEVEL0.ply');
  process.exit(2);
}
const stream = readFileSync(streamPath);
const info = JSON.parse(readFileSync(infoPath, 'utf8'));
const module = new WebAssembly.Module(readFileSync(wasmPath));
const x = new WebAssembly.Instance(module, {}).exports;

// The word order of strata_wasm_result (decoder/examples/wasm/strata_wasm.c).
const R = { STATUS: 0, VERTICES: 1, TRIANGLES: 2, HEADER_VERTICES: 3, HEADER_TRIANGLES: 4, LEVEL: 5,
  LEVEL_COUNT: 6, POSITIONS: 7, INDICES: 8, WORKSPACE_BYTES: 9, BYTES_USED: 10, WORDS: 11 };

function statusName(s) {
  const mem = new Uint8Array(x.memory.buffer);
  let p = x.strata_wasm_status_name(s), name = '';
  while (mem[p]) name += String.fromCharCode(mem[p++]);
  return name;
}

// Copies bytes into the module and decodes them; returns the result words and copies of the mesh.
function decode(bytes, maxLevel = 0xFFFFFFFF) {
  x.strata_wasm_reset();
  const p = x.strata_wasm_alloc(bytes.length);
  assert.notEqual(p, 0, 'strata_wasm_alloc failed');
  new Uint8Array(x.memory.buffer, p, bytes.length).set(bytes);
  const s = x.strata_wasm_decode(p, bytes.length, maxLevel >>> 0);
  const r = Array.from(new Uint32Array(x.memory.buffer, x.strata_wasm_result(), R.WORDS));
  r[R.STATUS] |= 0;  // signed
  assert.equal(r[R.STATUS], s);
  if (s !== 0) return { r, name: statusName(s) };
  const positions = new Float32Array(x.memory.buffer, r[R.POSITIONS], 3 * r[R.VERTICES]).slice();
  const indices = new Uint32Array(x.memory.buffer, r[R.INDICES], 3 * r[R.TRIANGLES]).slice();
  return { r, name: statusName(s), positions, indices };
}

// Exact equality, bit for bit (float32 compared through its bits).
function assertSameMesh(got, ref, what) {
  assert.equal(got.positions.length, ref.positions.length, `${what}: vertex count`);
  assert.equal(got.indices.length, ref.indices.length, `${what}: triangle count`);
  const a = new Uint32Array(got.positions.buffer), b = new Uint32Array(ref.positions.buffer);
  for (let i = 0; i < a.length; i++)
    if (a[i] !== b[i]) assert.fail(`${what}: coordinate ${i} is ${got.positions[i]}, the host decoded ${ref.positions[i]}`);
  for (let i = 0; i < got.indices.length; i++)
    if (got.indices[i] !== ref.indices[i]) assert.fail(`${what}: index ${i} is ${got.indices[i]}, the host decoded ${ref.indices[i]}`);
  assert.equal(digest(got.positions, got.indices), digest(ref.positions, ref.indices));
}

test('the module imports nothing and exports its memory and the wrapper', () => {
  assert.deepEqual(WebAssembly.Module.imports(module), []);
  const names = WebAssembly.Module.exports(module).map((e) => e.name);
  for (const n of ['memory', 'strata_wasm_alloc', 'strata_wasm_reset', 'strata_wasm_decode', 'strata_wasm_result'])
    assert.ok(names.includes(n), `missing export ${n}`);
  assert.equal(x.strata_wasm_result_words(), R.WORDS);
});

test('the whole stream decodes to the header counts and to the host decoder output', () => {
  const d = decode(stream);
  assert.equal(d.name, 'STRATA_OK');
  const r = d.r;
  assert.equal(r[R.HEADER_VERTICES], info.vertices);
  assert.equal(r[R.HEADER_TRIANGLES], info.triangles);
  assert.equal(r[R.VERTICES], r[R.HEADER_VERTICES]);
  assert.equal(r[R.TRIANGLES], r[R.HEADER_TRIANGLES]);
  assert.equal(r[R.LEVEL_COUNT], info.levels.length);
  assert.equal(r[R.LEVEL], info.levels.length - 1);
  assert.equal(r[R.WORKSPACE_BYTES], info.workspace_bytes);
  assert.equal(r[R.BYTES_USED], info.bytes);
  for (let i = 0; i < d.indices.length; i++)
    assert.ok(d.indices[i] < r[R.VERTICES], `index ${i} = ${d.indices[i]} is out of range`);
  assertSameMesh(d, readPly(fullPly), 'finest level');
});

test('level 0 decodes to the host decoder output for --level 0', () => {
  const d = decode(stream, 0);
  assert.equal(d.name, 'STRATA_OK');
  assert.equal(d.r[R.LEVEL], 0);
  assert.equal(d.r[R.VERTICES], info.levels[0].vertices);
  assert.equal(d.r[R.TRIANGLES], info.levels[0].triangles);
  assertSameMesh(d, readPly(level0Ply), 'level 0');
});

test('a prefix of the stream gives the finest level it completes', () => {
  for (const lv of info.levels) {
    const d = decode(stream.subarray(0, lv.bytes));
    assert.equal(d.name, 'STRATA_OK', `prefix of ${lv.bytes} bytes`);
    assert.equal(d.r[R.LEVEL], lv.level);
    assert.equal(d.r[R.VERTICES], lv.vertices);
    assert.equal(d.r[R.TRIANGLES], lv.triangles);
  }
});

test('bytes that are not a stream, and a damaged stream, give an error status', () => {
  const notStream = decode(readFileSync(infoPath));
  assert.equal(notStream.name, 'STRATA_E_MAGIC');
  const damaged = Buffer.from(stream);
  damaged[damaged.length - 5] ^= 0x40;  // inside the last packet's payload
  const d = decode(damaged);
  assert.ok(d.r[R.STATUS] < 0, `a damaged stream decoded with ${d.name}`);
  assert.match(d.name, /^STRATA_E_/);
});
