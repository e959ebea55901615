// The stem episode viewer page: loads the episodes listed by the server (/episodes.json), shows
// each in a 3D panel with its camera image and state, and drives them all from one clock (slider,
// play/pause). window.stemViewer exposes the state for the browser test (web/test/).
import { loadEpisode, decodeImage } from './record.js';
import { Panel, LAYERS, prepareRenderer } from './panel.js';
import { Plot, EPISODE_COLOURS } from './plot.js';

const scriptStartMs = performance.now();
const api = (window.stemViewer = { ready: false, error: null, time: 0, playing: false, sharp: true, layers: {}, panels: [] });

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function palette(manifest) {
  const target = manifest.labels.indexOf(manifest.target_label) + 1;
  const cache = new Map();
  return (value) => {
    if (!cache.has(value)) {
      let c;
      if (value === 0) c = [38, 42, 50];
      else if (value === target) c = [255, 51, 85];
      else {
        const h = (value * 0.618034) % 1;
        const f = (n) => { const k = (n + h * 6) % 6; return 255 * (0.75 - 0.45 * Math.max(0, Math.min(k, 4 - k, 1))); };
        c = [f(5), f(3), f(1)];
      }
      cache.set(value, c);
    }
    return cache.get(value);
  };
}

function fmt(v, d = 1) { return Number.isFinite(v) ? v.toFixed(d) : '–'; }

class EpisodeView {
  constructor(root, episode, index, renderer) {
    this.episode = episode;
    const m = episode.manifest;
    this.palette = palette(m);
    const colour = EPISODE_COLOURS[index % EPISODE_COLOURS.length];
    this.view3d = el('div', { class: 'view3d' });
    this.image = el('canvas', { class: 'camera', width: m.image.width || 1, height: m.image.height || 1 });
    this.info = el('pre', { class: 'info' });
    const title = el('div', { class: 'title' });
    title.innerHTML = `<span style="color:${colour}">■</span> <b>${episode.name}</b> · ${m.scene} · ${m.method} · seed ${m.seed}`;
    this.element = el('section', { class: 'episode', 'data-index': index }, title,
      el('div', { class: 'body' }, this.view3d, el('div', { class: 'side' }, this.image, this.info)));
    root.append(this.element);
    this.panel = new Panel(this.view3d, episode, renderer);
    this.shown = -2;
  }

  setTime(time) {
    const k = this.panel.setTime(time);
    if (k !== this.shown) {
      this.shown = k;
      this.showIteration(k);
    }
    this.panel.render();
    return k;
  }

  showIteration(k) {
    const e = this.episode, m = e.manifest;
    const g = this.image.getContext('2d');
    if (k < 0) {
      g.fillStyle = '#000'; g.fillRect(0, 0, this.image.width, this.image.height);
      this.info.textContent = `iteration – / ${e.iterations.length}\n(before the first plan)`;
      this.element.dataset.iteration = -1;
      return;
    }
    const it = e.iterations[k];
    if (it.imageWidth > 0) {
      const img = decodeImage(e, it, this.palette);
      g.putImageData(new ImageData(img.rgba, img.width, img.height), 0, 0);
    }
    const ms = it.timings;
    const total = ms.map + ms.semantics + ms.frontier + ms.gain + ms.route + ms.motion;
    const detections = it.detections.slice().sort((a, b) => b[1] - a[1]).slice(0, 4)
      .map(([v, f]) => `${m.labels[v - 1] ?? v} ${(100 * f).toFixed(1)}%`).join(', ');
    const s = m.summary;
    this.info.textContent = [
      `iteration ${k + 1} / ${e.iterations.length}   t ${fmt(it.t)} s`,
      `trigger ${it.trigger}  outcome ${it.outcome}`,
      `clusters ${it.clusters}  nodes ${it.nodes.length / 5}  tour ${it.tour.length / 4}`,
      `max gain ${it.gainMax.toExponential(2)}`,
      `explored ${fmt(it.explored)} m³ (${fmt(100 * it.explored / s.box_volume_m3)}%)`,
      `ms: map ${fmt(ms.map)} sem ${fmt(ms.semantics)} front ${fmt(ms.frontier)}`,
      `    gain ${fmt(ms.gain)} route ${fmt(ms.route)} motion ${fmt(ms.motion)} = ${fmt(total)}`,
      `seen: ${detections || 'nothing labelled'}`,
      `target ${s.target_found ? `found at ${fmt(s.time_to_target_s)} s` : 'not found'}`,
    ].join('\n');
    this.element.dataset.iteration = k;
  }
}

async function main() {
  const t0 = performance.now();
  const list = await (await fetch('episodes.json')).json();
  const loading = Promise.all(list.episodes.map((e) => loadEpisode(e.record.replace(/record\.json$/, ''), e.name)));
  // WebGL contexts and shader programs are made while the records download.
  const tRenderers = performance.now();
  const renderers = list.episodes.map(() => prepareRenderer());
  const renderersMs = performance.now() - tRenderers;
  const episodes = await loading;
  const tLoaded = performance.now();
  const duration = Math.max(...episodes.map((e) => {
    const tr = e.manifest.trajectory;
    return tr.length ? tr[tr.length - 1][0] : 0;
  }));

  const root = document.getElementById('episodes');
  document.body.classList.toggle('two', episodes.length > 1);
  const views = episodes.map((e, i) => new EpisodeView(root, e, i, renderers[i]));
  views.forEach((v) => v.panel.resize());
  const tBuilt = performance.now();
  const slider = document.getElementById('time');
  slider.max = duration.toFixed(1);
  const label = document.getElementById('time-label');
  const plot = new Plot(document.getElementById('plot'), episodes, duration);

  // While the clock moves (slider drag, play) the views render at half resolution; 250 ms after
  // the last change they are drawn again at full resolution.
  let sharpTimer = null;
  const sharpen = () => {
    sharpTimer = null;
    views.forEach((v) => { v.panel.setResolution(1); v.panel.render(); });
    api.sharp = true;
  };
  const setTime = (t, moving = false) => {
    const start = performance.now();
    if (moving) {
      views.forEach((v) => v.panel.setResolution(0.5));
      api.sharp = false;
      clearTimeout(sharpTimer);
      sharpTimer = setTimeout(sharpen, 250);
    }
    api.time = Math.min(duration, Math.max(0, t));
    slider.value = api.time;
    label.textContent = `${api.time.toFixed(1)} / ${duration.toFixed(1)} s`;
    const iterations = views.map((v) => v.setTime(api.time));
    plot.setTime(api.time);
    api.iterations = iterations;
    api.lastUpdateMs = performance.now() - start;
    return iterations;
  };
  slider.addEventListener('input', () => setTime(parseFloat(slider.value), true));

  const layerBox = document.getElementById('layers');
  for (const name of LAYERS) {
    const box = el('input', { type: 'checkbox', id: `layer-${name}` });
    box.checked = true;
    api.layers[name] = true;
    box.addEventListener('change', () => {
      api.layers[name] = box.checked;
      for (const v of views) { v.panel.setLayer(name, box.checked); v.panel.render(); }
    });
    layerBox.append(el('label', {}, box, ` ${name}`));
  }

  const play = document.getElementById('play');
  const speed = document.getElementById('speed');
  let last = null;
  const tick = (now) => {
    if (!api.playing) return;
    if (last !== null) {
      let t = api.time + ((now - last) / 1000) * parseFloat(speed.value);
      if (t >= duration) { t = duration; api.playing = false; play.textContent = 'play'; }
      setTime(t, true);
    }
    last = now;
    if (api.playing) requestAnimationFrame(tick);
  };
  play.addEventListener('click', () => {
    api.playing = !api.playing;
    play.textContent = api.playing ? 'pause' : 'play';
    if (api.playing) {
      if (api.time >= duration) setTime(0);
      last = null;
      requestAnimationFrame(tick);
    }
  });
  window.addEventListener('resize', () => { views.forEach((v) => v.panel.resize()); plot.draw(); setTime(api.time); });

  api.panels = views.map((v) => ({ name: v.episode.name, iterations: v.episode.iterations.length,
    occupiedSegments: v.episode.occupied.addr.length, frontierSegments: v.episode.frontier.addr.length,
    bytes: v.episode.bytes,
    // Slider positions (0.1 s steps) that show an iteration whose camera saw a labelled object.
    labelledTimes: v.episode.iterations.map((it, k, all) => [it, Math.ceil(it.t * 10) / 10, all[k + 1]])
      .filter(([it, t, next]) => it.detections.length > 0 && (!next || next.t > t)).map(([, t]) => t), timing: { ...v.episode.timing, ...v.panel.timing }, canvas: v.panel.renderer.domElement }));
  api.duration = duration;
  api.setTime = setTime;
  setTime(duration);
  api.loadMs = performance.now() - t0;
  api.loadBreakdownMs = { scriptStart: scriptStartMs, fetchAndParse: tLoaded - t0, renderers: renderersMs, build: tBuilt - tLoaded, firstRender: performance.now() - tBuilt };
  api.readyAt = performance.now();
  api.ready = true;
  document.body.dataset.ready = '1';
}

main().catch((error) => {
  api.error = String(error && error.stack ? error.stack : error);
  document.getElementById('error').textContent = `error: ${error.message || error}`;
});
