// The 3-D view: the household and the omniRob (three.js; the robot from models/omnirob.urdf through
// urdf-loader), moved live by pose events; objects follow the knowledge base.
import * as THREE from 'three';
import URDFLoader from 'urdf-loader';
import { layoutHousehold } from './layout.js';

const COLORS = { red: 0xd62828, white: 0xf0f0f0, yellow: 0xffd400, green: 0x2a9d3f, blue: 0x2b6cd6 };
const TYPE_SIZE = {
  table: [1.2, 0.8, 0.72], shelf: [0.4, 1.0, 1.6], flowerbed: [1.5, 1.0, 0.2], person: [0.4, 0.4, 1.7],
};
const ITEM_SIZE = [0.08, 0.08, 0.16];  // cups, glasses, bottles, flowers, vases

/**
 * How the view renders (docs/web.md, "Frame rate"): `render` 'demand' draws a frame only when
 * something changed (a pose event, an object, a resize), 'continuous' draws every animation
 * frame; `antialias`, `pixelRatio` (capped by the screen's), `shadows` and `shareMaterials` (one
 * material per colour for the robot's links instead of one per visual) are the knobs the frame
 * rate was profiled over. The defaults are the fastest setting that still looks right.
 */
export const DEFAULT_PROFILE = Object.freeze({ render: 'demand', antialias: false, pixelRatio: 1, shadows: false, shareMaterials: true });

/** A profile from the page address (?render=continuous&aa=1&pr=2&shadows=1&share=0). */
export function profileFromSearch(search) {
  const q = new URLSearchParams(search);
  const flag = (key, fallback) => (q.has(key) ? q.get(key) === '1' : fallback);
  return {
    render: q.get('render') === 'continuous' ? 'continuous' : DEFAULT_PROFILE.render,
    antialias: flag('aa', DEFAULT_PROFILE.antialias),
    pixelRatio: Number(q.get('pr')) > 0 ? Number(q.get('pr')) : DEFAULT_PROFILE.pixelRatio,
    shadows: flag('shadows', DEFAULT_PROFILE.shadows),
    shareMaterials: flag('share', DEFAULT_PROFILE.shareMaterials),
  };
}

// urdf-loader gives every visual its own material; links of one colour can share one, which
// saves the renderer a program and uniform switch per link.
function shareMaterials(robot) {
  const byKey = new Map();
  robot.traverse((o) => {
    if (!o.isMesh || Array.isArray(o.material)) return;
    const m = o.material;
    const key = `${m.type}:${m.color ? m.color.getHexString() : ''}:${m.opacity}:${m.transparent}`;
    if (!byKey.has(key)) byKey.set(key, m);
    else if (byKey.get(key) !== m) { m.dispose(); o.material = byKey.get(key); }
  });
}

export class View3d {
  constructor(container, { modelsUrl = 'models/', profile = DEFAULT_PROFILE } = {}) {
    this.profile = { ...DEFAULT_PROFILE, ...profile };
    this.dirty = true;
    this.container = container;
    this.placed = new Map();  // object name -> drawn centre [x, y, z]
    this.instanced = [];  // the objects' THREE.InstancedMesh, one per size
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x101418);
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.05, 200);
    this.camera.up.set(0, 0, 1);
    this.renderer = null;
    try {
      // no preserveDrawingBuffer: keeping the frame costs a copy per frame (screenshots and
      // timeFrames read it in the task that drew it)
      this.renderer = new THREE.WebGLRenderer({ antialias: this.profile.antialias });
      this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, this.profile.pixelRatio));
      this.renderer.shadowMap.enabled = this.profile.shadows;
    } catch (error) {
      container.textContent = `No 3-D view: WebGL is not available (${error.message}).`;
      return;
    }
    container.append(this.renderer.domElement);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(5, -5, 10);
    sun.castShadow = this.profile.shadows;
    this.scene.add(sun);
    this.roomGroup = new THREE.Group();
    this.scene.add(this.roomGroup);
    this.robot = null;
    this.robotPose = [0, 0, 0];
    this.frames = [];
    const loader = new URDFLoader();
    loader.load(`${modelsUrl}omnirob.urdf`, (robot) => {
      if (this.profile.shareMaterials) shareMaterials(robot);
      robot.traverse((o) => { if (o.isMesh) { o.castShadow = this.profile.shadows; o.receiveShadow = this.profile.shadows; } });
      this.robot = robot;
      this.scene.add(robot);
      this.applyRobotPose();
    }, undefined, (error) => { this.robotError = String(error); });
    this.resize();
    window.addEventListener('resize', () => this.resize());
    // One animation-frame loop; it draws when something changed (or always, 'continuous'), so
    // an idle screen costs nothing and a pose event is on screen at the next frame.
    const loop = (t) => {
      if (this.dirty || this.profile.render === 'continuous') {
        this.dirty = false;
        this.frames.push(t);
        while (this.frames.length && t - this.frames[0] > 2000) this.frames.shift();
        this.renderer.render(this.scene, this.camera);
        this.lastDrawCalls = this.renderer.info.render.calls;
        if (this.frames.length === 1 && !this.firstFrameMarked) {
          this.firstFrameMarked = true;
          performance.mark('mobimo:view3d');  // the benchmark's "3-D view on screen"
        }
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  /**
   * Milliseconds one frame takes to draw, the GPU's work included (a one-pixel read waits for
   * it): the mean over `frames` draws, for the benchmark's frame-rate capacity.
   */
  timeFrames(frames = 30) {
    const gl = this.renderer.getContext();
    const pixel = new Uint8Array(4);
    this.renderer.render(this.scene, this.camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    const t0 = performance.now();
    for (let k = 0; k < frames; ++k) {
      this.renderer.render(this.scene, this.camera);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    }
    return (performance.now() - t0) / frames;
  }

  /** Asks for a frame: the next animation frame draws the scene. */
  invalidate() {
    this.dirty = true;
  }

  /** Draw calls of the last frame (the robot's links, the objects, the floors). */
  drawCalls() {
    return this.lastDrawCalls || 0;
  }

  resize() {
    if (!this.renderer) return;
    const w = Math.max(this.container.clientWidth, 320);
    const h = Math.max(this.container.clientHeight, 240);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  /** Frames drawn per second over the last two seconds (0 on an idle screen rendering on demand). */
  fps() {
    if (this.frames.length < 2) return 0;
    return ((this.frames.length - 1) * 1000) / (this.frames[this.frames.length - 1] - this.frames[0]);
  }

  /** The robot's base pose (x, y, theta), e.g. from the executor's pose events. */
  setRobotPose(x, y, theta) {
    this.robotPose = [x, y, theta];
    this.applyRobotPose();
  }

  applyRobotPose() {
    if (!this.robot) return;
    const [x, y, theta] = this.robotPose;
    this.robot.setJointValue('base_x', x);
    this.robot.setJointValue('base_y', y);
    this.robot.setJointValue('base_theta', theta);
    this.invalidate();
  }

  robotJoint(name) {
    return this.robot && this.robot.joints[name] ? this.robot.joints[name].angle : null;
  }

  /** The knowledge base's objects (GET /objects): rebuild what changed. */
  setObjects(objects) {
    if (!this.renderer) return;
    const { rooms, positions, posed } = layoutHousehold(objects);
    this.roomGroup.clear();
    if (posed && positions.size) {
      const xs = [...positions.values()].map((p) => p[0]);
      const ys = [...positions.values()].map((p) => p[1]);
      const [x0, x1, y0, y1] = [Math.min(...xs) - 1, Math.max(...xs) + 1, Math.min(...ys) - 1, Math.max(...ys) + 1];
      const floor = new THREE.Mesh(new THREE.PlaneGeometry(x1 - x0, y1 - y0), new THREE.MeshLambertMaterial({ color: 0x2a3038 }));
      floor.position.set((x0 + x1) / 2, (y0 + y1) / 2, 0);
      floor.receiveShadow = this.profile.shadows;
      this.roomGroup.add(floor);
      this.bounds = [x0, x1, y0, y1];
    }
    for (const room of rooms) {
      const floor = new THREE.Mesh(new THREE.PlaneGeometry(room.size, room.size),
        new THREE.MeshLambertMaterial({ color: 0x2a3038 }));
      floor.position.set(room.origin[0] + room.size / 2, room.origin[1] + room.size / 2, 0);
      floor.name = `room:${room.name}`;
      floor.receiveShadow = this.profile.shadows;
      this.roomGroup.add(floor);
    }
    // one instanced mesh per object size: a few draw calls however many objects there are
    // (SwiftShader and small GPUs pay per draw call)
    const groups = new Map();
    this.placed = new Map();  // object name -> drawn centre
    for (const o of objects) {
      const p = positions.get(o.name);
      if (o.type === 'robot') {
        const pose = o.properties && o.properties.pose;
        if (p && !this.poseEventsSeen) this.setRobotPose(p[0], p[1], Array.isArray(pose) && pose.length >= 3 ? pose[2] : 0);
        continue;
      }
      if (!p) continue;
      const key = o.type in TYPE_SIZE ? o.type : 'item';
      const size = TYPE_SIZE[key] || ITEM_SIZE;
      const centre = [p[0], p[1], p[2] + size[2] / 2];
      this.placed.set(o.name, centre);
      if (!groups.has(key)) groups.set(key, []);
      groups.get(key).push({ centre, color: COLORS[o.attributes && o.attributes.color] ?? 0x9aa5b1 });
    }
    for (const mesh of this.instanced) {
      this.scene.remove(mesh);
      mesh.geometry.dispose();
      mesh.material.dispose();
      mesh.dispose();
    }
    this.instanced = [];
    const matrix = new THREE.Matrix4();
    const color = new THREE.Color();
    for (const [key, items] of groups) {
      const mesh = new THREE.InstancedMesh(new THREE.BoxGeometry(...(TYPE_SIZE[key] || ITEM_SIZE)),
        new THREE.MeshLambertMaterial({ color: 0xffffff }), items.length);
      items.forEach((item, i) => {
        mesh.setMatrixAt(i, matrix.makeTranslation(...item.centre));
        mesh.setColorAt(i, color.setHex(item.color));
      });
      mesh.instanceMatrix.needsUpdate = true;
      if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
      mesh.name = `objects:${key}`;
      mesh.castShadow = this.profile.shadows;
      this.scene.add(mesh);
      this.instanced.push(mesh);
    }
    this.frameAll(rooms);
    this.invalidate();
  }

  frameAll(rooms) {
    if (!rooms.length && this.bounds) {
      const [x0, x1, y0, y1] = this.bounds;
      const span = Math.max(x1 - x0, y1 - y0);
      this.camera.position.set((x0 + x1) / 2, y0 - span * 0.45, span * 0.75);
      this.camera.lookAt((x0 + x1) / 2, (y0 + y1) / 2, 0);
      return;
    }
    if (!rooms.length) { this.camera.position.set(-4, -6, 5); this.camera.lookAt(0, 0, 0); return; }
    const xs = rooms.map((r) => r.origin[0]);
    const cx = (Math.min(...xs) + Math.max(...xs) + rooms[0].size) / 2;
    const span = Math.max(...xs) - Math.min(...xs) + rooms[0].size;
    this.camera.position.set(cx, -span * 0.55, span * 0.55);
    this.camera.lookAt(cx, rooms[0].size / 2, 0);
  }

  /** How many knowledge-base objects are drawn. */
  objectCount() {
    return this.placed.size;
  }

  /** Where an object is drawn (its centre), for tests and tooltips. */
  objectPosition(name) {
    const centre = this.placed.get(name);
    return centre ? [...centre] : null;
  }

  /** Draw calls of the objects (one per object size), for tests. */
  objectDrawCalls() {
    return this.instanced.length;
  }
}
