// Reads the binary PLY that the host `strata decode` writes and prints the reference the cross
// builds check against, as JSON: vertex and triangle counts and the FNV-1a digest of the
// positions (little-endian float32 bits) and the indices (little-endian uint32), the digest
// decoder/examples/bare_metal/main.c computes.
//   node tests/cross/ply_reference.mjs MESH.ply
import { readFileSync } from 'node:fs';

export function readPly(path) {
  const buf = readFileSync(path);
  const end = buf.indexOf('end_header\n');
  if (end < 0) throw new Error(`${path}: no end_header`);
  const header = buf.subarray(0, end).toString('latin1').split('\n');
  if (!header.includes('format binary_little_endian 1.0'))
    throw new Error(`${path}: not a binary little-endian PLY (decode without --ascii)`);
  let nv = -1, nt = -1, props = 0, current = '';
  for (const line of header) {
    const t = line.trim().split(/\s+/);
    if (t[0] === 'element') { current = t[1]; if (current === 'vertex') nv = +t[2]; if (current === 'face') nt = +t[2]; }
    if (t[0] === 'property' && current === 'vertex') props++;
  }
  if (nv < 0 || nt < 0) throw new Error(`${path}: no vertex or face element`);
  if (props !== 3) throw new Error(`${path}: expected x, y, z only, got ${props} vertex properties`);
  const body = buf.subarray(end + 'end_header\n'.length);
  const view = new DataView(body.buffer, body.byteOffset, body.byteLength);
  const positions = new Float32Array(3 * nv);
  let o = 0;
  for (let i = 0; i < 3 * nv; i++, o += 4) positions[i] = view.getFloat32(o, true);
  const indices = new Uint32Array(3 * nt);
  for (let t = 0; t < nt; t++) {
    const n = view.getUint8(o); o += 1;
    if (n !== 3) throw new Error(`${path}: face ${t} has ${n} corners`);
    for (let k = 0; k < 3; k++, o += 4) indices[3 * t + k] = view.getUint32(o, true);
  }
  if (o !== body.byteLength) throw new Error(`${path}: ${body.byteLength - o} trailing bytes`);
  return { positions, indices };
}

export function digest(positions, indices) {
  let h = 2166136261;
  const eat = (bytes) => { for (const b of bytes) h = Math.imul(h ^ b, 16777619) >>> 0; };
  eat(new Uint8Array(new Float32Array(positions).buffer));  // the host is little-endian
  eat(new Uint8Array(new Uint32Array(indices).buffer));
  return h >>> 0;
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const { positions, indices } = readPly(process.argv[2]);
  const d = digest(positions, indices);
  console.log(JSON.stringify({ vertices: positions.length / 3, triangles: indices.length / 3,
    digest: '0x' + d.toString(16).padStart(8, '0') }));
}
