// Viewers for mobimo's outputs (`mobimo view FILE`): the NAO playing an imitation beside the human
// skeleton with support polygon and CoM projection; the omniRob following a planned path in its
// scene with the constraint deviation under it; a reachability map's voxels. The server computes
// everything kinematic with mobimo's own model (GET data/view.json); this page only draws it.
import * as THREE from 'three';
import URDFLoader from 'urdf-loader';

const stage = document.getElementById('stage');
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181c);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
camera.up.set(0, 0, 1);
let renderer = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  stage.append(renderer.domElement);
} catch (error) {
  stage.textContent = `No 3-D view: WebGL is not available (${error.message}).`;
}
scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.2);
sun.position.set(3, -4, 6);
scene.add(sun);
const grid = new THREE.GridHelper(10, 40, 0x444444, 0x2a2a2a);
grid.rotation.x = Math.PI / 2;
scene.add(grid);

const state = { data: null, robot: null, frame: 0, playing: false, speed: 1, overlay: new THREE.Group() };
scene.add(state.overlay);

function resize() {
  if (!renderer) return;
  const w = Math.max(stage.clientWidth, 320);
  const h = Math.max(stage.clientHeight, 240);
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);

const line = (points, color) => new THREE.Line(
  new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2] ?? 0))),
  new THREE.LineBasicMaterial({ color }));

function addShape(o) {
  const material = new THREE.MeshLambertMaterial({ color: 0x8899aa, transparent: true, opacity: 0.55 });
  let geometry = null;
  if (o.type === 'box') geometry = new THREE.BoxGeometry(...o.size);
  else if (o.type === 'sphere') geometry = new THREE.SphereGeometry(o.radius, 16, 12);
  else if (o.type === 'cylinder' || o.type === 'capsule') {
    geometry = new THREE.CylinderGeometry(o.radius, o.radius, o.length, 20);
    geometry.rotateX(Math.PI / 2);  // three's cylinders run along y, URDF/scene ones along z
  }
  if (!geometry) return;
  const mesh = new THREE.Mesh(geometry, material);
  mesh.matrixAutoUpdate = false;
  mesh.matrix.fromArray(o.matrix);  // column-major 4x4 world pose
  scene.add(mesh);
}

// A map's voxels: one instanced cube per non-empty voxel (one draw call), unlit so that the
// colour on screen is the value's colour: red (low) through yellow to green (high), the scale
// of the `reach ... --svg` pictures.
function valueColor(t, color = new THREE.Color()) {
  const v = Number.isFinite(t) ? Math.min(1, Math.max(0, t)) : 1;
  return color.setHSL((120 * v) / 360, 0.85, 0.45, THREE.SRGBColorSpace);
}
function addVoxels(v) {
  const edge = v.size * 0.92;  // a gap shows the voxel grid
  const mesh = new THREE.InstancedMesh(new THREE.BoxGeometry(edge, edge, edge),
    new THREE.MeshBasicMaterial({ color: 0xffffff }), v.centers.length);
  const m = new THREE.Matrix4();
  const color = new THREE.Color();
  v.centers.forEach((p, i) => {
    mesh.setMatrixAt(i, m.makeTranslation(p[0], p[1], p[2]));
    mesh.setColorAt(i, valueColor(v.values[i], color));
  });
  mesh.instanceMatrix.needsUpdate = true;
  if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  mesh.name = 'voxels';
  scene.add(mesh);
  state.voxels = mesh;
  const [lo, hi] = v.range || [0, 1];
  const unit = v.color_by === 'reachability' ? ' %' : '';
  document.getElementById('frame-info').textContent =
    `${v.centers.length} voxels \u00b7 ${v.color_by} ${lo.toPrecision(3)}${unit} (red) \u2013 ${hi.toPrecision(3)}${unit} (green)`;
}
function addStance(st) {
  const group = new THREE.Group();
  const disc = new THREE.Mesh(new THREE.RingGeometry(0.12, 0.16, 32), new THREE.MeshBasicMaterial({ color: 0xffffff, side: THREE.DoubleSide }));
  disc.position.z = 0.002;
  group.add(disc, new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 0.004), 0.35, 0xffffff, 0.08, 0.05));
  group.position.set(st.x, st.y, 0);
  group.rotation.z = st.yaw;
  group.name = 'stance';
  scene.add(group);
}

function showFrame(k) {
  const data = state.data;
  const frames = data.frames;
  if (!frames.length) return;
  state.frame = Math.max(0, Math.min(frames.length - 1, k));
  const f = frames[state.frame];
  if (state.robot) {
    for (const [name, value] of Object.entries(f.joints)) state.robot.setJointValue(name, value);
    if (f.root) {
      state.robot.matrixAutoUpdate = false;
      state.robot.matrix.fromArray(f.root);
      state.robot.updateMatrixWorld(true);
    }
  }
  state.overlay.clear();
  if (f.support && f.support.length) {
    state.overlay.add(line([...f.support, f.support[0]].map((p) => [p[0], p[1], 0.002]), 0x00d0ff));
  }
  if (f.com) {
    const com = new THREE.Mesh(new THREE.SphereGeometry(0.008, 12, 8),
      new THREE.MeshBasicMaterial({ color: f.stable === false ? 0xff4040 : 0xffd400 }));
    com.position.set(f.com[0], f.com[1], 0.003);
    state.overlay.add(com);
  }
  if (f.human) {
    for (const [a, b] of data.human_bones || []) state.overlay.add(line([f.human[a], f.human[b]], 0xff8c42));
  }
  document.getElementById('scrub').value = String(state.frame);
  const info = [`frame ${state.frame + 1}/${frames.length}`, `t = ${f.time.toFixed(3)} s`];
  if (f.support_mode) info.push(`support ${f.support_mode}`);
  if (Number.isFinite(f.total_ms)) info.push(`${f.total_ms.toFixed(2)} ms`);
  if (Number.isFinite(f.deviation)) info.push(`deviation ${f.deviation.toFixed(4)}`);
  if (!data.voxels) document.getElementById('frame-info').textContent = info.join(' \u00b7 ');
  drawCursor();
}

function plot() {
  const data = state.data;
  const series = data.plot;
  const host = document.getElementById('plot');
  if (!series) { host.hidden = true; return; }
  const w = 1000;
  const h = 200;
  const xs = data.frames.map((f) => f.time);
  const x0 = Math.min(...xs);
  const x1 = Math.max(...xs) || 1;
  const values = series.lines.flatMap((l) => l.values);
  const y1 = Math.max(1e-9, ...values.map(Math.abs));
  const px = (t) => 40 + ((t - x0) / (x1 - x0 || 1)) * (w - 60);
  const py = (v) => h - 20 - (v / y1) * (h - 40);
  const colors = ['#ffd400', '#00d0ff', '#ff8c42', '#9be564', '#e06cff', '#ff5d73'];
  const paths = series.lines.map((l, i) => `<polyline fill="none" stroke="${colors[i % colors.length]}" stroke-width="1.5" points="${l.values.map((v, k) => `${px(xs[k]).toFixed(1)},${py(v).toFixed(1)}`).join(' ')}"/>` +
    `<text x="${50 + i * 140}" y="14" fill="${colors[i % colors.length]}">${l.label}</text>`).join('');
  host.innerHTML = `<svg viewBox="0 0 ${w} ${h}" preserveAspectRatio="none" role="img" aria-label="${series.title}">` +
    `<line x1="40" y1="${h - 20}" x2="${w - 20}" y2="${h - 20}" stroke="#666"/>` +
    `<text x="4" y="${py(y1) + 4}">${y1.toPrecision(2)}</text><text x="4" y="${h - 16}">0</text>` +
    `<text x="${w - 200}" y="${h - 4}">${series.title}</text>${paths}<line id="cursor" y1="10" y2="${h - 20}" stroke="#fff"/></svg>`;
  state.px = px;
}

function drawCursor() {
  const cursor = document.getElementById('cursor');
  if (!cursor || !state.px) return;
  const x = state.px(state.data.frames[state.frame].time);
  cursor.setAttribute('x1', x);
  cursor.setAttribute('x2', x);
}

function frameCamera(box) {
  const [min, max] = box;
  const c = [(min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2];
  const r = Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2], 0.3);
  camera.position.set(c[0] + r * 1.1, c[1] - r * 1.4, c[2] + r * 0.8);
  camera.lookAt(c[0], c[1], c[2]);
}

let last = performance.now();
function loop(now) {
  const data = state.data;
  if (data && state.playing && data.frames.length > 1) {
    const dt = ((now - last) / 1000) * state.speed;
    const t = data.frames[state.frame].time + dt;
    let k = state.frame;
    while (k + 1 < data.frames.length && data.frames[k + 1].time <= t) k += 1;
    if (k === data.frames.length - 1) state.playing = false;
    if (k !== state.frame) showFrame(k);
  }
  last = now;
  if (renderer) renderer.render(scene, camera);
  requestAnimationFrame(loop);
}

async function start() {
  const data = await (await fetch('data/view.json')).json();
  state.data = data;
  document.getElementById('title').textContent = data.title;
  document.getElementById('summary').textContent = data.summary || '';
  for (const o of data.obstacles || []) addShape(o);
  if (data.voxels) addVoxels(data.voxels);
  if (data.kind === 'map') for (const id of ['play', 'scrub']) document.getElementById(id).hidden = true;  // one frame
  if (data.stance) addStance(data.stance);
  if (data.grasp) {
    const grasp = new THREE.Mesh(new THREE.SphereGeometry(Math.max(0.02, (data.voxels?.size || 0.05) * 0.6), 16, 12),
      new THREE.MeshBasicMaterial({ color: 0x2b6cd6 }));
    grasp.position.set(...data.grasp);
    grasp.name = 'grasp';
    scene.add(grasp);
  }
  document.getElementById('scrub').max = String(Math.max(0, data.frames.length - 1));
  frameCamera(data.bounds || [[-0.5, -0.5, 0], [0.5, 0.5, 0.6]]);
  resize();
  plot();
  if (data.robot_urdf) {
    new URDFLoader().load(data.robot_urdf, (robot) => {
      state.robot = robot;
      scene.add(robot);
      showFrame(state.frame);
      state.ready = true;
    }, undefined, (error) => { state.error = String(error); });
  } else {
    state.ready = true;
  }
  showFrame(0);
  requestAnimationFrame(loop);
}

document.getElementById('play').addEventListener('click', () => {
  if (state.data && state.frame >= state.data.frames.length - 1) showFrame(0);
  state.playing = !state.playing;
});
document.getElementById('scrub').addEventListener('input', (e) => { state.playing = false; showFrame(Number(e.target.value)); });
document.getElementById('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });

// For tests: the drawn robot's link positions (urdf-loader's own forward kinematics).
window.mobimoViewer = {
  state,
  showFrame,
  linkPosition(name) {
    const link = state.robot && state.robot.links[name];
    if (!link) return null;
    link.updateWorldMatrix(true, false);
    const p = new THREE.Vector3().setFromMatrixPosition(link.matrixWorld);
    return [p.x, p.y, p.z];
  },
  /** A link's world position and yaw (heading of its x axis), as drawn. */
  linkPose(name) {
    const link = state.robot && state.robot.links[name];
    if (!link) return null;
    link.updateWorldMatrix(true, false);
    const e = link.matrixWorld.elements;
    return { position: [e[12], e[13], e[14]], yaw: Math.atan2(e[1], e[0]) };
  },
  /** Every drawn voxel's centre in a link's frame as drawn, with its colour. */
  voxelsInLinkFrame(name) {
    const link = state.robot.links[name];
    link.updateWorldMatrix(true, false);
    const toLink = link.matrixWorld.clone().invert();
    const m = new THREE.Matrix4();
    const out = [];
    for (let i = 0; i < state.voxels.count; ++i) {
      state.voxels.getMatrixAt(i, m);
      const p = new THREE.Vector3().setFromMatrixPosition(m).applyMatrix4(toLink);
      out.push({ centre: [p.x, p.y, p.z], color: this.voxelColor(i) });
    }
    return out;
  },
  /** Voxels drawn (instances of the map's one instanced mesh). */
  voxelCount() { return state.voxels ? state.voxels.count : 0; },
  /** The colour of voxel i as drawn, [r, g, b] in 0..255 (sRGB, as on screen). */
  voxelColor(i) {
    const c = new THREE.Color();
    state.voxels.getColorAt(i, c);
    const srgb = c.getRGB(new THREE.Color(), THREE.SRGBColorSpace);
    return [srgb.r, srgb.g, srgb.b].map((x) => Math.round(x * 255));
  },
  /** The front-most voxel under a canvas pixel (three.js's ray cast), or null. */
  voxelAtPixel(x, y) {
    const canvas = renderer.domElement;
    const ndc = new THREE.Vector2((x / canvas.width) * 2 - 1, 1 - (y / canvas.height) * 2);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, camera);
    const hit = ray.intersectObject(state.voxels, false)[0];
    return hit ? hit.instanceId : null;
  },
  /** The canvas pixel's colour [r, g, b] as rendered (the drawing buffer is preserved). */
  pixel(x, y) {
    renderer.render(scene, camera);
    const gl = renderer.getContext();
    const out = new Uint8Array(4);
    gl.readPixels(x, renderer.domElement.height - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, out);
    return [out[0], out[1], out[2]];
  },
};
start().catch((error) => { document.getElementById('summary').textContent = `cannot load the view: ${error.message}`; });
