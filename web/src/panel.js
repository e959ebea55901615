// One episode's 3D view (three.js): voxel layers as point clouds whose visibility per iteration is
// decided in the vertex shader from life intervals, plus per-iteration viewpoints, tour, goal,
// trajectory, camera frustum, vehicle and target boxes. World frame: z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { iterationAt, frameAt, NEVER } from './record.js';

export const LAYERS = ['occupied', 'frontiers', 'viewpoints', 'tour', 'trajectory', 'frustum', 'target'];

/// Colormap for t in [0, 1]: dark blue -> cyan -> yellow -> red (for D and gains).
export function heat(t) {
  t = Math.min(1, Math.max(0, t));
  const stops = [[0.1, 0.15, 0.6], [0.0, 0.75, 0.9], [1.0, 0.9, 0.1], [0.9, 0.05, 0.05]];
  const x = t * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  return stops[i].map((a, c) => a + f * (stops[i + 1][c] - a));
}

const vertexShader = `
attribute float born;
attribute float died;
attribute float value;
uniform float uIter;
uniform float uSize;
uniform float uScale;
uniform int uMode;
varying vec3 vColor;
vec3 heat(float t) {
  t = clamp(t, 0.0, 1.0);
  vec3 a = vec3(0.1, 0.15, 0.6), b = vec3(0.0, 0.75, 0.9), c = vec3(1.0, 0.9, 0.1), d = vec3(0.9, 0.05, 0.05);
  if (t < 1.0 / 3.0) return mix(a, b, t * 3.0);
  if (t < 2.0 / 3.0) return mix(b, c, t * 3.0 - 1.0);
  return mix(c, d, t * 3.0 - 2.0);
}
void main() {
  if (uIter < born || uIter >= died) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 0.0;
    return;
  }
  vec4 mv = modelViewMatrix * vec4(position, 1.0);
  gl_Position = projectionMatrix * mv;
  gl_PointSize = max(1.0, uSize * uScale / -mv.z);
  if (uMode == 0) {
    float g = 0.35 + 0.5 * value;  // occupied: grey by height
    vColor = vec3(g, g, g * 1.05);
  } else {
    vColor = heat(value);  // frontier: D
  }
}`;
const fragmentShader = `
varying vec3 vColor;
void main() { gl_FragColor = vec4(vColor, 1.0); }`;

function voxelCloud(episode, intervals, mode) {
  const m = episode.manifest;
  const [ox, oy, oz] = m.grid.origin;
  const r = m.grid.resolution_m;
  const [, ny, nz] = m.grid.dims;
  const n = intervals.addr.length;
  const pos = new Float32Array(3 * n);
  const born = new Float32Array(n);
  const died = new Float32Array(n);
  const value = new Float32Array(n);
  const zMin = m.exploration_box.min[2], zMax = m.exploration_box.max[2];
  for (let s = 0; s < n; ++s) {
    const a = intervals.addr[s];
    const z = a % nz;
    const rest = (a - z) / nz;
    const y = rest % ny;
    const x = (rest - y) / ny;
    pos[3 * s] = ox + (x + 0.5) * r;
    pos[3 * s + 1] = oy + (y + 0.5) * r;
    pos[3 * s + 2] = oz + (z + 0.5) * r;
    born[s] = intervals.born[s];
    died[s] = intervals.died[s] === NEVER ? 1e9 : intervals.died[s];
    value[s] = mode === 0 ? (pos[3 * s + 2] - zMin) / Math.max(1e-6, zMax - zMin) : intervals.value[s] / 255;
  }
  const points = voxelPoints(pos, born, died, value, r * (mode === 0 ? 1.0 : 0.8), mode);
  points.userData.born = intervals.born;  // ascending: segments are appended as they are born
  return points;
}

/// Number of segments born at or before iteration k (a prefix, as `born` is ascending): only
/// those are drawn, so early iterations cost less.
function bornBy(born, k) {
  let lo = 0, hi = born.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (born[mid] <= k) lo = mid + 1; else hi = mid;
  }
  return lo;
}

function voxelPoints(pos, born, died, value, size, mode) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute('born', new THREE.BufferAttribute(born, 1));
  geometry.setAttribute('died', new THREE.BufferAttribute(died, 1));
  geometry.setAttribute('value', new THREE.BufferAttribute(value, 1));
  const material = new THREE.ShaderMaterial({
    vertexShader, fragmentShader,
    uniforms: { uIter: { value: -1 }, uSize: { value: size }, uScale: { value: 300 }, uMode: { value: mode } },
  });
  const points = new THREE.Points(geometry, material);
  points.frustumCulled = false;
  return points;
}

/// A WebGL renderer with the viewer's settings whose shader programs (voxel clouds, lines with
/// and without vertex colours, points, meshes) are already compiled: the page makes one per
/// episode while the records are still being fetched, as context creation and program linking
/// in a software renderer take a few hundred ms (docs/viewer.md).
export function prepareRenderer() {
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setClearColor(0x14161a);
  const one = (n) => new Float32Array(n);
  const scene = new THREE.Scene();
  scene.add(voxelPoints(one(3), one(1), one(1), one(1), 0.1, 0));
  const lines = new THREE.BufferGeometry();
  lines.setAttribute('position', new THREE.BufferAttribute(one(6), 3));
  lines.setAttribute('color', new THREE.BufferAttribute(one(6), 3));
  scene.add(new THREE.Line(lines, new THREE.LineBasicMaterial({ color: 0xffffff })));
  scene.add(new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ vertexColors: true })));
  scene.add(new THREE.Points(lines, new THREE.PointsMaterial({ size: 0.16, vertexColors: true })));
  scene.add(new THREE.Mesh(new THREE.SphereGeometry(0.1, 4, 2), new THREE.MeshBasicMaterial({ color: 0xffffff })));
  scene.add(new THREE.Box3Helper(new THREE.Box3(new THREE.Vector3(0, 0, 0), new THREE.Vector3(1, 1, 1)), 0xffffff));
  renderer.compile(scene, new THREE.PerspectiveCamera());
  return renderer;
}

export class Panel {
  /// `renderer`: from prepareRenderer() (made here when absent).
  constructor(container, episode, renderer = null) {
    this.episode = episode;
    this.container = container;
    const m = episode.manifest;
    const t0 = performance.now();
    this.renderer = renderer || prepareRenderer();
    container.appendChild(this.renderer.domElement);
    this.timing = { contextMs: performance.now() - t0 };
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.05, 500);
    this.camera.up.set(0, 0, 1);
    const box = m.exploration_box;
    const c = box.min.map((v, i) => 0.5 * (v + box.max[i]));
    const size = Math.max(...box.max.map((v, i) => v - box.min[i]));
    this.camera.position.set(c[0] - 0.6 * size, c[1] - 0.9 * size, c[2] + 0.9 * size);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(c[0], c[1], c[2]);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    this.layers = {};
    const add = (name, object) => { this.layers[name] = object; this.scene.add(object); };
    this.occupied = voxelCloud(episode, episode.occupied, 0);
    this.frontiers = voxelCloud(episode, episode.frontier, 1);
    add('occupied', this.occupied);
    add('frontiers', this.frontiers);

    // Exploration box outline (always on).
    const boxHelper = new THREE.Box3Helper(new THREE.Box3(new THREE.Vector3(...box.min), new THREE.Vector3(...box.max)), 0x3a4050);
    this.scene.add(boxHelper);

    // Trajectory: all frames, drawn up to the current one.
    const tr = m.trajectory;
    const tp = new Float32Array(3 * tr.length);
    tr.forEach((row, i) => { tp[3 * i] = row[1]; tp[3 * i + 1] = row[2]; tp[3 * i + 2] = row[3]; });
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(tp, 3));
    this.trajectory = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: 0xc77dff }));
    this.trajectory.frustumCulled = false;
    add('trajectory', this.trajectory);

    // Viewpoints (planner nodes) coloured by log gain, with a yaw tick each.
    this.viewpoints = new THREE.Group();
    this.viewpointPoints = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ size: 0.16, vertexColors: true }));
    this.viewpointYaw = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ vertexColors: true }));
    this.viewpoints.add(this.viewpointPoints, this.viewpointYaw);
    this.viewpointPoints.frustumCulled = this.viewpointYaw.frustumCulled = false;
    add('viewpoints', this.viewpoints);
    let lo = Infinity, hi = -Infinity;
    for (const it of episode.iterations) {
      for (let n = 0; n < it.nodes.length; n += 5) {
        const g = Math.log10(Math.max(1, it.nodes[n + 4]));
        lo = Math.min(lo, g); hi = Math.max(hi, g);
      }
    }
    this.gainRange = lo <= hi ? [lo, Math.max(hi, lo + 1e-6)] : [0, 1];

    // Tour and goal.
    this.tour = new THREE.Group();
    this.tourLine = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x7CFC00 }));
    this.tourLine.frustumCulled = false;
    this.goal = new THREE.Mesh(new THREE.SphereGeometry(0.12, 12, 8), new THREE.MeshBasicMaterial({ color: 0x7CFC00 }));
    this.tour.add(this.tourLine, this.goal);
    add('tour', this.tour);

    // Vehicle and camera frustum (pyramid to the sensing range).
    this.vehicle = new THREE.Mesh(new THREE.SphereGeometry(0.1, 12, 8), new THREE.MeshBasicMaterial({ color: 0xffffff }));
    this.scene.add(this.vehicle);
    const range = m.camera.max_range_m;
    const hx = range * Math.tan(0.5 * m.camera.hfov_rad), hz = range * Math.tan(0.5 * m.camera.vfov_rad);
    const corners = [[range, hx, hz], [range, -hx, hz], [range, -hx, -hz], [range, hx, -hz]];
    const fp = [];
    for (let i = 0; i < 4; ++i) {
      fp.push(0, 0, 0, ...corners[i]);
      fp.push(...corners[i], ...corners[(i + 1) % 4]);
    }
    const fg = new THREE.BufferGeometry();
    fg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(fp), 3));
    this.frustum = new THREE.LineSegments(fg, new THREE.LineBasicMaterial({ color: 0xffd166 }));
    add('frustum', this.frustum);
    this.cameraOffset = m.camera.offset_B;

    // Ground-truth target boxes (not known to the planner).
    this.target = new THREE.Group();
    for (const t of m.targets) {
      this.target.add(new THREE.Box3Helper(new THREE.Box3(new THREE.Vector3(...t.min), new THREE.Vector3(...t.max)), 0xff3355));
      const s = new THREE.Mesh(new THREE.SphereGeometry(0.08, 10, 6), new THREE.MeshBasicMaterial({ color: 0xff3355 }));
      s.position.set(...t.min.map((v, i) => 0.5 * (v + t.max[i])));
      this.target.add(s);
    }
    add('target', this.target);

    this.iteration = -2;
    this.frame = -1;
    this.resize();
    this.timing.buildMs = performance.now() - t0;
  }

  /// Drawing-buffer scale: 1 = full resolution; the page lowers it while the clock moves (a
  /// software renderer is fill-rate bound) and restores it when the clock stops.
  setResolution(ratio) {
    if (ratio === this.renderer.getPixelRatio()) return;
    this.renderer.setPixelRatio(ratio);
    this.resize();
  }

  /// Fits the drawing buffer to the container; the caller renders (each render of ~10^5 voxel
  /// points costs tens of ms in a software renderer, so none is done twice).
  resize() {
    const w = this.container.clientWidth || 640, h = this.container.clientHeight || 420;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    const scale = 0.5 * h * this.renderer.getPixelRatio() / Math.tan(0.5 * this.camera.fov * Math.PI / 180);
    this.occupied.material.uniforms.uScale.value = scale;
    this.frontiers.material.uniforms.uScale.value = scale;
    this.viewpointPoints.material.size = 0.16;
  }

  setLayer(name, on) {
    this.layers[name].visible = on;
  }

  /// Shows the state at `time` [s]: the last iteration at or before it and the frame at it.
  setTime(time) {
    const e = this.episode;
    const k = iterationAt(e, time);
    const f = frameAt(e, time);
    if (k !== this.iteration) {
      this.iteration = k;
      for (const cloud of [this.occupied, this.frontiers]) {
        cloud.material.uniforms.uIter.value = k;
        cloud.geometry.setDrawRange(0, bornBy(cloud.userData.born, k));
      }
      this.updateIteration(k >= 0 ? e.iterations[k] : null);
    }
    if (f !== this.frame) {
      this.frame = f;
      const row = e.manifest.trajectory[f];
      this.trajectory.geometry.setDrawRange(0, f + 1);
      this.vehicle.position.set(row[1], row[2], row[3]);
      const yaw = row[4];
      const [cx, cy, cz] = this.cameraOffset;
      this.frustum.position.set(row[1] + Math.cos(yaw) * cx - Math.sin(yaw) * cy,
        row[2] + Math.sin(yaw) * cx + Math.cos(yaw) * cy, row[3] + cz);
      this.frustum.rotation.set(0, 0, yaw);
    }
    return k;
  }

  updateIteration(it) {
    const n = it ? it.nodes.length / 5 : 0;
    const vp = new Float32Array(3 * n), vc = new Float32Array(3 * n);
    const yp = new Float32Array(6 * n), yc = new Float32Array(6 * n);
    const [lo, hi] = this.gainRange;
    for (let i = 0; i < n; ++i) {
      const x = it.nodes[5 * i], y = it.nodes[5 * i + 1], z = it.nodes[5 * i + 2], yaw = it.nodes[5 * i + 3];
      const c = heat((Math.log10(Math.max(1, it.nodes[5 * i + 4])) - lo) / (hi - lo));
      vp.set([x, y, z], 3 * i); vc.set(c, 3 * i);
      yp.set([x, y, z, x + 0.3 * Math.cos(yaw), y + 0.3 * Math.sin(yaw), z], 6 * i);
      yc.set([...c, ...c], 6 * i);
    }
    const set = (geometry, p, c) => {
      geometry.setAttribute('position', new THREE.BufferAttribute(p, 3));
      if (c) geometry.setAttribute('color', new THREE.BufferAttribute(c, 3));
      geometry.computeBoundingSphere();
    };
    set(this.viewpointPoints.geometry, vp, vc);
    set(this.viewpointYaw.geometry, yp, yc);
    const t = it ? it.tour.length / 4 : 0;
    const tp = new Float32Array(3 * (t + (t > 0 ? 1 : 0)));
    if (t > 0) {
      tp.set(it.pose.slice(0, 3), 0);
      for (let i = 0; i < t; ++i) tp.set(it.tour.slice(4 * i, 4 * i + 3), 3 * (i + 1));
    }
    set(this.tourLine.geometry, tp, null);
    const hasGoal = it && Number.isFinite(it.goal[0]);
    this.goal.visible = !!hasGoal;
    if (hasGoal) this.goal.position.set(it.goal[0], it.goal[1], it.goal[2]);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}
