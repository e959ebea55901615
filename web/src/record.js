// Reader of the stem episode record (format: docs/viewer.md, version 1): record.json plus the
// little-endian iterations.bin. Voxel deltas are turned into life intervals [born, died) in
// iteration indices, so showing any iteration is a uniform change in the shaders.

export const FORMAT = 'stem-episode-record';
export const VERSION = 1;

function fail(where, message) {
  throw new Error(`${where}: ${message}`);
}

/// Interval lists built from add/remove deltas: one segment per life of a voxel (and per D value
/// for frontiers).
class Intervals {
  constructor() {
    this.addr = [];
    this.born = [];
    this.died = [];
    this.value = [];
    this.open = new Map();  // address -> segment index
  }
  set(a, k, value) {
    this.remove(a, k);
    this.open.set(a, this.addr.length);
    this.addr.push(a);
    this.born.push(k);
    this.died.push(Infinity);
    this.value.push(value);
  }
  remove(a, k) {
    const s = this.open.get(a);
    if (s === undefined) return;
    this.died[s] = k;
    this.open.delete(a);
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

  const occupied = new Intervals();
  const frontier = new Intervals();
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
  return { manifest, buffer, iterations, occupied, frontier };
}

export async function loadEpisode(base, name) {
  const get = async (file) => {
    const response = await fetch(base + file);
    if (!response.ok) fail(base + file, `HTTP ${response.status}`);
    return response;
  };
  const manifest = await (await get('record.json')).json();
  const buffer = await (await get(manifest.iterations_file)).arrayBuffer();
  const episode = parseRecord(manifest, buffer, base);
  episode.name = name;
  episode.bytes = buffer.byteLength;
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
