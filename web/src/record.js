// Reader of the stem episode record (format: docs/viewer.md, version 1): record.json plus the
// little-endian iterations.bin. Voxel deltas are turned into life intervals [born, died) in
// iteration indices, so showing any iteration is a uniform change in the shaders.

export const FORMAT = 'stem-episode-record';
export const VERSION = 1;

function fail(where, message) {
  throw new Error(`${where}: ${message}`);
}

/// Interval lists built from add/remove deltas: one segment per life of a voxel (and per D value
/// for frontiers), in growable typed arrays (addr, born, died, value; died = NEVER while alive).
/// The open segment of each voxel is found through a dense per-voxel index (a Map for grids of
/// more than 2^26 voxels): a 300 s record has 10^5 segments, and Map and boxed arrays made
/// parsing take 0.3 s.
export const NEVER = 0x7fffffff;
const DENSE_LIMIT = 1 << 26;

class Intervals {
  constructor(numVoxels) {
    this.length = 0;
    this.capacity = 1024;
    this.addr = new Uint32Array(this.capacity);
    this.born = new Int32Array(this.capacity);
    this.died = new Int32Array(this.capacity);
    this.value = new Uint8Array(this.capacity);
    if (numVoxels <= DENSE_LIMIT) {
      // address -> segment index + 1 (0 = none; no fill: filling 10^7 entries took 0.2 s)
      this.openDense = new Int32Array(numVoxels);
    } else {
      this.openMap = new Map();
    }
  }
  grow() {
    this.capacity *= 2;
    const copy = (a) => { const b = new a.constructor(this.capacity); b.set(a); return b; };
    this.addr = copy(this.addr);
    this.born = copy(this.born);
    this.died = copy(this.died);
    this.value = copy(this.value);
  }
  openOf(a) {
    if (this.openDense) return a < this.openDense.length ? this.openDense[a] - 1 : -1;
    const s = this.openMap.get(a);
    return s === undefined ? -1 : s;
  }
  setOpen(a, s) {
    if (this.openDense) {
      if (a >= this.openDense.length) throw new Error(`voxel address ${a} outside the grid`);
      this.openDense[a] = s + 1;
    } else if (s < 0) {
      this.openMap.delete(a);
    } else {
      this.openMap.set(a, s);
    }
  }
  set(a, k, value) {
    this.remove(a, k);
    if (this.length === this.capacity) this.grow();
    const s = this.length++;
    this.setOpen(a, s);
    this.addr[s] = a;
    this.born[s] = k;
    this.died[s] = NEVER;
    this.value[s] = value;
  }
  remove(a, k) {
    const s = this.openOf(a);
    if (s < 0) return;
    this.died[s] = k;
    this.setOpen(a, -1);
  }
  /// Drops the per-voxel index and trims the arrays once parsing is done.
  finish() {
    this.openDense = this.openMap = null;
    this.addr = this.addr.slice(0, this.length);
    this.born = this.born.slice(0, this.length);
    this.died = this.died.slice(0, this.length);
    this.value = this.value.slice(0, this.length);
  }
}

export function parseRecord(manifest, buffer, where = 'record') {
  if (manifest.format !== FORMAT) fail(where, `not a stem episode record (format ${manifest.format})`);
  if (manifest.version !== VERSION) fail(where, `record version ${manifest.version}, this viewer reads ${VERSION}`);
  const view = new DataView(buffer);
  const magic = new TextDecoder().decode(new Uint8Array(buffer, 0, 7));
  if (magic !== 'STEMREC') fail(where, 'iterations.bin: bad magic');
  let o = 8;
  const version = view.getUint32(o, true); o += 4;
  if (version !== VERSION) fail(where, `iterations.bin version ${version}`);
  const count = view.getUint32(o, true); o += 4;
  if (count !== manifest.iterations) fail(where, `iterations.bin holds ${count} iterations, record.json says ${manifest.iterations}`);

  const u8 = () => { const v = view.getUint8(o); o += 1; return v; };
  const u16 = () => { const v = view.getUint16(o, true); o += 2; return v; };
  const u32 = () => { const v = view.getUint32(o, true); o += 4; return v; };
  const i32 = () => { const v = view.getInt32(o, true); o += 4; return v; };
  const f32 = () => { const v = view.getFloat32(o, true); o += 4; return v; };
  const f64 = () => { const v = view.getFloat64(o, true); o += 8; return v; };

  const [nx, ny, nz] = manifest.grid.dims;
  const occupied = new Intervals(nx * ny * nz);
  const frontier = new Intervals(nx * ny * nz);
  const iterations = [];
  for (let k = 0; k < count; ++k) {
    const length = u32();
    const end = o + length;
    if (end > buffer.byteLength) fail(where, `iteration ${k} is truncated`);
    const it = { index: k };
    it.t = f64();
    it.pose = [f32(), f32(), f32(), f32()];
    it.explored = f32();
    it.timings = { map: f32(), semantics: f32(), frontier: f32(), gain: f32(), route: f32(), motion: f32() };
    it.trigger = manifest.triggers[u8()];
    it.outcome = manifest.outcomes[u8()];
    it.goalCluster = i32();
    it.goal = [f32(), f32(), f32(), f32()];
    it.clusters = u32();
    const nNodes = u32();
    it.nodes = new Float32Array(nNodes * 5);  // x, y, z, yaw, gain
    it.nodeClusters = new Int32Array(nNodes);
    it.gainSum = 0;
    it.gainMax = 0;
    for (let n = 0; n < nNodes; ++n) {
      it.nodeClusters[n] = i32();
      for (let c = 0; c < 5; ++c) it.nodes[n * 5 + c] = f32();
      u16();  // visible cells
      it.gainSum += it.nodes[n * 5 + 4];
      it.gainMax = Math.max(it.gainMax, it.nodes[n * 5 + 4]);
    }
    const nTour = u32();
    it.tour = new Float32Array(nTour * 4);
    for (let n = 0; n < nTour; ++n) {
      i32();
      for (let c = 0; c < 4; ++c) it.tour[n * 4 + c] = f32();
    }
    for (let n = u32(); n > 0; --n) occupied.set(u32(), k, 0);
    for (let n = u32(); n > 0; --n) occupied.remove(u32(), k);
    const nSet = u32();
    const setStart = o;
    o += nSet * 4;
    for (let n = 0; n < nSet; ++n) frontier.set(view.getUint32(setStart + 4 * n, true), k, u8());
    for (let n = u32(); n > 0; --n) frontier.remove(u32(), k);
    it.detections = [];
    for (let n = u16(); n > 0; --n) it.detections.push([u16(), f32()]);
    it.imageWidth = u16();
    it.imageHeight = u16();
    it.imageRuns = u32();
    it.imageOffset = o;
    o += it.imageRuns * 3;
    if (o !== end) fail(where, `iteration ${k}: ${o - end} bytes off its length`);
    iterations.push(it);
  }
  if (o !== buffer.byteLength) fail(where, `iterations.bin has ${buffer.byteLength - o} bytes after the last iteration`);
  occupied.finish();
  frontier.finish();
  return { manifest, buffer, iterations, occupied, frontier };
}

export async function loadEpisode(base, name) {
  const get = async (file) => {
    const response = await fetch(base + file);
    if (!response.ok) fail(base + file, `HTTP ${response.status}`);
    return response;
  };
  const t0 = performance.now();
  // Both files at once: version 1 always names iterations.bin (checked once the manifest is in).
  const [manifest, buffer] = await Promise.all([
    get('record.json').then((r) => r.json()),
    get('iterations.bin').then((r) => r.arrayBuffer()),
  ]);
  if (manifest.iterations_file !== 'iterations.bin') fail(base, `iterations_file is ${manifest.iterations_file}, not iterations.bin`);
  const t1 = performance.now();
  const episode = parseRecord(manifest, buffer, base);
  episode.name = name;
  episode.bytes = buffer.byteLength;
  episode.timing = { fetchMs: t1 - t0, parseMs: performance.now() - t1 };
  return episode;
}

/// Index of the last iteration with t <= time (-1 before the first).
export function iterationAt(episode, time) {
  const its = episode.iterations;
  let lo = 0, hi = its.length;  // first index with t > time
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (its[mid].t <= time) lo = mid + 1; else hi = mid;
  }
  return lo - 1;
}

/// Trajectory sample (frame) index at or before `time`.
export function frameAt(episode, time) {
  const tr = episode.manifest.trajectory;
  let lo = 0, hi = tr.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (tr[mid][0] <= time) lo = mid + 1; else hi = mid;
  }
  return Math.max(0, lo - 1);
}

/// Decodes the run-length coded camera image of an iteration into RGBA with `palette`
/// (segmentation value -> [r, g, b]).
export function decodeImage(episode, it, palette) {
  const w = it.imageWidth, h = it.imageHeight;
  const rgba = new Uint8ClampedArray(w * h * 4);
  const view = new DataView(episode.buffer);
  let p = 0;
  for (let r = 0, o = it.imageOffset; r < it.imageRuns; ++r, o += 3) {
    const value = view.getUint8(o);
    const length = view.getUint16(o + 1, true);
    const c = palette(value);
    for (let n = 0; n < length && p < w * h; ++n, ++p) {
      rgba[4 * p] = c[0]; rgba[4 * p + 1] = c[1]; rgba[4 * p + 2] = c[2]; rgba[4 * p + 3] = 255;
    }
  }
  return { width: w, height: h, rgba };
}
