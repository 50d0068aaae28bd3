// The page of the supervisor's web view (web_view.cc): three.js from Debian's libjs-three, served by
// the program itself; no network resources.
namespace s2g::cli {

extern const char* const kWebViewPage;
const char* const kWebViewPage = R"PAGE(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>s2g supervise</title>
<style>
body { margin: 0; font: 14px sans-serif; display: flex; height: 100vh; overflow: hidden; }
#view { flex: 1; position: relative; min-width: 0; }
#view canvas { display: block; cursor: crosshair; }
#panel { width: 360px; padding: 8px 12px; overflow-y: auto; border-left: 1px solid #bbb; background: #f6f6f6; }
h3, h4 { margin: 10px 0 4px; }
ol { margin: 4px 0; padding-left: 22px; }
.error { color: #b00; }
.ok { color: #060; }
#refs label { display: block; margin: 3px 0; }
</style>
<script src="/three.min.js"></script>
<script src="/OrbitControls.js"></script>
</head><body>
<div id="view"></div>
<div id="panel">
<h3>s2g supervise</h3>
<div id="scan">loading the scan&hellip;</div>
<p>Colour by <select id="colour"><option value="height">height</option><option value="view">view</option></select>
&nbsp;drag: rotate, wheel: zoom, right drag: pan</p>
<h4>Seeds (click scan points)</h4>
<ol id="seeds"></ol>
<button id="undo">undo seed</button> <button id="clear">clear seeds</button>
<h4>Operation</h4>
<select id="op">
<option value="plane">plane</option><option value="cylinder">cylinder</option><option value="random_surface">random_surface</option><option value="intersect">intersect</option>
<option value="corner">corner</option><option value="cylinder_on_plane">cylinder_on_plane</option><option value="box_from_planes">box_from_planes</option>
</select>
id <input id="opid" size="14">
<div id="refs"></div>
<p id="hint"></p>
<button id="run">run</button>
<p id="status"></p>
<h4>Modelled</h4>
<ol id="steps"></ol>
<button id="save">save</button> <button id="quit">quit server</button>
<p id="saved"></p>
</div>
<script>
'use strict';
const S = window.s2g = {ready: false, seeds: () => seeds.map(p => p.slice())};
// What each operation takes: a hint about its seeds and its references to earlier operations.
const OPS = {
  plane: {hint: 'one seed, or three or more on the plane', refs: []},
  cylinder: {hint: 'one seed, or four: two along the axis, then two around it', refs: []},
  random_surface: {hint: 'two or more seeds spanning its region (their box, grown by 5 cm), seen along the plane\'s normal or the view',
                   refs: [['plane', 'plane', true]]},
  intersect: {hint: 'two planes', refs: [['plane', 'plane'], ['plane', 'plane']]},
  corner: {hint: 'three planes', refs: [['plane', 'plane'], ['plane', 'plane'], ['plane', 'plane']]},
  cylinder_on_plane: {hint: 'a cylinder and the plane it stands on', refs: [['cylinder', 'cylinder'], ['plane', 'plane']]},
  box_from_planes: {hint: 'three adjacent planes', refs: [['plane', 'plane'], ['plane', 'plane'], ['plane', 'plane']]},
};
const $ = id => document.getElementById(id);
const view = $('view');
const renderer = new THREE.WebGLRenderer({antialias: true});
renderer.setSize(view.clientWidth, view.clientHeight);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1e2226);
const camera = new THREE.PerspectiveCamera(50, view.clientWidth / view.clientHeight, 0.01, 100);
camera.up.set(0, 0, 1);
scene.add(new THREE.AmbientLight(0xffffff, 0.55));
const headlight = new THREE.DirectionalLight(0xffffff, 0.6);
camera.add(headlight);
scene.add(camera);
const controls = new THREE.OrbitControls(camera, renderer.domElement);
const render = () => renderer.render(scene, camera);
controls.addEventListener('change', render);
window.addEventListener('resize', () => {
  renderer.setSize(view.clientWidth, view.clientHeight);
  camera.aspect = view.clientWidth / view.clientHeight;
  camera.updateProjectionMatrix();
  render();
});

let points = null, xyz = null, views = null, zmin = 0, zmax = 1, markerSize = 0.01;
let seeds = [], kept = [];
const seedGroup = new THREE.Group(), objectGroup = new THREE.Group();
scene.add(seedGroup, objectGroup);
const PALETTE = [0xe6194b, 0x3cb44b, 0x4363d8, 0xf58231, 0x911eb4, 0x42d4f4, 0xf032e6, 0xbfef45, 0xfabed4, 0x469990];
const VIEW_COLOURS = [0xd9d9d9, 0xfdd49e, 0x9ecae1, 0xc7e9c0];  // pale, apart from the models' colours

function colour(by) {
  const c = points.geometry.attributes.color, col = new THREE.Color();
  for (let i = 0; i < xyz.length / 3; ++i) {
    if (by === 'view') col.setHex(VIEW_COLOURS[views[i] % VIEW_COLOURS.length]);
    else col.setHSL(0.66 * (1 - Math.min(1, Math.max(0, (xyz[3 * i + 2] - zmin) / (zmax - zmin || 1)))), 0.85, 0.5);
    c.setXYZ(i, col.r, col.g, col.b);
  }
  c.needsUpdate = true;
  render();
}

// Canvas pixel coordinates (CSS pixels from its top-left corner) of a world point.
S.project = p => {
  camera.updateMatrixWorld();
  const v = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
  return [(v.x + 1) / 2 * renderer.domElement.clientWidth, (1 - v.y) / 2 * renderer.domElement.clientHeight];
};

// The scan point under canvas pixel (px, py): of the points within 6 pixels, those on the surface
// nearest the camera (within 2 cm of the nearest), and of them the one nearest the pixel.
function pick(px, py) {
  camera.updateMatrixWorld();
  const m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).elements;
  const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight, r2 = 36;
  const near = [];
  for (let i = 0; i < xyz.length / 3; ++i) {
    const x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (cw <= camera.near) continue;
    const dx = ((m[0] * x + m[4] * y + m[8] * z + m[12]) / cw + 1) / 2 * w - px;
    const dy = (1 - (m[1] * x + m[5] * y + m[9] * z + m[13]) / cw) / 2 * h - py;
    if (dx * dx + dy * dy <= r2) near.push([i, dx * dx + dy * dy, cw]);
  }
  if (!near.length) return -1;
  const front = Math.min(...near.map(n => n[2]));
  let best = null;
  for (const n of near) if (n[2] <= front + 0.02 && (!best || n[1] < best[1])) best = n;
  return best[0];
}

function showSeeds() {
  seedGroup.children.slice().forEach(c => seedGroup.remove(c));
  const list = $('seeds');
  list.innerHTML = '';
  seeds.forEach(p => {
    const m = new THREE.Mesh(new THREE.SphereBufferGeometry(markerSize, 12, 8), new THREE.MeshBasicMaterial({color: 0xffff00}));
    m.position.set(p[0], p[1], p[2]);
    seedGroup.add(m);
    const li = document.createElement('li');
    li.textContent = '(' + p.map(v => v.toFixed(3)).join(', ') + ') m';
    list.appendChild(li);
  });
  render();
}

let down = null;
renderer.domElement.addEventListener('pointerdown', e => { down = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('click', e => {
  if (!S.ready || !down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag rotates
  const rect = renderer.domElement.getBoundingClientRect();
  const i = pick(e.clientX - rect.left, e.clientY - rect.top);
  if (i < 0) return;
  seeds.push([xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]]);
  showSeeds();
});
$('undo').onclick = () => { seeds.pop(); showSeeds(); };
$('clear').onclick = () => { seeds = []; showSeeds(); };
$('colour').onchange = () => colour($('colour').value);

function setOp() {
  const op = $('op').value, spec = OPS[op];
  $('hint').textContent = op + ': ' + spec.hint;
  const count = kept.filter(s => s.op === op).length;
  $('opid').value = op + '_' + (count + 1);
  const refs = $('refs');
  refs.innerHTML = '';
  spec.refs.forEach(([kind, label, optional], k) => {
    const l = document.createElement('label'), sel = document.createElement('select');
    l.textContent = label + ' ';
    if (optional) sel.add(new Option('(the view direction)', ''));
    kept.filter(s => s.op === kind).forEach(s => sel.add(new Option(s.id, s.id)));
    const nth = spec.refs.slice(0, k).filter(r => r[0] === kind).length;  // the n-th slot of its kind: the n-th id
    if (sel.options.length > nth && !optional) sel.selectedIndex = nth;
    l.appendChild(sel);
    refs.appendChild(l);
  });
}
$('op').onchange = setOp;

async function post(path, body) {
  const r = await fetch(path, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
  return r.json();
}
function say(id, text, ok) { $(id).textContent = text; $(id).className = ok ? 'ok' : 'error'; }

function showObjects(objects) {
  objectGroup.children.slice().forEach(c => objectGroup.remove(c));
  objects.forEach((o, k) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(o.mesh.vertices), 3));
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(o.mesh.faces), 1));
    g.computeVertexNormals();
    objectGroup.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial(
        {color: PALETTE[k % PALETTE.length], transparent: true, opacity: 0.5, side: THREE.DoubleSide})));
  });
  render();
}

$('run').onclick = async () => {
  const op = $('op').value, body = {op, id: $('opid').value.trim(), refs: []};
  if (OPS[op].refs.length === 0 || op === 'random_surface') body.seeds = seeds;
  for (const sel of $('refs').querySelectorAll('select')) if (sel.value) body.refs.push(sel.value);
  if (op === 'random_surface' && !body.refs.length)
    body.normal = camera.position.clone().sub(controls.target).normalize().toArray();
  say('status', 'running ' + op + ' \'' + body.id + '\'\u2026', true);
  try {
    const r = await post('/op', body);
    if (!r.ok) return say('status', op + ' \'' + body.id + '\' failed: ' + r.message, false);
    say('status', r.step.op + ' \'' + r.step.id + '\': ' + r.step.summary, true);
    kept = r.steps;
    $('steps').innerHTML = '';
    kept.forEach(s => {
      const li = document.createElement('li');
      li.textContent = s.op + ' \'' + s.id + '\': ' + s.summary + (s.points ? ', ' + s.points + ' points, rms ' + s.rms_mm.toFixed(1) + ' mm' : '');
      $('steps').appendChild(li);
    });
    showObjects(r.objects);
    seeds = [];
    showSeeds();
    setOp();
  } catch (e) {
    say('status', 'the server did not answer: ' + e, false);
  }
};
$('save').onclick = async () => {
  const r = await post('/save', {});
  say('saved', r.ok ? 'saved ' + r.operations + ' operation(s) to ' + r.path : 'not saved: ' + r.message, r.ok);
};
$('quit').onclick = () => fetch('/quit').then(() => say('saved', 'the server stopped', true));

(async () => {
  const info = await (await fetch('/info.json')).json();
  const a = new Float32Array(await (await fetch('/points.bin')).arrayBuffer());
  const n = a.length / 4, lo = new THREE.Vector3(Infinity, Infinity, Infinity), hi = lo.clone().negate();
  xyz = new Float32Array(3 * n);
  views = new Uint32Array(n);
  const centre = new THREE.Vector3();
  for (let i = 0; i < n; ++i) {
    const p = new THREE.Vector3(a[4 * i], a[4 * i + 1], a[4 * i + 2]);
    p.toArray(xyz, 3 * i);
    views[i] = a[4 * i + 3];
    lo.min(p), hi.max(p), centre.add(p);
  }
  centre.divideScalar(n);
  zmin = lo.z, zmax = hi.z;
  const extent = hi.distanceTo(lo);
  markerSize = 0.006 * extent;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
  g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
  points = new THREE.Points(g, new THREE.PointsMaterial({size: 2, sizeAttenuation: false, vertexColors: THREE.VertexColors}));
  scene.add(points);
  // Start at the sensor (everything it saw faces it), or off the cloud's corner when it has no pose.
  const eye = new THREE.Vector3().fromArray(info.viewpoint);
  camera.position.copy(eye.lengthSq() > 0 ? eye : centre.clone().add(new THREE.Vector3(1, 1, 1).multiplyScalar(extent)));
  camera.near = extent * 1e-3, camera.far = extent * 10;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
  $('colour').value = 'height';
  colour('height');
  $('scan').textContent = info.scan + ': ' + info.points + ' points (' + info.points_sent + ' shown); seed file ' + info.out;
  setOp();
  S.ready = true;
})().catch(e => say('scan', 'could not load the scan: ' + e, false));
</script>
</body></html>
)PAGE";

}  // namespace s2g::cli
