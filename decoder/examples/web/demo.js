// The browser demo: fetch the .strata stream, push each chunk the ReadableStream reader
// gives into the wasm32 streaming decoder, and draw every level with three.js as it arrives.
// Query: ?throttle=N (bytes per second, passed on to the server), ?stream=URL, ?edges=0,
// ?budget=N (work units decoded per frame, strata_decoder_step_budget; default 20000, 0: a whole
// packet per frame), ?morph=MS (each level grows out of the one before in a geomorph of MS
// milliseconds, from its vertices' parent positions; default 600, 0: no geomorph).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { StrataStreamDecoder } from './strata.js';

const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
const fmt = (n) => n.toLocaleString('en-US');
const status = (text, cls = '') => { $('status').textContent = text; $('status').className = cls; };

// What the page showed, for tests and for the console.
const demo = { levels: [], bytes: 0, done: false, error: null, slices: 0, morphs: 0, morphFrames: 0,
  finalDeviation: null };
window.strataDemo = demo;

// ---- three.js scene --------------------------------------------------------------------
const view = $('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(view.clientWidth, view.clientHeight);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20242b);
const camera = new THREE.PerspectiveCamera(35, view.clientWidth / view.clientHeight, 0.01, 1000);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
scene.add(sun);
scene.add(camera);
camera.add(sun);  // the light follows the camera
sun.position.set(1, 2, 3);

const controls = new OrbitControls(camera, renderer.domElement);
controls.addEventListener('change', () => render());
const render = () => renderer.render(scene, camera);
// The mesh sits right of the overlay: the view window is shifted left.
function frameView() {
  const w = view.clientWidth, h = view.clientHeight;
  camera.aspect = w / h;
  camera.setViewOffset(w, h, -Math.min(140, 0.15 * w), 0, w, h);
  camera.updateProjectionMatrix();
  renderer.setSize(w, h);
}
frameView();
window.addEventListener('resize', () => { frameView(); render(); });

// One BufferGeometry sized for the finest level, updated in place for every level: new
// vertices are appended, so the drawn prefix only grows.
let geometry = null;
function makeGeometry(header) {
  geometry = new THREE.BufferGeometry();
  const pos = new THREE.BufferAttribute(new Float32Array(3 * header.vertices), 3);
  pos.setUsage(THREE.DynamicDrawUsage);
  geometry.setAttribute('position', pos);
  const idx = new THREE.BufferAttribute(new Uint32Array(3 * header.triangles), 1);
  idx.setUsage(THREE.DynamicDrawUsage);
  geometry.setIndex(idx);
  geometry.setDrawRange(0, 0);
  const surface = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
    color: 0xd9a86c, roughness: 0.6, metalness: 0.05, flatShading: true, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }));
  surface.frustumCulled = false;
  scene.add(surface);
  if (params.get('edges') !== '0') {
    const edges = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({
      color: 0x202020, wireframe: true, transparent: true, opacity: 0.35 }));
    edges.frustumCulled = false;
    scene.add(edges);
  }
}

function setPositions(values) {
  const pos = geometry.getAttribute('position');
  pos.array.set(values);
  pos.clearUpdateRanges();
  pos.addUpdateRange(0, values.length);
  pos.needsUpdate = true;
}

// The geomorph: a level is first drawn with every vertex at its parent (its place in the level
// before: the coarse surface), then blended to its own positions over morphMs. A level that
// arrives during a blend starts its older vertices where they are drawn (vertices only append:
// the older ones keep their indices), its new ones at their parents.
const morphMs = Math.max(0, Number(params.get('morph') ?? 600));
const morph = { from: null, to: null, start: 0, blend: null, shown: null, running: false, done: null,
  finished: Promise.resolve() };
function morphFrame(now) {
  const t = Math.min(1, (now - morph.start) / morphMs);
  const s = t * t * (3 - 2 * t);  // smoothstep
  const a = morph.from, b = morph.to, out = morph.blend;
  for (let i = 0; i < b.length; i++) out[i] = a[i] + (b[i] - a[i]) * s;
  morph.shown = t < 1 ? out : b;
  setPositions(morph.shown);
  render();
  demo.morphFrames++;
  if (t < 1) requestAnimationFrame(morphFrame);
  else { morph.running = false; morph.done(); }
}
function startMorph(lv) {
  const from = Float32Array.from(lv.parents);
  if (morph.running) from.set(morph.shown.subarray(0, Math.min(morph.shown.length, from.length)));
  morph.from = from;
  morph.to = Float32Array.from(lv.positions);
  morph.blend = new Float32Array(morph.to.length);
  morph.start = performance.now();
  demo.morphs++;
  morph.shown = morph.from;
  setPositions(morph.from);
  if (!morph.running) {
    morph.running = true;
    morph.finished = new Promise((r) => { morph.done = r; });
    requestAnimationFrame(morphFrame);
  }
}

function updateGeometry(lv) {
  if (morphMs > 0 && lv.level > 0) startMorph(lv);
  else setPositions(lv.positions);
  geometry.index.array.set(lv.indices);
  geometry.index.clearUpdateRanges();
  geometry.index.addUpdateRange(0, lv.indices.length);
  geometry.index.needsUpdate = true;
  geometry.setDrawRange(0, lv.indices.length);
}

// Frames the first level: every level has about the same extent.
function fitCamera(lv) {
  const box = new THREE.Box3();
  const p = new THREE.Vector3();
  for (let i = 0; i < lv.vertices; i++) box.expandByPoint(p.fromArray(lv.positions, 3 * i));
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
  const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 0.85;
  camera.position.copy(center).add(new THREE.Vector3(0.45, 0.75, 1).normalize().multiplyScalar(dist));
  camera.near = dist / 100;
  camera.far = dist * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
}

const frame = () => new Promise((r) => requestAnimationFrame(() => r()));

function show(lv, header) {
  if (!geometry) makeGeometry(header);
  updateGeometry(lv);
  if (lv.level === 0 || demo.levels.length === 0) fitCamera(lv);
  render();
  $('level').textContent = String(lv.level);
  $('level-count').textContent = String(lv.levelCount);
  $('triangles').textContent = String(lv.triangles);
  $('vertices').textContent = String(lv.vertices);
  const li = document.createElement('li');
  li.textContent = `level ${lv.level}: ${fmt(lv.triangles)} triangles after ${fmt(lv.bytesConsumed)} bytes`;
  $('log').appendChild(li);
  demo.levels.push({ level: lv.level, triangles: lv.triangles, vertices: lv.vertices,
    bytesConsumed: lv.bytesConsumed, bytesReceived: lv.bytesReceived });
  if (lv.finest) status('finest', 'finest');
}

async function main() {
  const dec = await StrataStreamDecoder.load(fetch('strata_wasm.wasm'));
  dec.budget = Number(params.get('budget') ?? 20000);
  const throttle = params.get('throttle');
  const streamUrl = new URL(params.get('stream') || 'mesh.strata', location.href);
  if (throttle !== null && !streamUrl.searchParams.has('throttle')) streamUrl.searchParams.set('throttle', throttle);
  const res = await fetch(streamUrl, { cache: 'no-cache' });
  if (!res.ok) throw new Error(`${streamUrl.pathname}: HTTP ${res.status}`);
  const total = res.headers.get('Content-Length');
  if (total) $('total-bytes').textContent = total;
  status('streaming');
  const reader = res.body.getReader();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    demo.bytes += value.length;
    $('bytes').textContent = String(demo.bytes);
    for (const lv of dec.push(value)) {
      if (lv === null) {  // a slice of a large level: keep the page responsive
        demo.slices++;
        await frame();
        continue;
      }
      show(lv, dec.header);
      await frame();  // let the browser paint this level before decoding the next
    }
  }
  dec.finish();
  await morph.finished;  // the finest level, fully blended in
  if (geometry) {  // how far the drawn positions are from the finest level's own (0: exactly there)
    const drawn = geometry.getAttribute('position').array;
    const want = morphMs > 0 && morph.to ? morph.to : drawn;
    let d = 0;
    for (let i = 0; i < want.length; i++) d = Math.max(d, Math.abs(drawn[i] - want[i]));
    demo.finalDeviation = d;
  }
  demo.done = true;
}

main().catch((e) => {
  console.error(e);
  demo.error = String(e && e.message || e);
  status(`error: ${demo.error}`, 'error');
});
